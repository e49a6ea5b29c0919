vlp_add_fuzzer(png_decode_fuzzer SOURCE png_decode_fuzzer.cpp LIBS vlp_codec
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/png_decode)
