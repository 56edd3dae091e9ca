// motion-wae view DIR, and the --view of the commands that write BVH files: the browser viewer of
// a folder of clips (wae/viewer/).

#include <filesystem>

#include <fmt/format.h>

#include "apps/commands.hpp"
#include "wae/viewer/viewer_page.hpp"

namespace app {

namespace fs = std::filesystem;

void write_views(const std::string& folder, const wae::ViewerLayout& layout, bool page) {
  wae::write_layout((fs::path(folder) / "view.json").string(), layout);
  if (page) print_viewer(wae::write_viewer(folder, layout));
}

void print_viewer(const std::string& page) {
  fmt::print("viewer      file://{} (open it in a browser: it plays the clips offline)\n", fs::absolute(page).lexically_normal().string());
}

void add_view_flag(CLI::App& cmd, bool& view) {
  cmd.add_flag("--view", view, "also write view.html, a page that plays the clips in 3D in a browser (offline)");
}

void add_view_options(CLI::App& cmd, ViewArgs& a) {
  cmd.add_option("folder", a.folder, "a folder of BVH files (laid out by its view.json when it has one)")
      ->required()->check(CLI::ExistingDirectory);
}

int run_view(const ViewArgs& a) {
  const fs::path layout = fs::path(a.folder) / "view.json";
  print_viewer(wae::write_viewer(a.folder, fs::exists(layout) ? wae::read_layout(layout.string()) : wae::folder_layout(a.folder)));
  return 0;
}

}  // namespace app
