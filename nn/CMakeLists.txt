# nn: layers and training tools. Templates are header-only; file formats live in .cpp files.
add_subdirectory(io)
add_subdirectory(distributed)
find_package(nlohmann_json 3 REQUIRED)
add_library(nn STATIC checkpoint.cpp fma_peak.cpp read_bandwidth.cpp safetensors.cpp)
target_link_libraries(nn PUBLIC autodiff nn_io nlohmann_json::nlohmann_json)
