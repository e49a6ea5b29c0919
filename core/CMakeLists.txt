# The positioning core: pure, depends on Eigen only.
set(vlp_core_sources
  expected.cpp
  detection.cpp
  camera_model.cpp
  led_map.cpp
  frequency_planner.cpp
  single_led_solver.cpp
  multi_led_solver.cpp
  solver_common.cpp
  roi_extractor.cpp
  stripe_decoder.cpp
  disc_fit.cpp
  stripe_period.cpp
  led_identifier.cpp
  yaw_synchronizer.cpp
  dead_reckoning.cpp
  frame_decoder.cpp
  robot_localizer.cpp
)
# While the core is being written in parallel, only files present are built.
set(present "")
foreach(f IN LISTS vlp_core_sources)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${f})
    list(APPEND present ${f})
  endif()
endforeach()
add_library(vlp_core ${present})
vlp_target_defaults(vlp_core)
target_link_libraries(vlp_core PUBLIC Eigen3::Eigen)
# Blob labelling shared by the ROI extractor and the stripe decoder (vision).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/light_blobs.cpp)
  target_sources(vlp_core PRIVATE light_blobs.cpp)
endif()
