# Motion data: Human3.6M files, normalization and clips, the skeleton and its rotations, BVH and the
# synthetic default motions. Needs the tensor type, not the tape.
find_package(nlohmann_json 3 REQUIRED)
# synthetic/ holds the synthetic motions, one file a concept.
add_library(wae_motion STATIC bvh.cpp clips.cpp copies.cpp h36m.cpp mirror.cpp normalization.cpp skeleton.cpp
                              synthetic_folder.cpp synthetic/body.cpp synthetic/dataset.cpp synthetic/greeting.cpp
                              synthetic/sitting_down.cpp synthetic/standing_actions.cpp synthetic/style.cpp
                              synthetic/walking.cpp)
target_link_libraries(wae_motion PUBLIC autodiff nn_io nlohmann_json::nlohmann_json PRIVATE nn_io_gzip)
