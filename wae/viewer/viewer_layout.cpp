#include "wae/viewer/viewer_layout.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "nn/io/atomic_file.hpp"
#include "nn/io/read_file.hpp"

namespace wae {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string stem(const std::string& file) { return fs::path(file).stem().string(); }

// A plain file name: the page reads its clips from its own folder, never from elsewhere.
bool is_file_name(const std::string& s) {
  return !s.empty() && s != "." && s != ".." && s.find('/') == std::string::npos && s.find('\\') == std::string::npos;
}

[[noreturn]] void bad(const std::string& source, const std::string& where, const std::string& what) {
  throw std::runtime_error(fmt::format("{}: {}{}", source, where.empty() ? "" : where + ": ", what));
}

}  // namespace

ViewerLayout grid_layout(const std::string& title, const std::vector<ViewerClip>& clips, std::size_t columns) {
  if (columns == 0) throw std::invalid_argument("grid_layout: 0 columns");
  ViewerLayout layout{title, {}};
  for (std::size_t k = 0; k < clips.size(); ++k) {
    if (k % columns == 0) layout.rows.emplace_back();
    layout.rows.back().clips.push_back(clips[k]);
  }
  return layout;
}

ViewerLayout folder_layout(const std::string& folder) {
  std::vector<std::string> files;
  for (const fs::directory_entry& e : fs::directory_iterator(folder))
    if (e.is_regular_file() && e.path().extension() == ".bvh") files.push_back(e.path().filename().string());
  if (files.empty()) throw std::runtime_error(fmt::format("{}: no .bvh files (and no view.json)", folder));
  std::sort(files.begin(), files.end());
  std::vector<ViewerClip> clips;
  for (const std::string& f : files) clips.push_back({f, stem(f), -1});
  const auto columns = static_cast<std::size_t>(std::ceil(std::sqrt(double(files.size()))));
  fs::path name = fs::absolute(folder).lexically_normal();
  if (name.filename().empty()) name = name.parent_path();  // "out/samples/" is named "samples" too
  return grid_layout(name.filename().string(), clips, columns);
}

std::string layout_json(const ViewerLayout& layout) {
  json rows = json::array();
  for (const ViewerRow& row : layout.rows) {
    json clips = json::array();
    for (const ViewerClip& c : row.clips) {
      json clip = {{"file", c.file}, {"label", c.label}};
      if (c.boundary >= 0) clip["boundary"] = c.boundary;
      clips.push_back(clip);
    }
    rows.push_back({{"label", row.label}, {"clips", clips}});
  }
  return json{{"title", layout.title}, {"rows", rows}}.dump(2) + "\n";
}

ViewerLayout parse_layout(const std::string& text, const std::string& source) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {  // parse_error, or out_of_range for a number beyond double
    bad(source, "", fmt::format("not JSON: {}", e.what()));
  }
  const auto text_field = [&](const json& object, const char* key, const std::string& where,
                              const std::string& fallback) {
    if (!object.contains(key)) return fallback;
    if (!object[key].is_string()) bad(source, where, fmt::format("\"{}\" is not a string", key));
    return object[key].get<std::string>();
  };
  if (!j.is_object()) bad(source, "", "not a JSON object");
  ViewerLayout layout;
  layout.title = text_field(j, "title", "", "");
  if (!j.contains("rows") || !j["rows"].is_array() || j["rows"].empty())
    bad(source, "", "\"rows\" is not a non-empty array");
  for (std::size_t r = 0; r < j["rows"].size(); ++r) {
    const json& row = j["rows"][r];
    const std::string where = fmt::format("rows[{}]", r);
    if (!row.is_object()) bad(source, where, "not an object");
    ViewerRow out;
    out.label = text_field(row, "label", where, "");
    if (!row.contains("clips") || !row["clips"].is_array() || row["clips"].empty())
      bad(source, where, "\"clips\" is not a non-empty array");
    for (std::size_t c = 0; c < row["clips"].size(); ++c) {
      const json& clip = row["clips"][c];
      const std::string at = fmt::format("{}.clips[{}]", where, c);
      if (!clip.is_object()) bad(source, at, "not an object");
      ViewerClip v;
      v.file = text_field(clip, "file", at, "");
      if (!is_file_name(v.file))
        bad(source, at, fmt::format("\"file\" \"{}\" is not a file name in the folder", v.file));
      v.label = text_field(clip, "label", at, stem(v.file));
      if (clip.contains("boundary")) {
        if (!clip["boundary"].is_number_integer() || clip["boundary"].get<long>() < 0)
          bad(source, at, "\"boundary\" is not a frame number (an integer from 0)");
        v.boundary = clip["boundary"].get<long>();
      }
      out.clips.push_back(v);
    }
    layout.rows.push_back(out);
  }
  return layout;
}

void write_layout(const std::string& path, const ViewerLayout& layout) {
  io::write_file_atomically(path, layout_json(layout));
}

ViewerLayout read_layout(const std::string& path) { return parse_layout(io::read_file(path), path); }

}  // namespace wae
