// recording.json from outside tools: parses to a valid camera and mount
// that serialize and parse again, or gives an error.
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "recording/recording_json.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto meta = vlp::parse_recording_json(text, "fuzz/recording.json");
  if (!meta) return 0;
  if (!vlp::validate(meta->camera) || !vlp::validate(meta->mount)) std::abort();
  auto written = vlp::recording_json_to_string(*meta);
  if (!written) std::abort();
  auto again = vlp::parse_recording_json(*written, "fuzz/rewritten.json");
  if (!again || again->camera.width_px != meta->camera.width_px) std::abort();
  return 0;
}
