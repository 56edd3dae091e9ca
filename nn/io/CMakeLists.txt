# nn/io: the file helpers every reader and writer of the project uses (atomic writes; a folder's
# lock; reading a whole file; lines and fields with file:line errors). It depends on nothing else of the project.
add_library(nn_io STATIC atomic_file.cpp folder_lock.cpp read_file.cpp text.cpp)
target_include_directories(nn_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(nn_io PUBLIC fmt::fmt)

# Reading .gz files: its own library, so that only its users link zlib.
find_package(ZLIB REQUIRED)
add_library(nn_io_gzip STATIC gzip_file.cpp)
target_link_libraries(nn_io_gzip PUBLIC nn_io PRIVATE ZLIB::ZLIB)
