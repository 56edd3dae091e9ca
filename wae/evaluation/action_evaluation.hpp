#pragma once
// Samples of each action judged as ACTOR (Petrovich et al. 2021) judges them, by an action
// recognizer trained on real clips (wae/recognition). Each repetition draws `per_action` clips of
// every action, and measures on the recognizer's features (action_measures.hpp):
//
//   accuracy       of the labels the recognizer gives against the action asked for
//   FID            frechet_distance against the features of every real training clip on the grid
//   diversity      over `diversity_pairs` random pairs of the repetition's clips
//   multimodality  over `multimodality_pairs` random pairs within each action
//
// and the report gives each as its mean over the repetitions with a 95 % interval. Four sets are
// measured alike: the real held-out clips (drawn from the test part: the recognizer's own accuracy,
// the ceiling, and the FID of a new person, the reference), real training clips (the people the
// model learned, whose variety its samples reproduce if it learned them well), the model's samples
// of each action, and the prior's samples (asked for no action: FID and diversity only).
//
// The samples of an action come, from a conditional model, from prior draws under the action's
// label (with fitted_codes, from fit_action_codes' draws under it); from another, from
// fit_action_codes (a Gaussian fitted to that action's training codes): how a model trained
// without the condition answers a request for an action, the baseline.

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "wae/evaluation/action_measures.hpp"
#include "wae/model/trained_model.hpp"
#include "wae/motion/clips.hpp"
#include "wae/recognition/trained_recognizer.hpp"

namespace wae {

struct ActionEvaluationOptions {
  std::uint64_t seed = 1;
  int repetitions = 20;           // ACTOR's
  long per_action = 50;           // clips of each action a repetition
  long diversity_pairs = 200;     // ACTOR's S_d
  long multimodality_pairs = 20;  // ACTOR's S_l
  int stride = 25;                // training clips (codes fitted, real features) start every this many frames
  double temperature = 1;         // of every draw of codes, the prior's and the fitted Gaussians' (prior_samples)
  // A conditional model's samples of an action decode draws of the Gaussian fitted to that action's
  // training codes, under its label, rather than prior draws (an unconditional model's always do).
  bool fitted_codes = false;
};

struct ActionScores {
  Interval accuracy, fid, diversity, multimodality;  // NaN means where a set has no labels
  std::vector<double> accuracy_by_action;            // the mean over repetitions, in ActionEvaluation::actions' order
};

struct ActionEvaluation {
  std::vector<std::string> actions;  // scored: the recognizer's, the model's, with held-out and training clips
  long training_clips = 0;           // real training clips whose features FID compares with
  std::vector<double> real_recall;   // the recognizer's recall of each action on every held-out clip
  bool conditional = false;          // the samples are decoded under the action's label
  bool fitted_codes = false;         // their codes are draws of the Gaussian fitted to the action's codes
  double temperature = 1;            // the draws' (ActionEvaluationOptions::temperature)
  ActionScores real, training, samples, prior;  // training: real clips of the people the model learned
};

// data: the model's normalization, with data.train and data.test. Throws when the recognizer's
// clip length is not the model's, or no action is known to both with clips in both parts.
ActionEvaluation evaluate_actions(const TrainedModel& model, const TrainedRecognizer& recognizer,
                                  const MotionData& data, const ActionEvaluationOptions& options = {});

// Where the samples' codes came from, in words: "prior draws under the action's label" and so on.
std::string samples_from(const ActionEvaluation& e);
nlohmann::json to_json(const ActionEvaluation& e);

}  // namespace wae
