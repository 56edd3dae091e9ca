#pragma once
// A training run's checkpoints in its folder, and the rules that keep them (docs/training.md):
//
//   last.safetensors      every --checkpoint-every steps; the one it replaced is kept as
//   previous.safetensors  (a second name of it, given before last is replaced), so that a run
//                         killed at any moment leaves a complete last checkpoint;
//   best.safetensors      the weights of the best validation reconstruction so far, its value in
//                         the metadata "val_reconstruction";
//   diverged.safetensors  after a step whose loss or gradient was not finite: the checkpoint of the
//                         weights that failed, while last goes back to the good one before them;
//   final.safetensors     at the end (previous is then removed).
//
//   wae::RunFolder folder("out/train");
//   wae::Patience patience(folder.resumed_best(trainer.step_count()), 5, 100);
//   ... l = trainer.step() throws: std::string kept = folder.recover(trainer.step_count());
//   ... every 100 steps: if (patience.improves(v.reconstruction, step)) folder.save_best(trainer, v.reconstruction);
//                       if (patience.exhausted(step)) stop;
//   ... every 1000 steps: folder.save_last(trainer);
//   folder.save_final(trainer);

#include <limits>
#include <string>

#include "wae/model/trainer.hpp"

namespace wae {

// The best validation so far, when it was, and whether the run has waited long enough for a better
// one: `patience` validations `every` steps apart (0: forever).
struct BestValidation {
  double value = std::numeric_limits<double>::infinity();  // none yet
  long step = 0;
};

class Patience {
 public:
  Patience(BestValidation best, long patience, long every);
  // Whether `value` at `step` is better than the best so far; if so it becomes the best.
  bool improves(double value, long step);
  bool exhausted(long step) const;
  const BestValidation& best() const { return best_; }

 private:
  BestValidation best_;
  long patience_, every_;
};

class RunFolder {
 public:
  explicit RunFolder(std::string folder);
  std::string last() const, previous() const, best() const, diverged() const, final_checkpoint() const;

  // Saves the trainer as last, the last before it kept as previous.
  void save_last(const Trainer& trainer) const;
  void save_best(const Trainer& trainer, double val_reconstruction) const;
  // Saves final and removes previous.
  void save_final(const Trainer& trainer) const;
  // After a step failed at `step_count` steps taken: a last checkpoint of those very weights becomes
  // diverged and previous, when good, becomes last again. Returns what is kept, in a sentence.
  std::string recover(long step_count) const;
  // The best validation a run resumed at `step_count` continues from: best.safetensors' own, unless
  // it is absent or from beyond that step (a future the resumed run replaces).
  BestValidation resumed_best(long step_count) const;

 private:
  std::string path(const char* name) const;
  std::string folder_;
};

// `as` becomes a second name of `file`, replacing what it named in one step (rename). A hard link
// costs no copy; a file system without them gets a copy.
void keep_as(const std::string& file, const std::string& as);

}  // namespace wae
