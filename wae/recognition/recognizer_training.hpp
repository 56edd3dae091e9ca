#pragma once
// Training the action recognizer: random clips of the training subjects labelled with their
// action, softmax cross-entropy, Adam with the gradient's norm clipped, and the weights of the best
// accuracy on the validation subjects kept (the test subjects choose nothing).

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "wae/motion/clips.hpp"
#include "wae/recognition/trained_recognizer.hpp"

namespace wae {

struct RecognizerOptions {
  long steps = 6000;
  long batch = 64;
  double lr = 1e-3;
  double clip = 1;     // the gradient's largest norm (0: no clipping)
  double dropout = 0;  // on the clip and on the features, in training (0.3 and 0.5 did not help on S6)
  std::uint64_t seed = 1;
  long validate_every = 250;  // and at the last step
  int stride = 10;            // held-out clips start at every stride-th frame
  // Each training clip plays at a speed drawn uniformly from [speed_min, speed_max] (ClipSampler's
  // frames_at_speed): people do an action at their own pace, and a new person's is not the training
  // people's. 1 and 1: as recorded.
  double speed_min = 1, speed_max = 1;
  double weight_decay = 0;  // AdamW's decoupled decay
  // The share of training clips moved to another training person's average pose of their action
  // (wae/recognition/person_offsets.hpp): 0, none; 1, every clip.
  double person_offsets = 0;
};

// Clips with their labels: labels[n] is the index in the recognizer's actions of clips[n]'s action.
struct LabelledClips {
  std::vector<Frames> clips;  // [T, D] each
  std::vector<int> labels;
};

// Every clip of `frames` frames starting at a multiple of `stride` in `sequences`, labelled by its
// sequence's action; throws naming a sequence whose action is not in `actions`.
LabelledClips labelled_clips(const std::vector<Sequence>& sequences, const std::vector<std::string>& actions,
                             int frames, int stride);

struct RecognizerStep {
  long step = 0;
  double loss = 0;      // the batch's mean cross-entropy
  double accuracy = 0;  // on the validation clips; NaN at a step that did not validate
};

// Trains a recognizer of data.actions on data.train (with data.stats); returns the weights of the
// best validation accuracy, or the last ones when data.validation is empty. `report` sees every
// step. Throws when data has fewer than two actions, or its clips cannot fill a batch.
TrainedRecognizer train_recognizer(const MotionData& data, const RecognizerConfig& config,
                                   const RecognizerOptions& options,
                                   const std::function<void(const RecognizerStep&)>& report = {});

}  // namespace wae
