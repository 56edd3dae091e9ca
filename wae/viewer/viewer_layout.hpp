#pragma once
// What a viewer page shows: rows of labelled clips, the BVH files of one folder. A clip may carry a
// boundary, its first predicted frame, which the page marks on the timeline and by colour.
//
// Every command that writes BVH files also writes their layout beside them as view.json, so that
// `motion-wae view DIR` shows a folder as its command arranged it:
//
//   {"title": "16 samples of the prior",
//    "rows": [{"label": "", "clips": [{"file": "sample_00.bvh", "label": "sample 0"}, ...]}, ...]}
//
// "boundary": 40 on a clip makes frame 40 (counted from 0) its first predicted frame; "label" on a
// clip defaults to its file's name without ".bvh", on a row to "".
//
//   wae::write_layout(dir + "/view.json", wae::grid_layout("samples", clips, 4));
//   wae::ViewerLayout layout = wae::read_layout(dir + "/view.json");   // or folder_layout(dir)

#include <cstddef>
#include <string>
#include <vector>

namespace wae {

struct ViewerClip {
  std::string file;  // a BVH file's name in the page's folder (no folder part)
  std::string label;
  long boundary = -1;  // the first predicted frame, −1 for none
};

struct ViewerRow {
  std::string label;
  std::vector<ViewerClip> clips;
};

struct ViewerLayout {
  std::string title;
  std::vector<ViewerRow> rows;
};

// `clips` in rows of `columns` (the last row may be shorter), the rows unlabelled.
ViewerLayout grid_layout(const std::string& title, const std::vector<ViewerClip>& clips, std::size_t columns);

// A folder without view.json: its *.bvh files in name order, in a grid of ⌈√n⌉ columns. Throws
// std::runtime_error naming the folder when it holds none.
ViewerLayout folder_layout(const std::string& folder);

// view.json's text of a layout, and a layout from it; `source` names the text in errors
// ("<source>: rows[1].clips[0]: \"file\" is not a file name"). Throws std::runtime_error.
std::string layout_json(const ViewerLayout& layout);
ViewerLayout parse_layout(const std::string& text, const std::string& source);

// Writes view.json atomically (a temporary file, then rename); reads it back, naming the path in errors.
void write_layout(const std::string& path, const ViewerLayout& layout);
ViewerLayout read_layout(const std::string& path);

}  // namespace wae
