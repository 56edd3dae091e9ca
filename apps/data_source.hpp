#pragma once
// Where a command's motions come from: Human3.6M files under --data, or, without --data, the
// embedded synthetic default (written once under the output folder, then read by the same loader).

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "wae/motion/clips.hpp"

namespace app {

struct DataOptions {
  std::string data;  // a folder laid out S<n>/<action>_<k>.txt; empty: synthetic
  // The library's split (wae::default_split: Martinez et al.'s with S6 held out for validation).
  std::string subjects = wae::subject_list(wae::default_split().train);         // training subjects
  std::string validation = wae::subject_list(wae::default_split().validation);  // best.safetensors, --patience
  std::string test = wae::subject_list(wae::default_split().test);              // held-out subjects
  bool mirror = false;                           // train also on every sequence's mirror image
  std::string actions = "walking";               // or "all"
  std::string synthetic = "out/synthetic-data";  // where the synthetic default is written
};

void add_data_options(CLI::App& command, DataOptions& options);

// "S1,S6" → {1, 6}; throws naming the option and the token at fault.
std::vector<int> parse_subjects(const std::string& option, const std::string& list);
std::vector<std::string> parse_list(const std::string& list);
// As parse_list; "all" is the fifteen Human3.6M actions (h36m_actions()), and stands alone.
std::vector<std::string> parse_actions(const std::string& list);

// The folder the motions are read from: --data, or the synthetic default (written into
// options.synthetic first if it is not there).
std::string data_root(const DataOptions& options);

// Loads (and, for the synthetic default, first writes into options.synthetic) the motions.
wae::MotionData load_data(const DataOptions& options);

using wae::DataParts;  // which parts a command reads: wae/motion/clips.hpp

// Those parts (wae::load_motion_data), normalized with a trained model's statistics (not refitted).
// Empty options.actions means `trained_actions`, the actions the model was trained on (the default
// of the commands that read a checkpoint).
wae::MotionData load_data_with_stats(const DataOptions& options, const wae::Normalization& stats,
                                     const std::vector<std::string>& trained_actions, DataParts parts = DataParts::test,
                                     bool mirror = false);

// On stderr, one "note:" line for each subject × action without files and each sequence left out as
// a copy of a held-out one, so that a user sees what a run did not read.
void print_data_notes(const wae::MotionData& data);

}  // namespace app
