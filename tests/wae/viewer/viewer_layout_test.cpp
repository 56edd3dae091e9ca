// view.json: the layout a command writes beside its clips reads back the same, a folder without one
// gets a grid of its BVH files, and a bad layout is refused naming the file and the entry at fault.

#include "wae/viewer/viewer_layout.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

namespace {

namespace fs = std::filesystem;

std::string error_of(const std::string& text) {
  try {
    wae::parse_layout(text, "dir/view.json");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "no error";
}

TEST(ViewerLayout, GridRowsHoldColumnsClips) {
  const std::vector<wae::ViewerClip> clips(7, {"a.bvh", "a"});
  const wae::ViewerLayout g = wae::grid_layout("t", clips, 3);
  ASSERT_EQ(g.rows.size(), 3u);
  EXPECT_EQ(g.rows[0].clips.size(), 3u);
  EXPECT_EQ(g.rows[2].clips.size(), 1u);
  EXPECT_THROW(wae::grid_layout("t", clips, 0), std::invalid_argument);
}

TEST(ViewerLayout, JsonRoundTripsAndFillsDefaults) {
  wae::ViewerLayout layout{"walking <predicted>",
                           {{"S5/walking", {{"truth.bvh", "truth", 40}, {"model.bvh", "model"}}}}};
  const wae::ViewerLayout back = wae::parse_layout(wae::layout_json(layout), "x");
  EXPECT_EQ(back.title, layout.title);
  ASSERT_EQ(back.rows.size(), 1u);
  EXPECT_EQ(back.rows[0].label, "S5/walking");
  ASSERT_EQ(back.rows[0].clips.size(), 2u);
  EXPECT_EQ(back.rows[0].clips[0].file, "truth.bvh");
  EXPECT_EQ(back.rows[0].clips[0].boundary, 40);
  EXPECT_EQ(back.rows[0].clips[1].boundary, -1);
  // Only "file" is needed: the label is the file's stem, the row's label and the title empty.
  const wae::ViewerLayout bare = wae::parse_layout(R"({"rows": [{"clips": [{"file": "walk_01.bvh"}]}]})", "x");
  EXPECT_EQ(bare.rows[0].clips[0].label, "walk_01");
  EXPECT_EQ(bare.rows[0].label, "");
}

TEST(ViewerLayout, BadLayoutsNameTheFileAndEntry) {
  EXPECT_NE(error_of("{").find("dir/view.json: not JSON"), std::string::npos) << error_of("{");
  // a number beyond double's range: nlohmann's out_of_range, not a parse_error
  EXPECT_NE(error_of(R"({"rows": [], "x": 1e400})").find("dir/view.json: not JSON"), std::string::npos);
  EXPECT_EQ(error_of("[]"), "dir/view.json: not a JSON object");
  EXPECT_EQ(error_of(R"({"rows": []})"), "dir/view.json: \"rows\" is not a non-empty array");
  EXPECT_EQ(error_of(R"({"rows": [{"clips": [{"file": "a.bvh"}]}, {"clips": 3}]})"),
            "dir/view.json: rows[1]: \"clips\" is not a non-empty array");
  EXPECT_EQ(error_of(R"({"rows": [{"clips": [{"file": "../secret.bvh"}]}]})"),
            "dir/view.json: rows[0].clips[0]: \"file\" \"../secret.bvh\" is not a file name in the folder");
  EXPECT_EQ(error_of(R"({"rows": [{"clips": [{"file": "a.bvh", "boundary": -2}]}]})"),
            "dir/view.json: rows[0].clips[0]: \"boundary\" is not a frame number (an integer from 0)");
  EXPECT_EQ(error_of(R"({"rows": [{"clips": [{"file": "a.bvh", "label": 7}]}]})"),
            "dir/view.json: rows[0].clips[0]: \"label\" is not a string");
  EXPECT_EQ(error_of(R"({"title": 1, "rows": [{"clips": [{"file": "a.bvh"}]}]})"),
            "dir/view.json: \"title\" is not a string");
}

TEST(ViewerLayout, AFolderWithoutLayoutIsAGridOfItsBvhFiles) {
  const fs::path dir = fs::temp_directory_path() / ("viewer-layout-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  EXPECT_THROW(wae::folder_layout(dir.string()), std::runtime_error);
  for (const char* f : {"c.bvh", "a.bvh", "b.bvh", "d.bvh", "e.bvh", "notes.txt"}) std::ofstream(dir / f) << "x";
  const wae::ViewerLayout g = wae::folder_layout(dir.string() + "/");
  EXPECT_EQ(g.title, dir.filename().string());  // the folder's name, with or without a final '/'
  ASSERT_EQ(g.rows.size(), 2u);                 // 5 files in ⌈√5⌉ = 3 columns
  EXPECT_EQ(g.rows[0].clips[0].file, "a.bvh");
  EXPECT_EQ(g.rows[0].clips[2].label, "c");
  EXPECT_EQ(g.rows[1].clips.size(), 2u);
  wae::write_layout((dir / "view.json").string(), g);
  EXPECT_EQ(wae::read_layout((dir / "view.json").string()).rows[1].clips[1].file, "e.bvh");
  fs::remove_all(dir);
}

}  // namespace
