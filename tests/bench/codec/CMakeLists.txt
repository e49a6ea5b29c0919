vlp_add_benchmark(png_codec_bench SOURCES png_codec_bench.cpp LIBS vlp_codec)
