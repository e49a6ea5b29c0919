# storage: the SQLite map store.
vlp_add_test(map_store_test SOURCES map_store_test.cpp LIBS vlp_storage)
vlp_add_test(map_store_migration_test SOURCES migration_test.cpp LIBS vlp_storage SQLite::SQLite3)
vlp_add_test(map_store_crash_test SOURCES crash_test.cpp LIBS vlp_storage)
vlp_add_test(robot_learning_test SOURCES robot_learning_test.cpp LIBS vlp_storage SQLite::SQLite3)
vlp_add_test(credential_rows_test SOURCES credential_rows_test.cpp LIBS vlp_storage vlp_auth SQLite::SQLite3)
vlp_add_test(survey_checkpoint_store_test SOURCES survey_checkpoint_test.cpp LIBS vlp_storage SQLite::SQLite3)
