# vlp-compare: two runs' positions.csv, row by row (scripts/determinism.sh).
add_executable(vlp-compare main.cpp)
vlp_target_defaults(vlp-compare)
target_link_libraries(vlp-compare PRIVATE vlp_evaluation CLI11::CLI11)
# As tools/replay: GCC 12's -Wnull-dereference false positives inside CLI11.
set_property(SOURCE main.cpp APPEND PROPERTY COMPILE_OPTIONS -Wno-null-dereference)
