add_executable(tape-example tape_example.cpp)
target_link_libraries(tape-example PRIVATE autodiff)
