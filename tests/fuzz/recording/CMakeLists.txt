set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
vlp_add_fuzzer(map_json_fuzzer SOURCE map_json_fuzzer.cpp LIBS vlp_recording CORPUS ${corpus}/map_json)
vlp_add_fuzzer(recording_json_fuzzer SOURCE recording_json_fuzzer.cpp LIBS vlp_recording
  CORPUS ${corpus}/recording_json)
vlp_add_fuzzer(recording_csv_fuzzer SOURCE recording_csv_fuzzer.cpp LIBS vlp_recording CORPUS ${corpus}/csv)
