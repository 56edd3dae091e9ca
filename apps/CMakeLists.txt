add_executable(tape-example tape_example.cpp)
target_link_libraries(tape-example PRIVATE autodiff_graph nn_io)

find_package(CLI11 REQUIRED)
add_executable(motion-wae main.cpp data_source.cpp flag_names.cpp train_command.cpp train_log.cpp generate_commands.cpp evaluate_command.cpp
               code_fit_options.cpp predict_command.cpp repair_commands.cpp view_command.cpp tape_command.cpp bench_command.cpp
               demo_command.cpp recognizer_command.cpp motion_files.cpp)
target_link_libraries(motion-wae PRIVATE wae_recognition wae_evaluation wae_model wae_pictures wae_viewer autodiff_graph CLI11::CLI11)
target_include_directories(motion-wae PRIVATE ${PROJECT_SOURCE_DIR})
