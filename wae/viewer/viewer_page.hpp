#pragma once
// The viewer page: one HTML file that plays a layout's BVH clips as 3D skeletons in a browser, on a
// shared timeline (play, pause, speed, a slider), with an orbit camera, a floor and each clip's label.
// three.js, its BVH loader and orbit control, our script and the clips' text are all inside the
// file: a browser opens it from file:// by a double-click, offline (docs/viewer.md).
//
//   wae::ViewerLayout layout = wae::folder_layout("out/sample");
//   std::string page = wae::write_viewer("out/sample", layout);   // "out/sample/view.html"

#include <string>
#include <vector>

#include "wae/viewer/viewer_layout.hpp"

namespace wae {

// The page for `layout`, whose k-th clip (in row order) has the BVH text bvh_texts[k]. Throws
// std::invalid_argument when the counts differ or a text holds '<' (no BVH does; it would end the
// script element that carries it).
std::string viewer_page(const ViewerLayout& layout, const std::vector<std::string>& bvh_texts);

// Reads the layout's clips from `folder` and writes folder/view.html atomically; returns its path.
// Every clip is parsed first, so a bad file gives "<file>:<line>: <what>" rather than a page that
// fails in the browser. Throws std::runtime_error naming the file: one it cannot read, a BVH with
// other than one root (three.js's loader reads one), a root without position channels, a
// boundary past the clip's last frame, or a frame time other than the first clip's (one timeline
// plays them all).
std::string write_viewer(const std::string& folder, const ViewerLayout& layout);

}  // namespace wae
