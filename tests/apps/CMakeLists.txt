mwae_test(apps_commands_test SOURCES commands_test.cpp LIBS wae_model wae_pictures wae_viewer LABELS apps)
target_compile_definitions(apps_commands_test PRIVATE MWAE_BINARY="$<TARGET_FILE:motion-wae>"
                                                   MWAE_SYNTHETIC_DIR="${CMAKE_CURRENT_BINARY_DIR}/synthetic")
add_dependencies(apps_commands_test motion-wae)
mwae_test(apps_train_log_test SOURCES train_log_test.cpp ${PROJECT_SOURCE_DIR}/apps/train_log.cpp LIBS nn_io LABELS apps)
# The viewer in headless Chromium (label browser: the sanitizer pass leaves it out, as what it
# checks is the page, which the sanitizers do not see).
mwae_test(apps_viewer_browser_test SOURCES viewer_browser_test.cpp LIBS wae_motion wae_pictures LABELS browser)
target_compile_definitions(apps_viewer_browser_test PRIVATE MWAE_BINARY="$<TARGET_FILE:motion-wae>"
                                                         MWAE_SYNTHETIC_DIR="${CMAKE_CURRENT_BINARY_DIR}/synthetic")
add_dependencies(apps_viewer_browser_test motion-wae)
