// Reading the Human3.6M exponential-map text files; see h36m.hpp.
#include "wae/motion/h36m.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <filesystem>
#include <stdexcept>
#include <system_error>

#include "nn/io/gzip_file.hpp"
#include "nn/io/read_file.hpp"
#include "nn/io/text.hpp"

namespace wae {

namespace fs = std::filesystem;

const std::vector<std::string>& h36m_actions() {
  static const std::vector<std::string> names = {
      "directions",  "discussion", "eating",      "greeting", "phoning", "posing",     "purchases",      "sitting",
      "sittingdown", "smoking",    "takingphoto", "waiting",  "walking", "walkingdog", "walkingtogether"};
  return names;
}

namespace {

bool is_subject_folder(const fs::directory_entry& e) {
  const std::string name = e.path().filename().string();
  return e.is_directory() && name.size() > 1 && name[0] == 'S' &&
         std::all_of(name.begin() + 1, name.end(), [](char c) { return c >= '0' && c <= '9'; });
}

bool has_subject_folder(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return false;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (is_subject_folder(e)) return true;
  }
  return false;
}

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

// The names of the regular files in `dir`.
std::vector<std::string> file_names(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.is_regular_file()) out.push_back(e.path().filename().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

bool ends_with(const std::string& s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

bool is_gzip_name(const std::string& name) { return ends_with(name, ".txt.gz"); }

// The length of a motion file's ending, ".txt" (4) or ".txt.gz" (7); 0 for any other file.
std::size_t motion_suffix(const std::string& name) {
  if (is_gzip_name(name)) return 7;
  return ends_with(name, ".txt") ? 4 : 0;
}

}  // namespace

Frames parse_expmap_text(std::string_view text, const std::string& source) {
  if (text.empty()) throw std::runtime_error(fmt::format("{}: the file is empty (no frames)", source));
  const std::vector<io::Line> lines = io::lines(text);
  std::vector<double> values;
  values.reserve(lines.size() * kFrameDims);
  for (const io::Line& line : lines) {
    if (io::trim(line.text).empty()) {
      throw std::runtime_error(
          fmt::format("{}:{}: empty line (expected {} comma-separated values)", source, line.number, kFrameDims));
    }
    const std::vector<std::string_view> fields = io::split_fields(line.text, ',');
    if (fields.size() != static_cast<std::size_t>(kFrameDims)) {
      throw std::runtime_error(fmt::format("{}:{}: expected {} comma-separated values, found {}", source, line.number,
                                           kFrameDims, fields.size()));
    }
    for (std::size_t k = 0; k < fields.size(); ++k)
      values.push_back(io::parse_number(fields[k], source, line.number, k + 1));
  }
  return Eigen::Map<const Frames>(values.data(), static_cast<Eigen::Index>(lines.size()), kFrameDims);
}

Frames read_expmap_file(const std::string& path) {
  return parse_expmap_text(is_gzip_name(path) ? io::read_gzip_file(path) : io::read_file(path), path);
}

std::string h36m_dataset_dir(const std::string& root) {
  std::error_code ec;
  if (!fs::is_directory(root, ec)) {
    throw std::runtime_error(fmt::format("H3.6M folder '{}' does not exist or is not a folder", root));
  }
  if (has_subject_folder(root)) return root;
  const fs::path nested = fs::path(root) / "dataset";
  if (has_subject_folder(nested)) return nested.string();
  throw std::runtime_error(
      fmt::format("H3.6M folder '{}' holds no S<subject> folder (nor does its 'dataset' folder)", root));
}

std::vector<Sequence> load_h36m(const std::string& root, const std::vector<int>& subjects,
                                const std::vector<std::string>& actions, std::vector<std::string>* missing) {
  const auto& known = h36m_actions();
  for (std::size_t i = 0; i < actions.size(); ++i) {
    if (std::find(known.begin(), known.end(), actions[i]) == known.end()) {
      throw std::invalid_argument(
          fmt::format("unknown H3.6M action '{}'; the known actions are: {}", actions[i], join(known)));
    }
    if (std::find(actions.begin(), actions.begin() + static_cast<std::ptrdiff_t>(i), actions[i]) !=
        actions.begin() + static_cast<std::ptrdiff_t>(i)) {
      throw std::invalid_argument(fmt::format("H3.6M action '{}' is listed twice", actions[i]));
    }
  }
  for (std::size_t i = 0; i < subjects.size(); ++i) {
    if (std::count(subjects.begin(), subjects.end(), subjects[i]) > 1) {
      throw std::invalid_argument(fmt::format("H3.6M subject S{} is listed twice", subjects[i]));
    }
  }
  const fs::path dir = h36m_dataset_dir(root);
  std::vector<Sequence> out;
  for (int subject : subjects) {
    const fs::path sdir = dir / fmt::format("S{}", subject);
    std::error_code ec;
    if (!fs::is_directory(sdir, ec)) {
      std::vector<std::string> present;
      for (const auto& e : fs::directory_iterator(dir)) {
        if (is_subject_folder(e)) present.push_back(e.path().filename().string());
      }
      std::sort(present.begin(), present.end());
      throw std::runtime_error(
          fmt::format("no folder S{} in '{}' (subjects present: {})", subject, dir.string(), join(present)));
    }
    const std::vector<std::string> names = file_names(sdir);
    for (const std::string& action : actions) {
      const std::string prefix = action + "_";
      std::vector<std::pair<int, fs::path>> files;
      for (const std::string& name : names) {
        const std::size_t suffix = motion_suffix(name);
        if (name.rfind(prefix, 0) != 0 || suffix == 0 || name.size() < prefix.size() + suffix) continue;
        const std::string_view number(name.data() + prefix.size(), name.size() - prefix.size() - suffix);
        const fs::path path = sdir / name;
        int n = 0;
        const auto [end, err] = std::from_chars(number.data(), number.data() + number.size(), n);
        if (number.empty() || err != std::errc() || end != number.data() + number.size() || n < 1) {
          throw std::runtime_error(fmt::format("{}: expected the name {}_<n>.txt or .txt.gz with n a positive integer",
                                               path.string(), action));
        }
        for (const auto& f : files) {
          if (f.first == n) {
            throw std::runtime_error(fmt::format("{} and {} are both sub-sequence {} of S{} {}", f.second.string(),
                                                 path.string(), n, subject, action));
          }
        }
        files.emplace_back(n, path);
      }
      if (files.empty() && missing != nullptr) {
        missing->push_back(fmt::format("S{}/{}", subject, action));
        continue;
      }
      if (files.empty()) {
        std::vector<std::string> present;
        for (const std::string& name : names) {
          const std::size_t us = name.rfind('_');
          if (us == std::string::npos || motion_suffix(name) == 0) continue;
          const std::string a = name.substr(0, us);
          if (std::find(present.begin(), present.end(), a) == present.end()) present.push_back(a);
        }
        throw std::runtime_error(
            fmt::format("no file {}_<n>.txt or .txt.gz in '{}' (S{} has: {})", action, sdir.string(), subject,
                        present.empty() ? std::string("no <action>_<n>.txt or .txt.gz files") : join(present)));
      }
      std::sort(files.begin(), files.end());
      for (const auto& [n, path] : files) {
        out.push_back({subject, action, n, path.string(), read_expmap_file(path.string())});
      }
    }
  }
  if (out.empty()) {
    throw std::runtime_error(fmt::format("no H3.6M file for the subjects and actions requested in '{}'", dir.string()));
  }
  return out;
}

std::string sequence_name(const Sequence& s) {
  return fmt::format("S{}/{}_{}{}", s.subject, s.action, s.index, s.mirrored ? " mirrored" : "");
}

}  // namespace wae
