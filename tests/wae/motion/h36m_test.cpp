// The H3.6M reader: small files written to a temporary folder (valid and broken), then the real data
// when H36M_DIR is set.
#include "wae/motion/h36m.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "tests/expect_error.hpp"
#include "tests/gzip_bytes.hpp"

namespace {

namespace fs = std::filesystem;

// A line of 99 values, value c of frame t being t + c / 1000 (so each is recognisable).
std::string frame_line(int t, int values = 99) {
  std::string line;
  for (int c = 0; c < values; ++c) line += fmt::format("{}{:.7f}", c ? "," : "", t + c / 1000.0);
  return line + "\n";
}

std::string frames_text(int n) {
  std::string text;
  for (int t = 0; t < n; ++t) text += frame_line(t);
  return text;
}

// Expects `f` to throw std::exception whose message contains every one of `parts`.
class H36mFolder : public ::testing::Test {
 protected:
  void SetUp() override {
    std::random_device rd;
    root_ = fs::temp_directory_path() / fmt::format("mwae_h36m_test_{}", rd());
    fs::create_directories(root_);
  }
  void TearDown() override { fs::remove_all(root_); }
  void write(const std::string& rel, const std::string& text) {
    const fs::path p = root_ / rel;
    fs::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary) << text;
  }
  fs::path root_;
};

TEST(H36mParse, ReadsFramesRowByRow) {
  const wae::Frames f = wae::parse_expmap_text(frames_text(3), "x.txt");
  ASSERT_EQ(f.rows(), 3);
  ASSERT_EQ(f.cols(), 99);
  for (int t = 0; t < 3; ++t) {
    for (int c = 0; c < 99; ++c) EXPECT_DOUBLE_EQ(f(t, c), t + c / 1000.0);
  }
}

TEST(H36mParse, AcceptsNoFinalNewlineCrLfAndSpaces) {
  std::string text = frames_text(2);
  text.pop_back();  // no final newline
  EXPECT_EQ(wae::parse_expmap_text(text, "x").rows(), 2);
  std::string crlf = frame_line(0);
  crlf.insert(crlf.size() - 1, "\r");
  EXPECT_EQ(wae::parse_expmap_text(crlf + crlf, "x").rows(), 2);
  std::string spaced = frame_line(4);
  spaced.replace(0, 9, " 4.0000000 ");
  EXPECT_DOUBLE_EQ(wae::parse_expmap_text(spaced, "x")(0, 0), 4.0);
  EXPECT_DOUBLE_EQ(wae::parse_expmap_text("-1e-3" + frame_line(0).substr(9), "x")(0, 0), -1e-3);
}

TEST(H36mParse, ErrorsNameTheSourceAndLine) {
  expect_error([] { wae::parse_expmap_text("", "e.txt"); }, {"e.txt", "empty"});
  expect_error([] { wae::parse_expmap_text("\n", "e.txt"); }, {"e.txt:1", "empty line"});
  expect_error([] { wae::parse_expmap_text(frame_line(0) + "\n" + frame_line(1), "e.txt"); },
               {"e.txt:2", "empty line"});
  expect_error([] { wae::parse_expmap_text(frame_line(0) + frame_line(1, 98), "w.txt"); },
               {"w.txt:2", "expected 99", "found 98"});
  expect_error([] { wae::parse_expmap_text(frame_line(0, 100), "w.txt"); }, {"w.txt:1", "found 100"});
  std::string trailing = frame_line(0);
  trailing.insert(trailing.size() - 1, ",");
  expect_error([&] { wae::parse_expmap_text(trailing, "w.txt"); }, {"w.txt:1", "found 100"});
  std::string bad = frame_line(0) + frame_line(1) + frame_line(2);
  const std::size_t at = bad.find("2.0050000");
  bad.replace(at, 9, "2.00x5000");
  expect_error([&] { wae::parse_expmap_text(bad, "n.txt"); }, {"n.txt:3", "value 6", "'2.00x5000'", "not a number"});
  for (const char* v : {"nan", "inf", "-inf", "NaN"}) {
    std::string s = frame_line(0);
    s.replace(0, 9, v);
    expect_error([&] { wae::parse_expmap_text(s, "f.txt"); }, {"f.txt:1", "value 1", "not a finite number"});
  }
  std::string huge = frame_line(0);
  huge.replace(0, 9, "1e999");
  expect_error([&] { wae::parse_expmap_text(huge, "h.txt"); }, {"h.txt:1", "out of the range"});
  std::string empty_value = frame_line(0);
  empty_value.replace(0, 9, "");
  expect_error([&] { wae::parse_expmap_text(empty_value, "v.txt"); }, {"v.txt:1", "value 1", "not a number"});
}

