mwae_test(apps_commands_test SOURCES commands_test.cpp LIBS wae_model wae_pictures LABELS apps)
target_compile_definitions(apps_commands_test PRIVATE MWAE_BINARY="$<TARGET_FILE:motion-wae>")
add_dependencies(apps_commands_test motion-wae)
