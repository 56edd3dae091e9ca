# The model: configuration, the sequential WAE, its MMD penalty, the trainer and trained-model inference.
file(GLOB wae_model_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(wae_model STATIC ${wae_model_sources})
target_link_libraries(wae_model PUBLIC nn nn_distributed wae_motion)
