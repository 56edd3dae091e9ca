// The viewer in a real browser: `motion-wae sample --view` writes a page, headless Chromium opens it
// from file:// as a double-click would, and the test looks at what it drew. No console message;
// in every cell the skeleton drawn in its colour; it plays; two screenshots at different frames
// differ in every cell whose clip moves between them (12 of the 16 at least); the frame count shown
// is the BVH's. Skipped, saying so, only where no Chromium is installed (scripts/test.sh installs
// Debian's; MWAE_CHROMIUM names another).

#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <fmt/format.h>
#include <regex>
#include <string>
#include <vector>

#include "nn/io/read_file.hpp"
#include "tests/apps/shell.hpp"
#include "tests/wae/pictures/png_reader.hpp"
#include "wae/motion/bvh.hpp"

namespace {

namespace fs = std::filesystem;

// The skeleton's colours in viewer.js (kObserved, kPredicted).
const wae::Rgb kObserved{0x3a / 255.0, 0x6e / 255.0, 0xa5 / 255.0};
const wae::Rgb kPredicted{0xd0 / 255.0, 0x50 / 255.0, 0x2a / 255.0};

std::string find_chromium() {
  if (const char* env = std::getenv("MWAE_CHROMIUM")) return env;
  for (const char* name : {"chromium", "chromium-browser", "google-chrome"})
    if (shell(std::string("command -v ") + name + " >/dev/null 2>&1").status == 0) return name;
  return "";
}

struct Rect {
  int x, y, w, h;
};

class Browser : public testing::Test {
 protected:
  void SetUp() override {
    chromium_ = find_chromium();
    if (chromium_.empty())
      GTEST_SKIP() << "no Chromium found (scripts/test.sh installs Debian's chromium; MWAE_CHROMIUM names another "
                      "browser): the viewer's browser test is skipped";
    dir_ = fs::temp_directory_path() / ("motion-wae-browser-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!dir_.empty()) fs::remove_all(dir_);
  }

  // Runs our program; its output, stdout and stderr together.
  std::string motion_wae(const std::string& args) {
    const ShellResult r = shell(std::string(MWAE_BINARY) + " " + args + " 2>&1");
    EXPECT_EQ(r.status, 0) << args << "\n" << r.output;
    return r.output;
  }

  // Headless Chromium on `url` for `ms` of virtual time (timers and frames run as fast as they can),
  // then `action`: "--dump-dom" prints the page's DOM, "--screenshot=FILE" writes a PNG. The page's
  // console messages (every level) are collected into console_. --no-sandbox: CI runs as root, where
  // Chromium's sandbox refuses to start; the page is our own file. SwiftShader draws WebGL on the CPU.
  // The window is 1280 × 900 for --dump-dom, whose page gets a viewport of that less the window's
  // frame, and the viewport's own size (as the page reported it) for --screenshot, whose page gets
  // all of the window: so that both lay the page out alike.
  std::string chromium(const std::string& url, int ms, const std::string& action) {
    const std::string log = (dir_ / "chromium.log").string();
    const std::string window =
        action == "--dump-dom" ? "1280,900" : std::to_string(viewport_[0]) + "," + std::to_string(viewport_[1]);
    const auto command = [&](const std::string& profile) {
      return "timeout 60 " + chromium_ + " --headless --no-sandbox --user-data-dir=" + (dir_ / profile).string() +
             " --use-angle=swiftshader --enable-unsafe-swiftshader --force-device-scale-factor=1 --window-size=" +
             window + " --run-all-compositor-stages-before-draw --virtual-time-budget=" + std::to_string(ms) +
             " --enable-logging=stderr --v=0 " + action + " '" + url + "' 2>" + log;
    };
    ShellResult r = shell(command("profile"));
    // Now and then a headless Chromium hangs before it draws anything (seen once in CI: killed at
    // 120 s where a run takes seconds, and it passed on each of three reruns). A hang is the
    // browser's, not the page's, so it gets one more try, in a fresh profile; every check of what
    // the page shows stays as it is.
    if (r.status == 124) {
      std::cerr << "chromium hung (killed after 60 s); trying once more\n";
      r = shell(command("profile-again"));
    }
    EXPECT_EQ(r.status, 0) << command("profile") << "\n" << io::read_file(log);
    std::ifstream in(log);
    for (std::string line; std::getline(in, line);)
      if (line.find(":CONSOLE") != std::string::npos) console_ += line + "\n";
    std::smatch m;
    if (action == "--dump-dom" && std::regex_search(r.output, m, std::regex(R"re(data-viewport="(\d+)x(\d+)")re")))
      viewport_ = {std::stoi(m[1]), std::stoi(m[2])};
    return r.output;
  }

  // Every cell's view, as the page reports it (data-rect="x,y,w,h" in CSS pixels, 1:1 here).
  static std::vector<Rect> cells(const std::string& dom) {
    std::vector<Rect> rects;
    const std::regex rect(R"re(data-rect="(-?\d+),(-?\d+),(\d+),(\d+)")re");
    for (auto it = std::sregex_iterator(dom.begin(), dom.end(), rect); it != std::sregex_iterator(); ++it)
      rects.push_back({std::stoi((*it)[1]), std::stoi((*it)[2]), std::stoi((*it)[3]), std::stoi((*it)[4])});
    return rects;
  }

  static std::string element_text(const std::string& dom, const std::string& id) {
    std::smatch m;
    const std::regex element("id=\"" + id + "\"[^>]*>([^<]*)<");
    return std::regex_search(dom, m, element) ? m[1].str() : "(no element #" + id + ")";
  }

  // The pixels of rectangle r whose hue leans towards the skeleton's colour c by more than any
  // grey of the floor or the background does (blue over red for the observed colour, red over
  // blue for the future's): the lines and dots, antialiased edges included.
  static std::size_t count_hue(const RgbImage& im, const Rect& r, const wae::Rgb& c) {
    const double sign = c.b > c.r ? 1 : -1;
    std::size_t n = 0;
    for (int y = r.y; y < r.y + r.h; ++y)
      for (int x = r.x; x < r.x + r.w; ++x) n += sign * (im.at(x, y).b - im.at(x, y).r) > 0.15;
    return n;
  }

  static std::size_t changed(const RgbImage& a, const RgbImage& b, const Rect& r) {
    std::size_t n = 0;
    for (int y = r.y; y < r.y + r.h; ++y)
      for (int x = r.x; x < r.x + r.w; ++x) {
        const wae::Rgb &p = a.at(x, y), &q = b.at(x, y);
        if (std::abs(p.r - q.r) + std::abs(p.g - q.g) + std::abs(p.b - q.b) > 0.1) ++n;
      }
    return n;
  }

  std::string chromium_, console_;
  fs::path dir_;
  std::array<int, 2> viewport_{1280, 900};
};

// A tiny model (its weights barely trained, but a residual decoder moves from frame to frame).
std::string train_tiny_model(const fs::path& dir) {
  const std::string out = (dir / "train").string();
  const ShellResult r =
      shell(std::string(MWAE_BINARY) +
            " train --hidden 12 --latent 4 --frames 25 --batch 4 --steps 4 --log-every 2 --actions walking"
            " --synthetic-dir " +
            MWAE_SYNTHETIC_DIR + " --out " + out + " 2>&1");
  EXPECT_EQ(r.status, 0) << r.output;
  return out + "/final.safetensors";
}

TEST_F(Browser, SixteenSamplesPlayInEveryCell) {
  const std::string out = (dir_ / "sample").string();
  const std::string printed =
      motion_wae("sample --count 16 --view --checkpoint " + train_tiny_model(dir_) + " --out " + out);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(printed, m, std::regex("viewer +(file://\\S+)"))) << printed;
  const std::string url = m[1];
  EXPECT_EQ(url, "file://" + fs::absolute(out + "/view.html").lexically_normal().string());

