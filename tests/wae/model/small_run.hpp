#pragma once
// What the trainer's tests share: a small synthetic folder (S1 to train on, S5 to validate on), a
// small batch's options, and a run's losses step by step, to compare two runs number for number.

#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "wae/model/trainer.hpp"
#include "wae/motion/synthetic.hpp"

namespace small_run {

// A folder of its own under the temporary directory (`name` and the process id), holding one
// sequence of each action for S1 and S5, `seconds` long.
inline std::string write_folder(const std::string& name, const std::vector<std::string>& actions, double seconds) {
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("motion-wae-" + name + "-" + std::to_string(::getpid()))).string();
  wae::SyntheticOptions s;
  s.subjects = {1, 5};
  s.actions = actions;
  s.sequences = 1;
  s.walking_seconds = seconds;
  s.other_seconds = seconds;
  wae::write_synthetic_dataset(dir, s);
  return dir;
}

// validate() scores the validation subjects only: S5 here.
inline wae::MotionData load(const std::string& dir, const std::vector<std::string>& actions) {
  wae::Split split;
  split.train = {1};
  split.validation = {5};
  return wae::load_motion_data(dir, split, actions);
}

inline wae::TrainOptions options() {
  wae::TrainOptions o;
  o.batch = 4;
  o.lr = 1e-2;
  return o;
}

inline std::vector<double> losses(wae::Trainer& t, int steps) {
  std::vector<double> out;
  for (int s = 0; s < steps; ++s) {
    const wae::StepLosses l = t.step();
    out.insert(out.end(), {l.reconstruction, l.mmd, l.grad_norm, l.lr});
  }
  return out;
}

}  // namespace small_run
