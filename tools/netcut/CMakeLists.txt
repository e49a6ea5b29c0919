# vlp-netcut: a TCP proxy that cuts every connection through it now and
# then, as a dropped Wi-Fi link does (scripts/determinism.sh's reconnect runs).
add_executable(vlp-netcut main.cpp)
vlp_target_defaults(vlp-netcut)
target_link_libraries(vlp-netcut PRIVATE Boost::headers Threads::Threads CLI11::CLI11)
# GCC 12's -Wnull-dereference false positives inside Asio and CLI11.
set_property(SOURCE main.cpp APPEND PROPERTY COMPILE_OPTIONS -Wno-null-dereference)
