#pragma once
// Human3.6M exponential-map files: reading one file, and a folder of subjects and actions.
//
// A file is text, one frame a line, 99 comma-separated numbers, 50 Hz (docs/data.md §1): dims 0–2 the
// root translation, dims 3+3j..5+3j the exponential map of joint j (0..31). A folder is laid out
// S<subject>/<action>_<n>.txt, e.g. S5/walking_2.txt is subject 5, action "walking", sub-sequence 2;
// <action>_<n>.txt.gz is the same text gzip-compressed (the release ships twelve actions so).
//
// Shapes: N frames of a sequence, 99 values a frame. Frames are rows (row-major), so frame t is
// frames.row(t).
//
// Worked example:
//   auto seqs = wae::load_h36m("/data/h36m", {1, 6}, {"walking"});   // S1, S6 × walking_1, walking_2
//   seqs[0].subject == 1, seqs[0].action == "walking", seqs[0].index == 1;
//   seqs[0].frames.rows() == 3476, seqs[0].frames.cols() == 99      // 50 Hz, not yet downsampled
//
// Every problem throws, naming the file (and the line and column for bad numbers): nothing is
// skipped silently, because a half-read data set trains a model that looks fine and is not.

#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

#include "wae/motion/frames.hpp"

namespace wae {

struct Sequence {
  int subject = 0;        // 5 for S5
  std::string action;     // "walking"
  int index = 0;          // the sub-sequence n of <action>_<n>.txt
  std::string path;       // the file it was read from
  Frames frames;          // [N, 99] as read (50 Hz); after preprocessing [N', D] (see normalization.hpp)
  bool mirrored = false;  // left and right swapped (wae/motion/mirror.hpp), for training only
};

// The fifteen action names of Human3.6M as the files spell them.
const std::vector<std::string>& h36m_actions();

// Parses the text of one file: [N, 99]. `source` names the text in error messages ("S5/walking_1.txt").
// Throws std::runtime_error on an empty text, an empty line, a wrong number of values on a line,
// a value that is not a number, or a NaN / infinity.
Frames parse_expmap_text(std::string_view text, const std::string& source);

// Reads one file, a .txt or a .txt.gz: [N, 99]. Throws naming the file when it cannot be read, when a
// .gz is not gzip, corrupt or cut short, and as parse_expmap_text (naming the file and the line).
Frames read_expmap_file(const std::string& path);

// The folder that holds the S<subject> folders: `root` itself, or root/dataset (the layout of the
// released archive). Throws when neither holds an S<n> folder.
std::string h36m_dataset_dir(const std::string& root);

// Reads every <action>_<n>.txt and <action>_<n>.txt.gz of each subject and action requested, ordered
// by subject, then action as listed, then n. Throws on an unknown action (listing the known ones), a
// missing subject folder, a file name <action>_<x>.txt(.gz) whose x is not a positive integer, two
// files for one n (walking_1.txt and walking_1.txt.gz, naming both), and on any unreadable file.
// A subject with no file for an action throws (listing the actions it has), unless `missing` is
// given: then "S7/waiting" is appended to it and the rest is read (this copy of the data lacks
// S5 and S7 waiting). Throws when nothing at all is found.
std::vector<Sequence> load_h36m(const std::string& root, const std::vector<int>& subjects,
                                const std::vector<std::string>& actions, std::vector<std::string>* missing = nullptr);

// "S5/walking_1" (or "S5/walking_1 mirrored"): how messages and reports name a sequence.
std::string sequence_name(const Sequence& s);

}  // namespace wae
