# recording: the recording format (../shared/recording-format.md): read,
# validate, write.
set(vlp_recording_sources
  recording_types.cpp
  recording_paths.cpp
  text_file.cpp
  csv.cpp
  csv_writer.cpp
  recording_csv_parse.cpp
  recording_csv_write.cpp
  map_file.cpp
  json_fields.cpp
  recording_json.cpp
  recording_reader.cpp
  recording_writer.cpp
)
# Temporary while the module is being written: build only files present.
set(present "")
foreach(f IN LISTS vlp_recording_sources)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${f})
    list(APPEND present ${f})
  endif()
endforeach()
if(NOT present)
  return()
endif()
add_library(vlp_recording ${present})
vlp_target_defaults(vlp_recording)
target_link_libraries(vlp_recording
  PUBLIC vlp_core vlp_codec nlohmann_json::nlohmann_json)
