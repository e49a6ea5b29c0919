# sim: the rolling-shutter simulator (library vlp_sim) and the vlp-sim CLI
# that writes recordings (../shared/recording-format.md).
set(vlp_sim_sources
  random.cpp
  on_fraction.cpp
  trajectory.cpp
  light_source.cpp
  camera_pose.cpp
  gaussian_blur.cpp
  frame_renderer.cpp
)
add_library(vlp_sim ${vlp_sim_sources})
vlp_target_defaults(vlp_sim)
target_link_libraries(vlp_sim PUBLIC vlp_core)
