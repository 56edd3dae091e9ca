// motion-wae view DIR, and the --view of the commands that write BVH files: the browser viewer of
// a folder of clips (wae/viewer/).

#include <cctype>
#include <filesystem>

#include <fmt/format.h>

#include "apps/commands.hpp"
#include "wae/viewer/viewer_page.hpp"

namespace app {

namespace fs = std::filesystem;

// A page written before stays in step with the folder's clips: it is written again with them.
void write_views(const std::string& folder, const wae::ViewerLayout& layout, bool page) {
  wae::write_layout((fs::path(folder) / "view.json").string(), layout);
  if (page || fs::exists(fs::path(folder) / "view.html")) print_viewer(wae::write_viewer(folder, layout));
}

std::string file_url(const std::string& path) {
  std::string url = "file://";
  for (unsigned char c : fs::absolute(path).lexically_normal().string()) {
    if (std::isalnum(c) || c == '/' || c == '-' || c == '_' || c == '.' || c == '~')
      url += char(c);
    else
      url += fmt::format("%{:02X}", c);  // a space, '#', '%', '?' or a byte of UTF-8
  }
  return url;
}

void print_viewer(const std::string& page) {
  fmt::print("viewer      {} (open it in a browser: it plays the clips offline)\n", file_url(page));
}

void add_view_flag(CLI::App& cmd, bool& view) {
  cmd.add_flag("--view", view, "also write view.html, a page that plays the clips in 3D in a browser (offline)");
}

void add_view_options(CLI::App& cmd, ViewArgs& a) {
  cmd.add_option("folder", a.folder, "a folder of BVH files (laid out by its view.json when it has one)")
      ->required()
      ->check(CLI::ExistingDirectory);
}

int run_view(const ViewArgs& a) {
  const fs::path layout = fs::path(a.folder) / "view.json";
  print_viewer(wae::write_viewer(
      a.folder, fs::exists(layout) ? wae::read_layout(layout.string()) : wae::folder_layout(a.folder)));
  return 0;
}

}  // namespace app
