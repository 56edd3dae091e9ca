mwae_test(apps_commands_test SOURCES commands_test.cpp LIBS wae_model wae_pictures LABELS apps)
target_compile_definitions(apps_commands_test PRIVATE MWAE_BINARY="$<TARGET_FILE:motion-wae>"
                                                   MWAE_SYNTHETIC_DIR="${CMAKE_CURRENT_BINARY_DIR}/synthetic")
add_dependencies(apps_commands_test motion-wae)
mwae_test(apps_train_log_test SOURCES train_log_test.cpp ${PROJECT_SOURCE_DIR}/apps/train_log.cpp LIBS nn_io LABELS apps)
