# Measures and protocols: how good a trained model is, beside the baselines that need no model.
add_library(wae_evaluation STATIC action_evaluation.cpp action_measures.cpp c2st.cpp clip_pca.cpp completion.cpp
                                  euler_error.cpp evaluation.cpp evaluation_report.cpp motion_metrics.cpp
                                  nearest_clip.cpp power_spectrum.cpp prediction.cpp)
target_link_libraries(wae_evaluation PUBLIC wae_model wae_recognition)
