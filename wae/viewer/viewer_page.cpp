#include "wae/viewer/viewer_page.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <utility>

#include <nlohmann/json.hpp>

#include "nn/io/atomic_file.hpp"
#include "nn/io/read_file.hpp"
#include "wae/motion/bvh.hpp"
#include "wae/viewer/page_assets.hpp"

namespace wae {

namespace {

namespace fs = std::filesystem;

// The template with its markers filled, each found in the template itself: a label or clip that
// happens to hold a marker's text is inserted as it is, never filled in turn.
std::string fill(std::string_view page, const std::vector<std::pair<std::string, std::string>>& fills) {
  std::string out;
  std::size_t from = 0;
  for (const auto& [marker, with] : fills) {
    const auto at = page.find(marker, from);
    if (at == std::string_view::npos)
      throw std::logic_error("viewer.html has no " + marker + " after the markers before it");
    out.append(page.substr(from, at - from)).append(with);
    from = at + marker.size();
  }
  return out.append(page.substr(from));
}

// The layout as the page's script reads it: each clip's file replaced by the index of its text.
// '<' only occurs inside JSON strings, where \u003c means the same and cannot close the script.
std::string page_layout_json(const ViewerLayout& layout) {
  nlohmann::json rows = nlohmann::json::array();
  int k = 0;
  for (const ViewerRow& row : layout.rows) {
    nlohmann::json clips = nlohmann::json::array();
    for (const ViewerClip& c : row.clips) clips.push_back({{"label", c.label}, {"bvh", k++}, {"boundary", c.boundary}});
    rows.push_back({{"label", row.label}, {"clips", clips}});
  }
  std::string text = nlohmann::json{{"title", layout.title}, {"rows", rows}}.dump();
  std::string out;
  for (char ch : text) out += ch == '<' ? std::string("\\u003c") : std::string(1, ch);
  return out;
}

std::string script(std::string_view code) { return fmt::format("<script>\n{}\n</script>\n", code); }

}  // namespace

std::string viewer_page(const ViewerLayout& layout, const std::vector<std::string>& bvh_texts) {
  std::size_t clips = 0;
  for (const ViewerRow& row : layout.rows) clips += row.clips.size();
  if (clips != bvh_texts.size())
    throw std::invalid_argument(
        fmt::format("viewer_page: {} clips in the layout, {} BVH texts", clips, bvh_texts.size()));
  std::string data =
      fmt::format("<script type=\"application/json\" id=\"layout\">{}</script>\n", page_layout_json(layout));
  for (std::size_t k = 0; k < bvh_texts.size(); ++k) {
    if (bvh_texts[k].find('<') != std::string::npos)
      throw std::invalid_argument(fmt::format("viewer_page: BVH text {} holds '<'", k));
    data += fmt::format("<script type=\"text/plain\" id=\"bvh-{}\">\n{}</script>\n", k, bvh_texts[k]);
  }
  const std::string scripts = script(page_assets::three_js) + script(page_assets::bvh_loader_js) +
                              script(page_assets::orbit_controls_js) + script(page_assets::viewer_js);
  return fill(page_assets::viewer_html,
              {{"@CSS@", std::string(page_assets::viewer_css)}, {"@DATA@", data}, {"@SCRIPTS@", scripts}});
}

std::string write_viewer(const std::string& folder, const ViewerLayout& layout) {
  std::vector<std::string> texts;
  std::string first;  // the first clip, whose frame time the timeline keeps
  double frame_time = 0;
  for (const ViewerRow& row : layout.rows)
    for (const ViewerClip& c : row.clips) {
      const std::string path = (fs::path(folder) / c.file).string();
      std::string text = io::read_file(path);
      const Bvh bvh = parse_bvh(text, path);
      const long roots =
          std::count_if(bvh.nodes.begin(), bvh.nodes.end(), [](const BvhNode& n) { return n.parent < 0; });
      if (roots != 1)
        throw std::runtime_error(fmt::format("{}: {} roots; the viewer (three.js's BVHLoader) reads one", path, roots));
      const std::vector<BvhChannel>& ch = bvh.nodes.front().channels;
      for (BvhChannel p : {BvhChannel::Xposition, BvhChannel::Yposition, BvhChannel::Zposition})
        if (std::find(ch.begin(), ch.end(), p) == ch.end())
          throw std::runtime_error(
              fmt::format("{}: the root has no Xposition, Yposition and Zposition channels, "
                          "which the viewer places the figure by",
                          path));
      if (first.empty()) first = path, frame_time = bvh.frame_time;
      if (std::abs(bvh.frame_time - frame_time) > 1e-9 * frame_time)
        throw std::runtime_error(
            fmt::format("{}: Frame Time {} s, where {} has {} s; the viewer's one timeline plays "
                        "clips of one frame rate",
                        path, bvh.frame_time, first, frame_time));
      if (c.boundary >= bvh.motion.rows())
        throw std::runtime_error(
            fmt::format("{}: boundary {} is past its {} frames", path, c.boundary, bvh.motion.rows()));
      if (text.find('<') != std::string::npos) throw std::runtime_error(path + ": holds '<', which no BVH does");
      texts.push_back(std::move(text));
    }
  const std::string path = (fs::path(folder) / "view.html").string();
  io::write_file_atomically(path, viewer_page(layout, texts));
  return path;
}

}  // namespace wae
