# recording: the recording format (../shared/recording-format.md): read,
# validate, write.
add_library(vlp_recording
  recording_types.cpp
  recording_paths.cpp
  text_file.cpp
  csv.cpp
  csv_writer.cpp
  row_checks.cpp
  recording_csv_parse.cpp
  recording_csv_write.cpp
  json_fields.cpp
  map_file.cpp
  recording_json.cpp
  recording_reader.cpp
  recording_writer.cpp
)
vlp_target_defaults(vlp_recording)
target_link_libraries(vlp_recording
  PUBLIC vlp_core vlp_codec nlohmann_json::nlohmann_json)
