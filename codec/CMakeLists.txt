# codec: PNG in and out with size limits checked before decoding.
# OpenCV is linked PRIVATE: no OpenCV type appears in codec's headers.
set(vlp_codec_sources
  png_header.cpp
  png_codec.cpp
  png_file.cpp
)
# Temporary while the module is being written: build only files present.
set(present "")
foreach(f IN LISTS vlp_codec_sources)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${f})
    list(APPEND present ${f})
  endif()
endforeach()
if(NOT present)
  return()
endif()
add_library(vlp_codec ${present})
vlp_target_defaults(vlp_codec)
target_link_libraries(vlp_codec
  PUBLIC vlp_core
  PRIVATE opencv_core opencv_imgproc opencv_imgcodecs)
