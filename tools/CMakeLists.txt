# One folder per tool.
foreach(tool replay eval loadgen demo_fleet)
  add_subdirectory(${tool})
endforeach()
