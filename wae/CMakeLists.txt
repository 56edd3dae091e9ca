# wae: the sequential WAE for human motion, in six libraries that point down only:
#   wae_evaluation (evaluation/) measures, baselines and the evaluation protocol        → wae_model
#   wae_model    (model/)    the model, its MMD, trainer and trained-model inference   → nn, wae_motion
#   wae_motion   (motion/)   Human3.6M data, skeleton, rotations, BVH, synthetic motions → nn_io (and nn_io_gzip, the only zlib user)
#   wae_recognition (recognition/) the action recognizer that judges samples           → nn, wae_motion
#   wae_pictures (pictures/) PNG line plots, filmstrips, confusion matrices: the only part that links Cairo → wae_motion
#   wae_viewer   (viewer/)   the browser page that plays BVH clips with three.js (embedded) → wae_motion
add_subdirectory(motion)
add_subdirectory(pictures)
add_subdirectory(model)
add_subdirectory(recognition)
add_subdirectory(viewer)
add_subdirectory(evaluation)
