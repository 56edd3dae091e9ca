add_executable(tape-example tape_example.cpp)
target_link_libraries(tape-example PRIVATE autodiff_graph nn_io)

find_package(CLI11 REQUIRED)
add_executable(motion-wae main.cpp bench_command.cpp code_fit_options.cpp data_source.cpp demo_command.cpp
               evaluate_command.cpp flag_names.cpp generate_commands.cpp motion_files.cpp predict_command.cpp
               recognizer_command.cpp repair_commands.cpp tape_command.cpp train_command.cpp train_log.cpp
               view_command.cpp)
target_link_libraries(motion-wae PRIVATE wae_recognition wae_evaluation wae_model wae_pictures wae_viewer autodiff_graph
                                         CLI11::CLI11)
target_include_directories(motion-wae PRIVATE ${PROJECT_SOURCE_DIR})
