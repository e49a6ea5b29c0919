# OpenCV and libpng are linked here only to produce reference PNGs (16-bit,
# colour, each row filter) that vlp's own encoder never writes.
find_package(PNG 1.6 REQUIRED)
vlp_add_test(png_codec_test SOURCES png_codec_test.cpp
  LIBS vlp_codec opencv_core opencv_imgcodecs)
vlp_add_test(png_header_test SOURCES png_header_test.cpp LIBS vlp_codec)
vlp_add_test(gray8_png_test SOURCES gray8_png_test.cpp LIBS vlp_codec PNG::PNG)
# GCC 12 sees a possible null data() in copies of a std::vector it inlines
# into the byte patching of png_test_util.h (a false positive).
set_property(SOURCE gray8_png_test.cpp APPEND PROPERTY COMPILE_OPTIONS -Wno-null-dereference)
# libzstd is linked here only to write frames the product's encoder never
# does (no content size, no checksum).
vlp_add_test(zstd_gray8_test SOURCES zstd_gray8_test.cpp LIBS vlp_codec PkgConfig::libzstd)
