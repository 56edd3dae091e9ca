// Reading the Human3.6M exponential-map text files; see h36m.hpp.
#include "wae/motion/h36m.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <system_error>

namespace wae {

namespace fs = std::filesystem;

const std::vector<std::string>& h36m_actions() {
  static const std::vector<std::string> names = {
      "directions",  "discussion", "eating",      "greeting", "phoning", "posing",     "purchases",      "sitting",
      "sittingdown", "smoking",    "takingphoto", "waiting",  "walking", "walkingdog", "walkingtogether"};
  return names;
}

namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

// One value of a line; `column` is 1-based for the message.
double parse_value(std::string_view field, const std::string& source, std::size_t line, std::size_t column) {
  const std::string_view v = trim(field);
  double x = 0.0;
  const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), x);
  if (v.empty() || ec == std::errc::invalid_argument || end != v.data() + v.size()) {
    throw std::runtime_error(fmt::format("{}:{}: value {} '{}' is not a number", source, line, column, v));
  }
  if (ec == std::errc::result_out_of_range) {
    throw std::runtime_error(
        fmt::format("{}:{}: value {} '{}' is out of the range of a double", source, line, column, v));
  }
  if (!std::isfinite(x)) {
    throw std::runtime_error(fmt::format("{}:{}: value {} is '{}', not a finite number", source, line, column, v));
  }
  return x;
}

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

}  // namespace

Frames parse_expmap_text(std::string_view text, const std::string& source) {
  if (text.empty()) throw std::runtime_error(fmt::format("{}: the file is empty (no frames)", source));
  std::vector<double> values;
  values.reserve(text.size() / 9);  // "-0.1234567," is about 10 characters a value
  std::size_t line = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    ++line;
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string_view::npos) eol = text.size();
    std::string_view row = text.substr(pos, eol - pos);
    pos = eol + 1;
    if (!row.empty() && row.back() == '\r') row.remove_suffix(1);
    if (trim(row).empty()) {
      throw std::runtime_error(
          fmt::format("{}:{}: empty line (expected {} comma-separated values)", source, line, kH36mValues));
    }
    std::size_t column = 0;
    std::size_t start = 0;
    while (true) {
      const std::size_t comma = row.find(',', start);
      const std::string_view field =
          row.substr(start, comma == std::string_view::npos ? row.size() - start : comma - start);
      ++column;
      if (column > static_cast<std::size_t>(kH36mValues)) {
        const std::size_t found = static_cast<std::size_t>(std::count(row.begin(), row.end(), ',')) + 1;
        throw std::runtime_error(
            fmt::format("{}:{}: expected {} comma-separated values, found {}", source, line, kH36mValues, found));
      }
      values.push_back(parse_value(field, source, line, column));
      if (comma == std::string_view::npos) break;
      start = comma + 1;
    }
    if (column != static_cast<std::size_t>(kH36mValues)) {
      throw std::runtime_error(
          fmt::format("{}:{}: expected {} comma-separated values, found {}", source, line, kH36mValues, column));
    }
  }
  const Eigen::Index n = static_cast<Eigen::Index>(line);
  return Eigen::Map<const Frames>(values.data(), n, kH36mValues);
}

Frames read_expmap_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(fmt::format("{}: cannot open the file", path));
  std::string text;
  in.seekg(0, std::ios::end);
  text.resize(static_cast<std::size_t>(in.tellg()));
  in.seekg(0, std::ios::beg);
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (!in) throw std::runtime_error(fmt::format("{}: read error", path));
  return parse_expmap_text(text, path);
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
        if (name.rfind(prefix, 0) != 0 || !ends_with(name, ".txt")) continue;
        const std::string_view number(name.data() + prefix.size(), name.size() - prefix.size() - 4);
        const fs::path path = sdir / name;
        int n = 0;
        const auto [end, err] = std::from_chars(number.data(), number.data() + number.size(), n);
        if (number.empty() || err != std::errc() || end != number.data() + number.size() || n < 1) {
          throw std::runtime_error(
              fmt::format("{}: expected the name {}_<n>.txt with n a positive integer", path.string(), action));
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
          if (us == std::string::npos || !ends_with(name, ".txt")) continue;
          const std::string a = name.substr(0, us);
          if (std::find(present.begin(), present.end(), a) == present.end()) present.push_back(a);
        }
        throw std::runtime_error(
            fmt::format("no file {}_<n>.txt in '{}' (S{} has: {})", action, sdir.string(), subject,
                        present.empty() ? std::string("no <action>_<n>.txt files") : join(present)));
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
