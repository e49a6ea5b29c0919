# Offline replay: the library vlp-eval and the end-to-end tests also use,
# and the vlp-replay command.
add_library(vlp_replay replay.cpp)
vlp_target_defaults(vlp_replay)
target_link_libraries(vlp_replay PUBLIC vlp_core vlp_recording Threads::Threads)

add_executable(vlp-replay main.cpp)
vlp_target_defaults(vlp-replay)
target_link_libraries(vlp-replay PRIVATE vlp_replay vlp_evaluation CLI11::CLI11)
# GCC 12 reports -Wnull-dereference false positives from std::string code
# it inlines out of CLI11's parser (as server/CMakeLists.txt notes for Asio).
set_property(SOURCE main.cpp APPEND PROPERTY COMPILE_OPTIONS -Wno-null-dereference)
