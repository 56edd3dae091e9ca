# Motion data: Human3.6M files, normalization and clips, the skeleton and its rotations, BVH and the
# synthetic default motions. Needs the tensor type, not the tape.
find_package(nlohmann_json 3 REQUIRED)
# synthetic/ holds the synthetic motions, one file a concept.
file(GLOB wae_motion_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/synthetic/*.cpp)
add_library(wae_motion STATIC ${wae_motion_sources})
target_link_libraries(wae_motion PUBLIC autodiff nn_io nlohmann_json::nlohmann_json PRIVATE nn_io_gzip)
