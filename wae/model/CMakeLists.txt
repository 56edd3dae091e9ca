# The model: configuration, the sequential WAE, its MMD penalty, the trainer and trained-model inference.
add_library(wae_model STATIC action_codes.cpp action_condition.cpp autoencoder_fill.cpp code_density.cpp code_fit.cpp
                             position_loss.cpp recipe.cpp run_folder.cpp trained_model.cpp trainer.cpp)
target_link_libraries(wae_model PUBLIC nn nn_distributed wae_motion)
