# One folder per tool.
foreach(tool replay eval loadgen demo_fleet stall_probe)
  add_subdirectory(${tool})
endforeach()
