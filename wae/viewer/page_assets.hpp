#pragma once
// The viewer page's files, compiled into the program (wae/viewer/CMakeLists.txt embeds them):
// three.js 0.147.0 from the npm registry (its MIT notice heads three_js), and our page, style and
// script.

#include <string_view>

namespace wae::page_assets {

extern const std::string_view three_js;           // build/three.min.js
extern const std::string_view bvh_loader_js;      // examples/js/loaders/BVHLoader.js
extern const std::string_view orbit_controls_js;  // examples/js/controls/OrbitControls.js
extern const std::string_view viewer_html;        // page/viewer.html, with @CSS@, @DATA@, @SCRIPTS@
extern const std::string_view viewer_css;         // page/viewer.css
extern const std::string_view viewer_js;          // page/viewer.js

}  // namespace wae::page_assets
