#pragma once
// PNG files on disk, with the same limits as in-memory decoding (the file
// size is checked before it is read).

#include <filesystem>

#include "codec/png_codec.h"
#include "core/expected.h"
#include "core/image.h"

namespace vlp {

// Errors name the path: kNotFound, kIoError, or the decoder's errors.
Expected<GrayImage> read_png_file(const std::filesystem::path& path, const PngLimits& limits = {});

// Writes the encoded image to `path` (replacing it). Not atomic: images are
// written once, before the CSV row that names them.
Status write_png_file(const std::filesystem::path& path, const GrayImageView& image,
                      int compression_level = kDefaultPngCompressionLevel);

}  // namespace vlp
