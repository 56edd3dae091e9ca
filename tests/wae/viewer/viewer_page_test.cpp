// The viewer page: it carries every clip, the layout and the scripts inside one file, nothing that
// would end a script element early, and refuses clips the browser could not play, naming the file.
// (tests/apps/viewer_browser_test.cpp opens it in a real browser.)

#include "wae/viewer/viewer_page.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cctype>
#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>

#include "nn/io/read_file.hpp"
#include "wae/motion/bvh.hpp"
#include "wae/motion/synthetic.hpp"
#include "wae/viewer/page_assets.hpp"

namespace {

namespace fs = std::filesystem;

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

class ViewerPage : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("viewer-page-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::mt19937_64 rng(1);
    const wae::Frames walk = wae::synthesize("walking", 1.2, rng).topRows(30);
    wae::write_bvh((dir_ / "a.bvh").string(), walk);
    wae::write_bvh((dir_ / "b.bvh").string(), walk.topRows(20));
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string error_of(const wae::ViewerLayout& layout) {
    try {
      wae::write_viewer(dir_.string(), layout);
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "no error";
  }
  fs::path dir_;
};

TEST_F(ViewerPage, HoldsEveryClipTheLayoutAndTheScripts) {
  const wae::ViewerLayout layout{"a </script> @SCRIPTS@ title", {{"row", {{"a.bvh", "A", 10}, {"b.bvh", "B"}}}}};
  const std::string path = wae::write_viewer(dir_.string(), layout);
  EXPECT_EQ(path, (dir_ / "view.html").string());
  const std::string page = io::read_file(path);
  // The clips verbatim, in layout order.
  EXPECT_NE(page.find("<script type=\"text/plain\" id=\"bvh-0\">\n" + io::read_file((dir_ / "a.bvh").string())),
            std::string::npos);
  EXPECT_NE(page.find("<script type=\"text/plain\" id=\"bvh-1\">\n" + io::read_file((dir_ / "b.bvh").string())),
            std::string::npos);
  // The layout, its '<' escaped so that the title cannot close the script; the boundary kept.
  EXPECT_NE(page.find(R"("title":"a \u003c/script> @SCRIPTS@ title")"),
            std::string::npos);  // a marker's text stays text
  EXPECT_NE(page.find(R"({"boundary":10,"bvh":0,"label":"A"})"), std::string::npos);
  // three.js, its two helpers and our script, each once; no marker left over.
  for (std::string_view asset : {wae::page_assets::three_js, wae::page_assets::bvh_loader_js,
                                 wae::page_assets::orbit_controls_js, wae::page_assets::viewer_js})
    EXPECT_EQ(count(page, std::string(asset.substr(0, 200))), 1u);
  EXPECT_NE(page.find("SPDX-License-Identifier: MIT"), std::string::npos);  // three.js's notice travels with it
  EXPECT_EQ(page.find("@CSS@"), std::string::npos);
  EXPECT_EQ(page.find("@DATA@"), std::string::npos);
  EXPECT_EQ(count(page, "@SCRIPTS@"), 1u);  // the title's
  // Every script element closes where it should: as many opened as closed, two data scripts plus the layout.
  EXPECT_EQ(count(page, "<script"), 3u + 4u);
  EXPECT_EQ(count(page, "</script>"), 3u + 4u);
}

// A script element ends at the first "</script" in any case, and "<!--" followed by "<script" can
// keep it from ending: no asset may hold either.
TEST_F(ViewerPage, NoAssetCouldEndItsScriptEarly) {
  for (std::string_view asset : {wae::page_assets::three_js, wae::page_assets::bvh_loader_js,
                                 wae::page_assets::orbit_controls_js, wae::page_assets::viewer_js}) {
    EXPECT_GT(asset.size(), 1000u);
    std::string lower(asset);
    for (char& c : lower) c = char(std::tolower(static_cast<unsigned char>(c)));
    EXPECT_EQ(lower.find("</script"), std::string::npos);
    EXPECT_EQ(lower.find("<!--"), std::string::npos);
  }
  EXPECT_NE(wae::page_assets::three_js.find("const e=\"147\""),
            std::string_view::npos);  // REVISION: the pinned three.js
}

TEST_F(ViewerPage, RefusesClipsTheBrowserCouldNotPlay) {
  const std::string a = (dir_ / "a.bvh").string(), b = (dir_ / "b.bvh").string();
  EXPECT_NE(error_of({"", {{"", {{"missing.bvh", "x"}}}}}).find("missing.bvh"), std::string::npos);
  EXPECT_EQ(error_of({"", {{"", {{"b.bvh", "B", 20}}}}}), b + ": boundary 20 is past its 20 frames");
  wae::BvhWriteOptions fast;
  fast.frame_time = 0.02;
  std::mt19937_64 rng(2);
  wae::write_bvh(b, wae::synthesize("walking", 0.5, rng), fast);
  EXPECT_EQ(
      error_of({"", {{"", {{"a.bvh", "A"}, {"b.bvh", "B"}}}}}),
      b + ": Frame Time 0.02 s, where " + a + " has 0.04 s; the viewer's one timeline plays clips of one frame rate");
  std::ofstream(b) << "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n"
                      "  End Site\n  {\n    OFFSET 0 1 0\n  }\n}\nMOTION\nFrames: 1\nFrame Time: 0.04\n0 0 0\n";
  EXPECT_EQ(error_of({"", {{"", {{"b.bvh", "B"}}}}}),
            b + ": the root has no Xposition, Yposition and Zposition channels, which the viewer places the figure by");
  std::ofstream(b) << "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n";
  EXPECT_NE(error_of({"", {{"", {{"b.bvh", "B"}}}}}).find(b + ":"), std::string::npos)
      << error_of({"", {{"", {{"b.bvh", "B"}}}}});
  EXPECT_FALSE(fs::exists(dir_ / "view.html"));  // nothing half written
  EXPECT_THROW(wae::viewer_page({"", {{"", {{"a.bvh", "A"}}}}}, {}), std::invalid_argument);
  EXPECT_THROW(wae::viewer_page({"", {{"", {{"a.bvh", "A"}}}}}, {"HIERARCHY </script>"}), std::invalid_argument);
}

}  // namespace
