# storage: the SQLite map store with schema migrations (docs/architecture.md).
add_library(vlp_storage
  sqlite_statement.cpp
  schema_migrations.cpp
  map_store.cpp
  robot_learning_rows.cpp
  credential_rows.cpp
  survey_checkpoint_rows.cpp
)
vlp_target_defaults(vlp_storage)
target_link_libraries(vlp_storage PUBLIC vlp_core PRIVATE vlp_auth SQLite::SQLite3)