  // It loads without an error and plays: after 1.5 s the timeline has left the first frame.
  const std::string dom = chromium(url, 1500, "--dump-dom");
  EXPECT_NE(dom.find("<pre id=\"errors\" hidden=\"\"></pre>"), std::string::npos) << "the page reported an error:\n"
                                                                                  << dom.substr(0, 3000);
  const wae::Bvh bvh = wae::read_bvh(out + "/sample_00.bvh");
  EXPECT_EQ(element_text(dom, "frame-count"), std::to_string(bvh.motion.rows()));
  EXPECT_NE(element_text(dom, "frame"), "1");
  const std::vector<Rect> rects = cells(dom);
  ASSERT_EQ(rects.size(), 16u);

  // Two moments, held (#frame=F&paused), so that we know which frames each screenshot shows.
  const int f0 = 0, f1 = 12;
  const std::string early = (dir_ / "early.png").string(), late = (dir_ / "late.png").string();
  chromium(url + "#frame=" + std::to_string(f0) + "&paused", 800, "--screenshot=" + early);
  chromium(url + "#frame=" + std::to_string(f1) + "&paused", 800, "--screenshot=" + late);
  const RgbImage a = read_png(early), b = read_png(late);
  ASSERT_EQ(a.width, viewport_[0]);  // the page the rectangles came from
  ASSERT_EQ(a.height, viewport_[1]);
  int moving = 0;
  for (std::size_t k = 0; k < rects.size(); ++k) {
    const Rect& r = rects[k];
    ASSERT_TRUE(r.x >= 0 && r.y >= 0 && r.x + r.w <= a.width && r.y + r.h <= a.height)
        << "cell " << k << " is off the screen";
    // The skeleton: its lines and joint dots in their blue (the floor and background are warm greys).
    EXPECT_GT(count_hue(a, r, kObserved), 40u) << "cell " << k << " at frame " << f0;
    EXPECT_GT(count_hue(b, r, kObserved), 40u) << "cell " << k << " at frame " << f1;
    // Where the clip moves (a joint 50 mm or more between the two frames), the picture does too.
    const std::vector<wae::JointPositions> p =
        wae::bvh_positions(wae::read_bvh(fmt::format("{}/sample_{:02}.bvh", out, k)));
    const auto centred = [](const wae::JointPositions& q) {
      return wae::JointPositions(q.rowwise() - q.colwise().mean());
    };
    if ((centred(p[f1]) - centred(p[f0])).rowwise().norm().maxCoeff() < 50) continue;
    ++moving;
    EXPECT_GT(changed(a, b, r), 20u) << "cell " << k << " did not move";
  }
  EXPECT_GE(moving, 12) << "too few samples move for the check to mean anything";
  EXPECT_EQ(console_, "") << "the page wrote to the console";
}

// A boundary (predict's first predicted frame) turns the skeleton to the future's colour after it.
TEST_F(Browser, TheFutureAfterABoundaryIsDrawnInItsColour) {
  const std::string out = (dir_ / "sample").string();
  motion_wae("sample --count 2 --checkpoint " + train_tiny_model(dir_) + " --out " + out);
  std::ofstream(out + "/view.json") << R"({"title": "t", "rows": [{"label": "r", "clips": [
      {"file": "sample_00.bvh", "boundary": 1}, {"file": "sample_01.bvh"}]}]})";
  std::smatch m;
  const std::string printed = motion_wae("view " + out);
  ASSERT_TRUE(std::regex_search(printed, m, std::regex("viewer +(file://\\S+)"))) << printed;
  const std::string shot = (dir_ / "shot.png").string();
  const std::string url = m[1].str() + "#frame=10&paused";
  const std::vector<Rect> rects = cells(chromium(url, 800, "--dump-dom"));
  ASSERT_EQ(rects.size(), 2u);
  chromium(url, 800, "--screenshot=" + shot);
  const RgbImage im = read_png(shot);
  // Frame 10 is past the first cell's boundary: its skeleton is in the future's colour; the
  // second, without a boundary, in the observed one.
  const Rect &p = rects[0], &q = rects[1];
  EXPECT_GT(count_hue(im, p, kPredicted), 40u);
  EXPECT_EQ(count_hue(im, p, kObserved), 0u);
  EXPECT_EQ(count_hue(im, q, kPredicted), 0u);
  EXPECT_GT(count_hue(im, q, kObserved), 40u);
  EXPECT_EQ(console_, "");
}

}  // namespace
