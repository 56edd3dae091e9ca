# wae: the sequential WAE for human motion, in five libraries that point down only:
#   wae_evaluation (evaluation/) measures, baselines and the evaluation protocol        → wae_model
#   wae_model    (model/)    the model, its MMD, trainer and trained-model inference   → nn, wae_motion
#   wae_motion   (motion/)   Human3.6M data, skeleton, rotations, BVH, synthetic motions → nn_io (and nn_io_gzip, the only zlib user)
#   wae_pictures (pictures/) PNG line plots and filmstrips: the only part that links Cairo → wae_motion
#   wae_viewer   (viewer/)   the browser page that plays BVH clips with three.js (embedded) → wae_motion
add_subdirectory(motion)
add_subdirectory(pictures)
add_subdirectory(model)
add_subdirectory(viewer)
add_subdirectory(evaluation)
