#pragma once
// The synthetic default dataset in a folder, written once and then read by every command.
//
//   const std::string root = wae::synthetic_folder("out/synthetic-data", wae::SyntheticOptions{});
//   auto seqs = wae::load_h36m(root, {1}, {"walking"});   // out/synthetic-data/S1/walking_1.txt, ...
//
// The folder's marker file `done`, written last and atomically, holds the version of its data:
// the options and a hash of a few short motions made by the generator, so a build whose generator
// makes other motions (or a change of options) writes the dataset again instead of reading the old
// one. Commands that start together take turns through a lock file next to the folder
// (`<dir>.lock`, flock): one writes, the others then find its marker.

#include <functional>
#include <string>

#include "wae/motion/synthetic.hpp"

namespace wae {

// "synthetic v1 seed 1 subjects 1,5 ... motions 0123456789abcdef": the options, and an FNV-1a hash
// of the text of a one-second sequence per action of the first subject, as the generator makes it.
std::string synthetic_version(const SyntheticOptions& options);

// Makes `dir` hold what generate(dir) writes, marked as `version`, and returns dir. When its marker
// holds `version` already, nothing is written. Otherwise the folder is emptied, generate(dir) writes
// it, and the marker is written. Callers in other threads or programs wait on `<dir>.lock` meanwhile.
// Throws std::runtime_error naming the path when the folder, the lock or the marker cannot be
// written (then no marker is left, and the next call writes the folder again); generate's own
// exceptions pass through the same way.
std::string generated_folder(const std::string& dir, const std::string& version,
                             const std::function<void(const std::string& dir)>& generate);

// generated_folder(dir, synthetic_version(options), write_synthetic_dataset(·, options)).
std::string synthetic_folder(const std::string& dir, const SyntheticOptions& options);

}  // namespace wae
