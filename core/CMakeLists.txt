# The positioning core: pure, depends on Eigen only.
add_library(vlp_core
  expected.cpp
)
vlp_target_defaults(vlp_core)
target_link_libraries(vlp_core PUBLIC Eigen3::Eigen)