TEST_F(H36mFolder, LoadsSelectedSubjectsAndActionsInOrder) {
  write("S1/walking_2.txt", frames_text(4));
  write("S1/walking_1.txt", frames_text(3));
  write("S1/walkingdog_1.txt", frames_text(5));
  write("S1/eating_1.txt", frames_text(6));
  write("S6/walking_1.txt", frames_text(7));
  write("S6/walkingdog_1.txt", frames_text(8));
  const auto seqs = wae::load_h36m(root_.string(), {6, 1}, {"walkingdog", "walking"});
  ASSERT_EQ(seqs.size(), 5u);
  const int expect_subject[] = {6, 6, 1, 1, 1};
  const char* expect_action[] = {"walkingdog", "walking", "walkingdog", "walking", "walking"};
  const int expect_index[] = {1, 1, 1, 1, 2};
  const int expect_rows[] = {8, 7, 5, 3, 4};
  for (std::size_t i = 0; i < seqs.size(); ++i) {
    EXPECT_EQ(seqs[i].subject, expect_subject[i]);
    EXPECT_EQ(seqs[i].action, expect_action[i]);
    EXPECT_EQ(seqs[i].index, expect_index[i]);
    EXPECT_EQ(seqs[i].frames.rows(), expect_rows[i]);
    EXPECT_EQ(seqs[i].frames.cols(), 99);
    EXPECT_EQ(fs::path(seqs[i].path).filename().string(), fmt::format("{}_{}.txt", expect_action[i], expect_index[i]));
  }
  EXPECT_EQ(wae::sequence_name(seqs[4]), "S1/walking_2");
}

TEST_F(H36mFolder, FindsTheNestedDatasetFolder) {
  write("dataset/S5/walking_1.txt", frames_text(2));
  EXPECT_EQ(fs::path(wae::h36m_dataset_dir(root_.string())), root_ / "dataset");
  EXPECT_EQ(wae::load_h36m(root_.string(), {5}, {"walking"}).size(), 1u);
}

TEST_F(H36mFolder, FolderErrors) {
  write("S1/walking_1.txt", frames_text(2));
  write("S1/eating_1.txt", frames_text(2));
  const std::string root = root_.string();
  expect_error([&] { wae::load_h36m(root, {1}, {"jogging"}); }, {"unknown H3.6M action 'jogging'", "walkingdog"});
  expect_error([&] { wae::load_h36m(root, {5}, {"walking"}); }, {"no folder S5", "S1"});
  expect_error([&] { wae::load_h36m(root, {1}, {"waiting"}); },
               {"no file waiting_<n>.txt or .txt.gz", "eating, walking"});
  expect_error([&] { wae::load_h36m(root, {1, 1}, {"walking"}); }, {"S1 is listed twice"});
  expect_error([&] { wae::load_h36m(root, {1}, {"walking", "walking"}); }, {"'walking' is listed twice"});
  expect_error([&] { wae::load_h36m((root_ / "nowhere").string(), {1}, {"walking"}); }, {"nowhere", "does not exist"});
  expect_error([&] { wae::load_h36m((root_ / "S1").string(), {1}, {"walking"}); }, {"no S<subject> folder"});
  // Reported instead of thrown when asked for; an empty result still throws.
  std::vector<std::string> missing;
  EXPECT_EQ(wae::load_h36m(root, {1}, {"waiting", "walking"}, &missing).size(), 1u);
  EXPECT_EQ(missing, (std::vector<std::string>{"S1/waiting"}));
  expect_error([&] { wae::load_h36m(root, {1}, {"waiting"}, &missing); }, {"no H3.6M file"});
  write("S1/walking_x.txt", frames_text(2));
  expect_error([&] { wae::load_h36m(root, {1}, {"walking"}); }, {"walking_x.txt", "positive integer"});
  fs::remove(root_ / "S1/walking_x.txt");
  write("S1/walking_01.txt", frames_text(2));
  expect_error([&] { wae::load_h36m(root, {1}, {"walking"}); }, {"both sub-sequence 1"});
  fs::remove(root_ / "S1/walking_01.txt");
  write("S1/walking_2.txt", frames_text(2) + frame_line(2, 12));
  expect_error([&] { wae::load_h36m(root, {1}, {"walking"}); }, {"walking_2.txt:3", "found 12"});
  write("S1/walking_2.txt", "");
  expect_error([&] { wae::load_h36m(root, {1}, {"walking"}); }, {"walking_2.txt", "empty"});
}

