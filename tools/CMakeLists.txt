# One folder per tool.
foreach(tool replay compare eval loadgen demo_fleet stall_probe attack_bench)
  add_subdirectory(${tool})
endforeach()
