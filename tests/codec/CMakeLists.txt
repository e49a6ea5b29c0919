# OpenCV is linked here only to produce reference PNGs (16-bit, colour) that
# vlp's own encoder never writes.
vlp_add_test(png_codec_test SOURCES png_codec_test.cpp
  LIBS vlp_codec opencv_core opencv_imgcodecs)
vlp_add_test(png_header_test SOURCES png_header_test.cpp LIBS vlp_codec)
