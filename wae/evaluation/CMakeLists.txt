# Measures and protocols: how good a trained model is, beside the baselines that need no model.
file(GLOB wae_evaluation_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(wae_evaluation STATIC ${wae_evaluation_sources})
target_link_libraries(wae_evaluation PUBLIC wae_model wae_recognition)