TEST_F(H36mFolder, ReadsGzipFilesAsTheirText) {
  const std::string text = frames_text(40);
  write("S1/eating_1.txt", text);
  write("S1/eating_2.txt.gz", gzip_bytes(text));
  const auto seqs = wae::load_h36m(root_.string(), {1}, {"eating"});
  ASSERT_EQ(seqs.size(), 2u);
  EXPECT_EQ(seqs[1].index, 2);
  EXPECT_EQ(fs::path(seqs[1].path).filename().string(), "eating_2.txt.gz");
  ASSERT_EQ(seqs[1].frames.rows(), 40);
  EXPECT_EQ(seqs[1].frames, seqs[0].frames);
  EXPECT_EQ(wae::read_expmap_file((root_ / "S1/eating_2.txt.gz").string()), wae::parse_expmap_text(text, "x"));
  // Listed by its action when another action is asked for.
  expect_error([&] { wae::load_h36m(root_.string(), {1}, {"posing"}); }, {"no file posing_<n>", "S1 has: eating"});
}

TEST_F(H36mFolder, BrokenGzipFilesNameTheFile) {
  const std::string gz = gzip_bytes(frames_text(40));
  write("S1/eating_1.txt.gz", gz.substr(0, gz.size() / 2));
  expect_error([&] { wae::load_h36m(root_.string(), {1}, {"eating"}); }, {"S1/eating_1.txt.gz", "cut short"});
  std::string corrupt = gz;
  corrupt[gz.size() / 2] = static_cast<char>(corrupt[gz.size() / 2] ^ 0x55);
  write("S1/eating_1.txt.gz", corrupt);
  expect_error([&] { wae::load_h36m(root_.string(), {1}, {"eating"}); }, {"S1/eating_1.txt.gz", "corrupt"});
  write("S1/eating_1.txt.gz", frames_text(2));  // text under a .gz name
  expect_error([&] { wae::load_h36m(root_.string(), {1}, {"eating"}); }, {"S1/eating_1.txt.gz", "not a gzip file"});
  // Errors inside the decompressed text name the file and the line, as for a .txt.
  std::string bad = frames_text(3);
  bad.replace(bad.find("2.0050000"), 9, "2.00x5000");
  write("S1/eating_1.txt.gz", gzip_bytes(bad));
  expect_error([&] { wae::load_h36m(root_.string(), {1}, {"eating"}); },
               {"S1/eating_1.txt.gz:3", "value 6", "'2.00x5000'", "not a number"});
  write("S1/eating_1.txt.gz", gzip_bytes(frames_text(2) + frame_line(2, 12)));
  expect_error([&] { wae::load_h36m(root_.string(), {1}, {"eating"}); }, {"S1/eating_1.txt.gz:3", "found 12"});
}

