#pragma once
// The final recipe of docs/results.md, every choice made on the validation subject S6: what
// `motion-wae train --data DIR` trains with no other option, and where a library user starts.
//
//   wae::Recipe r = wae::recipe();
//   wae::MotionData data = wae::load_motion_data(dir, wae::default_split(), r.actions, r.mirror);
//   wae::Trainer trainer(r.config, options, data.train, ...);   // then r.steps steps
//
// ModelConfig's own defaults are the model's sizes and decoder (H 256, residual) with the seed's
// loss alone: a model built to be read, tested or decoded needs no loss term, and the position term
// and the critic need what only a Trainer holds (the data's statistics, the critic's optimizer).
// The recipe adds the terms that measured better.

#include <string>
#include <vector>

#include "wae/model/config.hpp"

namespace wae {

struct Recipe {
  // ModelConfig's sizes and residual decoder, with the joint-position term at 5 and the critic at
  // 0.1 on reconstructions and prior samples (issue 28's rounds 3 and 4) and the speed-matching
  // term at 5 (round 6). Not the acceleration-matching term: at the full budget it made S6's
  // samples smoother than people move (round 7).
  ModelConfig config;
  // All fifteen actions in one manifold, with each training sequence's mirror image (issue 11).
  std::vector<std::string> actions;
  bool mirror = true;
  long steps = 30000;  // under an hour on one thread, the other core busy
  // With the action as a condition (config.actions > 0), issue 29's ablation: the decoder reads
  // the action at every step, and the MMD within each action weighs 1.
  bool condition_every_step = true;
  double conditional_mmd = 1;
};

Recipe recipe();

}  // namespace wae
