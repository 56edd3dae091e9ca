# The action recognizer: a GRU classifier of a clip's action, the instrument that judges samples.
file(GLOB wae_recognition_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(wae_recognition STATIC ${wae_recognition_sources})
target_link_libraries(wae_recognition PUBLIC nn wae_motion)
