# One folder per tool; each is optional while it is being built.
foreach(tool replay eval loadgen demo_fleet)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${tool}/CMakeLists.txt)
    add_subdirectory(${tool})
  endif()
endforeach()
