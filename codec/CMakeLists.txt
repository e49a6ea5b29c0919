# codec: PNG (and the zstd crop encoding) in and out with size limits
# checked before decoding. libdeflate (the 8-bit gray fast path), libzstd
# and OpenCV (every other PNG) are linked PRIVATE: no type of theirs
# appears in codec's headers.
add_library(vlp_codec
  png_header.cpp
  gray8_png.cpp
  png_codec.cpp
  png_file.cpp
  sub_filter.cpp
  zstd_gray8.cpp
)
vlp_target_defaults(vlp_codec)
target_link_libraries(vlp_codec
  PUBLIC vlp_core
  PRIVATE PkgConfig::libdeflate PkgConfig::libzstd opencv_core opencv_imgproc opencv_imgcodecs)
