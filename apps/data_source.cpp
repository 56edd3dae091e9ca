#include "apps/data_source.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "wae/motion/copies.hpp"
#include "wae/motion/h36m.hpp"
#include "wae/motion/mirror.hpp"
#include "wae/motion/synthetic_folder.hpp"

namespace app {

void add_data_options(CLI::App& cmd, DataOptions& o) {
  cmd.add_option("--data", o.data, "Human3.6M folder (S<n>/<action>_<k>.txt); default: the synthetic motions")
      ->check(CLI::ExistingDirectory);
  cmd.add_option("--subjects", o.subjects, "training subjects")->capture_default_str();
  cmd.add_option("--validation-subjects", o.validation, "validation subjects (empty: none)")->capture_default_str();
  cmd.add_option("--test-subjects", o.test, "held-out subjects")->capture_default_str();
  cmd.add_option("--actions", o.actions,
                 o.actions.empty()
                     ? "actions, comma-separated, or all (the fifteen of Human3.6M); default: the checkpoint's"
                     : "actions, comma-separated, or all (the fifteen of Human3.6M)")
      ->capture_default_str();
  cmd.add_option("--synthetic-dir", o.synthetic, "where the synthetic default is written (without --data)")
      ->capture_default_str();
}

std::vector<std::string> parse_list(const std::string& list) {
  std::vector<std::string> out;
  std::size_t begin = 0;
  while (begin <= list.size()) {
    std::size_t end = list.find(',', begin);
    if (end == std::string::npos) end = list.size();
    if (end > begin) out.push_back(list.substr(begin, end - begin));
    begin = end + 1;
  }
  return out;
}

std::vector<std::string> parse_actions(const std::string& list) {
  const std::vector<std::string> actions = parse_list(list);
  if (std::find(actions.begin(), actions.end(), "all") == actions.end()) return actions;
  if (actions.size() > 1) throw CLI::ValidationError("--actions", fmt::format("'all' stands alone, not in '{}'", list));
  return wae::h36m_actions();
}

std::vector<int> parse_subjects(const std::string& option, const std::string& list) {
  std::vector<int> out;
  for (const std::string& s : parse_list(list)) {
    std::size_t used = 0;
    int n = -1;
    try {
      if (s.size() >= 2 && (s[0] == 'S' || s[0] == 's')) n = std::stoi(s.substr(1), &used);
    } catch (const std::exception&) {
      n = -1;
    }
    if (n < 0 || used + 1 != s.size())
      throw CLI::ValidationError(option, fmt::format("'{}' is not a subject like S1", s));
    out.push_back(n);
  }
  return out;
}

namespace {

wae::Split split_of(const DataOptions& o) {
  wae::Split s;
  s.train = parse_subjects("--subjects", o.subjects);
  s.validation = parse_subjects("--validation-subjects", o.validation);
  s.test = parse_subjects("--test-subjects", o.test);
  return s;
}

}  // namespace

// The synthetic default is written once into its folder and again when the generator changes
// (wae/motion/synthetic_folder.hpp), so every command reads the same motions.
std::string data_root(const DataOptions& o) {
  return o.data.empty() ? wae::synthetic_folder(o.synthetic, wae::SyntheticOptions{}) : o.data;
}

wae::MotionData load_data(const DataOptions& o) {
  const std::string root = data_root(o);
  return wae::load_motion_data(root, split_of(o), parse_actions(o.actions), o.mirror);
}

wae::MotionData load_data_with_stats(const DataOptions& o, const wae::Normalization& stats,
                                     const std::vector<std::string>& trained_actions, DataParts parts, bool mirror) {
  const std::vector<std::string> actions = o.actions.empty() ? trained_actions : parse_actions(o.actions);
  return wae::load_motion_data(data_root(o), split_of(o), actions, stats, parts, mirror);
}

void print_data_notes(const wae::MotionData& data) {
  // "S7/waiting", "S7/smoking" → "note: S7 has no files for waiting, smoking", a line a subject.
  std::vector<std::pair<std::string, std::string>> by_subject;
  for (const std::string& m : data.missing) {
    const std::size_t slash = m.find('/');
    const std::string subject = m.substr(0, slash), action = slash == std::string::npos ? "" : m.substr(slash + 1);
    if (by_subject.empty() || by_subject.back().first != subject)
      by_subject.push_back({subject, action});
    else
      by_subject.back().second += ", " + action;
  }
  for (const auto& [subject, actions] : by_subject)
    fmt::print(stderr, "note: {} has no files for {}\n", subject, actions);
  for (const std::string& d : data.dropped) fmt::print(stderr, "note: left out, a copy of a held-out file: {}\n", d);
}

}  // namespace app
