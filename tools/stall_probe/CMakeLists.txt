# vlp-stall-probe: tells whether this machine freezes under load (a VM
# whose host caps its CPU time), which the load benchmark's p99 depends on
# (docs/benchmarks.md).
add_executable(vlp-stall-probe main.cpp)
vlp_target_defaults(vlp-stall-probe)
target_link_libraries(vlp-stall-probe PRIVATE Threads::Threads CLI11::CLI11)
# GCC 12 sees a possible null data() in std::string copies inlined from
# CLI11 (a false positive, as in the other tools).
set_property(SOURCE main.cpp APPEND PROPERTY COMPILE_OPTIONS -Wno-null-dereference)
