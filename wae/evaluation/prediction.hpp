#pragma once
// Motion prediction through the manifold (docs/applications.md §2): for each window, the code whose
// decoding matches the window's last K observed frames is fitted by Adam on z through the frozen
// decoder (wae/model/code_fit.hpp), and the decoding's last T − K frames are the prediction, read
// two ways:
//   model:    the decoded frames K … T − 1 as they are;
//   anchored: the last observed frame x_{K−1} plus α times the decoder's motion from its own frame
//             K − 1, in normalized units: x_{K−1} + α (y_t − y_{K−1}) (α = 1 the plain shift; α = 0
//             the zero-velocity baseline itself).
// Each is scored by the Euler-angle error (euler_error.hpp) beside zero-velocity, per frame averaged
// over a case's windows, and per window at the last frame predicted, so that the window that blows
// up is named.
//
//   std::vector<wae::PredictionCase> cases = {{"walking", wae::martinez_test_windows(raw, 10)}};
//   wae::PredictionResult r = wae::predict_windows(model, cases, {});   // K 40 of T 50, α 0.5
//   r.cases[0].error.anchored(9)    // the anchored reading's mean error at 400 ms
//   r.cases[0].worst("anchored")    // its worst window, and that window's zero-velocity error

#include <cstdint>
#include <string>
#include <vector>

#include "wae/evaluation/euler_error.hpp"
#include "wae/model/code_fit.hpp"
#include "wae/model/trained_model.hpp"

namespace wae {

struct PredictionOptions {
  long observed = 40;         // K of the model's T frames seen (1.6 s of 2 s); the rest are predicted
  long starts = 4;            // codes fitted a window: the encoder's, then prior draws
  double motion_scale = 0.5;  // α of the anchored reading (chosen on the validation subject S6)
  std::uint64_t seed = 1;     // the prior draws'
  CodeFitOptions fit = [] {   // Adam at 0.01 (chosen on S6), the rest code_fit's defaults
    CodeFitOptions f;
    f.lr = 0.01;
    return f;
  }();
};

// One subject's action: a name ("walking", "S5/walking") and its windows (at least K observed frames).
struct PredictionCase {
  std::string name;
  std::vector<TestWindow> windows;
};

// A reading's errors, one per method: [F] per frame (a case's mean over its windows), or one per
// window.
struct MethodErrors {
  Eigen::VectorXd zero_velocity, model, anchored;
  const Eigen::VectorXd& of(const std::string& method) const;  // "zero_velocity", "model", "anchored"
};

struct WorstWindow {
  long index = -1;           // in the case's windows
  double error = 0;          // the method's error there at the last frame predicted
  double zero_velocity = 0;  // zero-velocity's error on the same window and frame
};

struct PredictedCase {
  std::string name;
  std::vector<Frames> model, anchored;  // each window's prediction [F, 99], raw
  std::vector<double> seen_error;       // each window's seen-frame distance after the fit
  std::vector<int> start;               // each window's winning start (0: the encoder's code)
  MethodErrors error;                   // [F] means over the windows
  MethodErrors last_frame;              // [windows] each window's error at frame F − 1
  // The window where `method` errs most at the last frame predicted.
  WorstWindow worst(const std::string& method) const;
};

struct PredictionResult {
  long observed = 0, predicted = 0;  // K, F = T − K
  std::vector<PredictedCase> cases;
  MethodErrors mean;      // [F] the cases' means, averaged over the cases
  double seen_error = 0;  // the fit's seen-frame distance, averaged over every window
};

// Throws std::invalid_argument naming the option when K is not in [1, T) or beyond a window's
// observed frames, a window's future is shorter than T − K, or no case has a window.
PredictionResult predict_windows(const TrainedModel& m, const std::vector<PredictionCase>& cases,
                                 const PredictionOptions& options);

// The anchored reading of one decoding y [T, D] (normalized) of a window whose last seen frame,
// normalized, is `last_seen` [1, D]: rows K … T − 1 of  last_seen + α (y − y_{K−1}), [T − K, D].
Frames anchored_reading(const Frames& decoded, const Frames& last_seen, long observed, double motion_scale);

}  // namespace wae
