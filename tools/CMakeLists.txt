# One folder per tool.
foreach(tool replay compare eval loadgen demo_fleet stall_probe)
  add_subdirectory(${tool})
endforeach()
