# nn/io: the file helpers every reader and writer of the project uses (atomic writes; reading a
# whole file; lines and fields with file:line errors). It depends on nothing else of the project.
add_library(nn_io STATIC atomic_file.cpp)
target_include_directories(nn_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(nn_io PUBLIC fmt::fmt)