TEST_F(H36mFolder, BothFormsOfOneSubSequenceIsAnError) {
  write("S1/eating_1.txt", frames_text(2));
  write("S1/eating_1.txt.gz", gzip_bytes(frames_text(2)));
  expect_error([&] { wae::load_h36m(root_.string(), {1}, {"eating"}); },
               {"S1/eating_1.txt and ", "S1/eating_1.txt.gz", "both sub-sequence 1 of S1 eating"});
  fs::remove(root_ / "S1/eating_1.txt");
  write("S1/eating_y.txt.gz", gzip_bytes(frames_text(2)));
  expect_error([&] { wae::load_h36m(root_.string(), {1}, {"eating"}); }, {"eating_y.txt.gz", "positive integer"});
}

TEST_F(H36mFolder, UnreadableFilesNameTheFileAndTheReason) {
  // A folder under a file's name: its stream's tellg() is -1, which the reader used to take for a size.
  fs::create_directories(root_ / "S1/walking_1.txt");
  expect_error([&] { wae::read_expmap_file((root_ / "S1/walking_1.txt").string()); },
               {"S1/walking_1.txt", "Is a directory"});
  expect_error([&] { wae::read_expmap_file((root_ / "S1/absent.txt").string()); },
               {"S1/absent.txt", "No such file or directory"});
}

// The real files: counts from the data's README, and values spot-checked against the text.
TEST(H36mReal, LoadsTheReleasedFiles) {
  const char* dir = std::getenv("H36M_DIR");
  if (dir == nullptr) GTEST_SKIP() << "H36M_DIR is not set";
  const auto seqs = wae::load_h36m(dir, {5, 1}, {"walking", "walkingdog"});
  ASSERT_EQ(seqs.size(), 8u);
  EXPECT_EQ(wae::sequence_name(seqs[0]), "S5/walking_1");
  EXPECT_EQ(seqs[0].frames.rows(), 3000);
  EXPECT_EQ(seqs[1].frames.rows(), 2521);
  EXPECT_EQ(seqs[2].frames.rows(), 1937);
  EXPECT_EQ(seqs[3].frames.rows(), 2135);
  EXPECT_EQ(seqs[4].frames.rows(), 3476);
  // The first line of S5/walking_1.txt: 0,0,0 translation, then -0.0000001,-0.0000001,-0.0000000,0.1123065.
  EXPECT_EQ(seqs[0].frames(0, 0), 0.0);
  EXPECT_EQ(seqs[0].frames(0, 3), -1e-7);
  EXPECT_EQ(seqs[0].frames(0, 6), 0.1123065);
  for (const auto& s : seqs) EXPECT_TRUE(s.frames.allFinite()) << wae::sequence_name(s);
  // S5 has no waiting files in this copy; the error says what it does have, its .txt.gz actions too.
  expect_error([&] { wae::load_h36m(dir, {5}, {"waiting"}); },
               {"no file waiting_<n>.txt or .txt.gz", "directions, eating, greeting", "walking, walkingdog"});
}

// A .txt.gz of the release: the frame count its README states, the values as finite as the text's.
TEST(H36mReal, ReadsTheCompressedFiles) {
  const char* dir = std::getenv("H36M_DIR");
  if (dir == nullptr) GTEST_SKIP() << "H36M_DIR is not set";
  const auto seqs = wae::load_h36m(dir, {1}, {"directions", "greeting"});
  ASSERT_EQ(seqs.size(), 4u);
  EXPECT_EQ(wae::sequence_name(seqs[0]), "S1/directions_1");
  EXPECT_EQ(fs::path(seqs[0].path).filename().string(), "directions_1.txt.gz");
  EXPECT_EQ(seqs[0].frames.rows(), 1383);  // README: dataset/S1/directions_1.txt.gz, 1383 frames at 50 Hz
  EXPECT_EQ(seqs[1].frames.rows(), 1612);
  EXPECT_EQ(seqs[2].frames.rows(), 1265);
  EXPECT_EQ(seqs[3].frames.rows(), 1149);
  for (const auto& s : seqs) {
    EXPECT_EQ(s.frames.cols(), 99);
    EXPECT_TRUE(s.frames.allFinite()) << wae::sequence_name(s);
  }
}

}  // namespace
