# One folder per tool.
foreach(tool replay compare eval loadgen demo_fleet stall_probe attack_bench netcut)
  add_subdirectory(${tool})
endforeach()
