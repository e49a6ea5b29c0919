# libpng is the reference the 8-bit gray fast path is checked against.
find_package(PNG 1.6 REQUIRED)
vlp_add_fuzzer(png_decode_fuzzer SOURCE png_decode_fuzzer.cpp LIBS vlp_codec PNG::PNG
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/png_decode)
vlp_add_fuzzer(zstd_decode_fuzzer SOURCE zstd_decode_fuzzer.cpp LIBS vlp_codec
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/zstd_decode)
