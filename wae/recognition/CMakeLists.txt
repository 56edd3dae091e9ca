# The action recognizer: a GRU classifier of a clip's action, the instrument that judges samples.
add_library(wae_recognition STATIC confusion.cpp person_offsets.cpp recognizer_training.cpp trained_recognizer.cpp)
target_link_libraries(wae_recognition PUBLIC nn wae_motion)
