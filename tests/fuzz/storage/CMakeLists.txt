# LED maps from the wire into the store: what put_map accepts, get_map
# returns unchanged.
vlp_add_fuzzer(storage_map_store SOURCE map_store_fuzzer.cpp LIBS vlp_storage
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/map_store)
