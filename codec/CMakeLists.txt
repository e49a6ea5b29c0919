# codec: PNG in and out with size limits checked before decoding.
# OpenCV is linked PRIVATE: no OpenCV type appears in codec's headers.
add_library(vlp_codec
  png_header.cpp
  png_codec.cpp
  png_file.cpp
)
vlp_target_defaults(vlp_codec)
target_link_libraries(vlp_codec
  PUBLIC vlp_core
  PRIVATE opencv_core opencv_imgproc opencv_imgcodecs)
