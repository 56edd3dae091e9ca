#pragma once
// The evaluation protocol of `motion-wae evaluate`: how well a trained model reconstructs held-out
// motion, beside what needs no model (the mean pose, the nearest training clip, each clip's own
// still pose, PCA with as many numbers); how close its codes are to the prior; and whether its
// samples pass for real motion, beside the same tests on real motion and on PCA's samples, so that
// each number's scale is in view. docs/results.md reads them; docs/data.md defines them.
//
// Units: reconstruction errors are joint_distance (the training loss's: the mean over frames and
// joints of the Euclidean distance in normalized joint-angle space); Euler errors are radians.
//
//   wae::TrainedModel m = wae::load_trained_model(path);
//   wae::Evaluation e = wae::evaluate(m, data);         // data: the held-out and training parts
//   e.all.model / e.all.mean_pose                       // the model's error over the mean pose's
//   nlohmann::json j = wae::to_json(e);

#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "wae/evaluation/motion_metrics.hpp"
#include "wae/model/trained_model.hpp"
#include "wae/motion/clips.hpp"

namespace wae {

struct EvaluationOptions {
  std::uint64_t seed = 1;          // prior samples, C2ST folds
  long samples = 256;              // prior samples for diversity, the C2ST and the Fréchet distance
  double temperature = 1;          // of those samples and of the fitted codes' (prior_samples: N(0, t² I))
  int nearest_stride = 1;          // the nearest-clip search's grid (1: every start)
  size_t max_clips = 0;            // held-out clips scored, evenly spread (0: every clip on the T-frame grid)
  int pca_stride = 10;             // PCA is fitted on the training clips starting every pca_stride frames …
  size_t max_pca_clips = 8192;     // … at most this many, evenly spread
  size_t max_fitted_clips = 4096;  // training clips encoded for the density fitted to their codes
};

// Sums over the clips of one action (or of all); a report divides by `clips`. The *_mm sums are
// the mean per-joint position error (MPJPE, mm) through the skeleton, the root at the origin.
struct Reconstruction {
  long clips = 0;
  double model = 0, mean_pose = 0, nearest = 0, still = 0, pca = 0, pca_double = 0, euler = 0, euler_mean_pose = 0;
  double model_mm = 0, mean_pose_mm = 0, still_mm = 0, pca_mm = 0;
  void add(const Reconstruction& r);
};

// A two-sample comparison of clip features (NaN where there were too few clips).
struct Realism {
  long rows = 0;  // clips a side
  double c2st = std::numeric_limits<double>::quiet_NaN(), frechet = c2st;
  FrechetParts frechet_parts = {frechet, frechet, frechet};  // frechet's three parts (motion_metrics.hpp)
};

// Which kind of feature gives generated clips away: for each of clip_features' four groups of D
// columns, the C2ST on that group alone and, for the three magnitudes, the generated mean over the
// real one (the median over dims, so that dims that barely move do not outweigh the rest).
struct FeatureGroup {
  std::string name;
  double c2st = std::numeric_limits<double>::quiet_NaN(), ratio = c2st;
};

// One set of generated clips (prior samples, fitted-density samples, PCA's samples,
// reconstructions) against the real ones.
struct GeneratedSet {
  static constexpr size_t kOffsets = 5;
  std::string name;
  Realism held_out;  // against the held-out clips
  Realism training;  // against the training clips (the people the model learned)
  double diversity = std::numeric_limits<double>::quiet_NaN();
  std::vector<FeatureGroup> groups;  // against the held-out clips
  // The single features furthest off (motion_metrics.hpp: feature_offsets), kOffsets of them,
  // against the held-out clips and against the training clips.
  std::vector<FeatureOffset> offsets, offsets_training;
  double spectrum_kl = std::numeric_limits<double>::quiet_NaN();           // KL(held-out ‖ set)
  double spectrum_kl_training = std::numeric_limits<double>::quiet_NaN();  // KL(training ‖ set)
  // The median distance of the set's clips to their nearest training clip over the same for the
  // held-out clips: a decoder that copies training clips scores near 0. Computed for the prior's
  // and PCA's samples (each a nearest-clip search); NaN for the others.
  double memorization = std::numeric_limits<double>::quiet_NaN();
};

struct Evaluation {
  size_t clips = 0, clips_available = 0;  // held-out clips scored, of those on the grid
  bool mirrored_training = false;         // the baselines' training clips include mirror images
  std::map<std::string, Reconstruction> per_action;
  Reconstruction all;
  double nearest_seconds = 0;
  long pca_components = 0, pca_double_components = 0, pca_clips = 0;  // Z and 2Z unless the clips allow fewer
  double code_mmd = 0, fitted_code_mmd = std::numeric_limits<double>::quiet_NaN();
  double real_diversity = 0;
  size_t realism_clips = 0, fitted_clips = 0;
  Realism reference, new_person;  // two halves of the training clips; training against held-out
  double spectrum_kl_reference = std::numeric_limits<double>::quiet_NaN();   // KL(half 1 ‖ half 2)
  double spectrum_kl_new_person = std::numeric_limits<double>::quiet_NaN();  // KL(held-out ‖ training)
  GeneratedSet samples, fitted, pca_samples, reconstructions;
};

// data: the held-out part (data.test) and the training part (data.train) in the model's
// normalization. Throws when fewer than 2 held-out clips have the model's T frames; a baseline the
// data cannot support (PCA without 2 training clips, spectra without training clips) is NaN.
Evaluation evaluate(const TrainedModel& model, const MotionData& data, const EvaluationOptions& options = {});

// The mean over frames and the 32 joints of the distance (mm) between the joints of two raw clips
// [T, 99], each frame's root at the origin.
double position_error(const Frames& a, const Frames& b);

// The median distance of `clips` to their nearest clip of `train` (nearest_clips, at `stride`) over
// the median of the same for `held_out`: 0 for copies of training clips, 1 for clips as far from the
// training people as the held-out person's are; NaN when the held-out clips are in the training data.
double memorization(const std::vector<Frames>& clips, const std::vector<Frames>& held_out,
                    const std::vector<Sequence>& train, int stride);

// Every number, as `evaluate --json` prints it (NaN as null).
nlohmann::json to_json(const Evaluation& e);
nlohmann::json to_json(const Reconstruction& r);

}  // namespace wae
