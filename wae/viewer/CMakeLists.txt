# The browser viewer: a page that plays BVH clips in 3D with three.js, written as one HTML file that
# holds everything (three.js, our scripts, the clips), so that it opens by a double-click, offline.
#
# three.js comes from the npm registry, pinned: the exact tarball npm would install for
# three@0.147.0, checked against the SHA-512 of its registry entry ("dist.integrity"). 0.147.0 is
# the last release that ships classic scripts (build/three.min.js, examples/js/), which a browser
# runs from file://; later ones are ES modules only, which a browser loads from a server alone.
set(MWAE_THREE_VERSION 0.147.0)
set(MWAE_THREE_SHA512 2cf4ceb256105c5926bdc7908c54cd9d55658b62da545e82f7d3efdf87c9ca9a7c35b40b6d396edca8a7674cd4460852e7311e84af95432bd6b8f67f4a6f1fcf)
set(MWAE_THREE_TARBALL "" CACHE FILEPATH "three-${MWAE_THREE_VERSION}.tgz from the npm registry, for a build without the network (default: download it)")

set(three_dir ${CMAKE_CURRENT_BINARY_DIR}/three-${MWAE_THREE_VERSION})
set(three_tgz ${three_dir}.tgz)
if(MWAE_THREE_TARBALL)
  set(three_tgz ${MWAE_THREE_TARBALL})
elseif(NOT EXISTS ${three_tgz})
  set(three_url https://registry.npmjs.org/three/-/three-${MWAE_THREE_VERSION}.tgz)
  message(STATUS "Downloading three.js ${MWAE_THREE_VERSION} from the npm registry")
  # Three tries: a registry's connection sometimes fails once (seen in CI). Not EXPECTED_HASH, which
  # turns a failed download into a hard error before STATUS can be read; the hash is checked below,
  # before the file takes its name, so that a download of other bytes (a proxy's error page, say)
  # is removed rather than kept.
  foreach(attempt 1 2 3)
    file(DOWNLOAD ${three_url} ${three_tgz}.part STATUS status TLS_VERIFY ON)
    list(GET status 0 code)
    if(code EQUAL 0)
      break()
    endif()
    message(STATUS "Downloading three.js: attempt ${attempt} failed: ${status}")
  endforeach()
  if(NOT code EQUAL 0)
    file(REMOVE ${three_tgz}.part)
    message(FATAL_ERROR "cannot download ${three_url}: ${status}. Fetch it elsewhere and configure with "
                        "-DMWAE_THREE_TARBALL=/path/to/three-${MWAE_THREE_VERSION}.tgz")
  endif()
  file(SHA512 ${three_tgz}.part part_hash)
  if(NOT part_hash STREQUAL MWAE_THREE_SHA512)
    file(REMOVE ${three_tgz}.part)
    message(FATAL_ERROR "${three_url} gave other bytes than three@${MWAE_THREE_VERSION} (SHA-512 ${part_hash}, "
                        "expected ${MWAE_THREE_SHA512})")
  endif()
  file(RENAME ${three_tgz}.part ${three_tgz})
endif()
file(SHA512 ${three_tgz} three_hash)
if(NOT three_hash STREQUAL MWAE_THREE_SHA512)
  message(FATAL_ERROR "${three_tgz}: SHA-512 ${three_hash} is not three@${MWAE_THREE_VERSION}'s ${MWAE_THREE_SHA512}")
endif()
set(three_files package/build/three.min.js package/examples/js/loaders/BVHLoader.js
                package/examples/js/controls/OrbitControls.js)
if(NOT EXISTS ${three_dir}/package/build/three.min.js)
  file(ARCHIVE_EXTRACT INPUT ${three_tgz} DESTINATION ${three_dir} PATTERNS ${three_files})
endif()

# The page's files, compiled into the program as string constants (page_assets.hpp).
set(assets three_js=${three_dir}/package/build/three.min.js
           bvh_loader_js=${three_dir}/package/examples/js/loaders/BVHLoader.js
           orbit_controls_js=${three_dir}/package/examples/js/controls/OrbitControls.js
           viewer_html=${CMAKE_CURRENT_SOURCE_DIR}/page/viewer.html
           viewer_css=${CMAKE_CURRENT_SOURCE_DIR}/page/viewer.css
           viewer_js=${CMAKE_CURRENT_SOURCE_DIR}/page/viewer.js)
set(asset_files)
foreach(a ${assets})
  string(REGEX REPLACE "^[^=]*=" "" f ${a})
  list(APPEND asset_files ${f})
endforeach()
set(assets_cpp ${CMAKE_CURRENT_BINARY_DIR}/page_assets.cpp)
string(REPLACE ";" "," assets_arg "${assets}")  # one argument: a list would be split into several
add_custom_command(OUTPUT ${assets_cpp}
  COMMAND ${CMAKE_COMMAND} "-DASSETS=${assets_arg}" -DOUTPUT=${assets_cpp} -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_text.cmake
  DEPENDS ${asset_files} ${CMAKE_CURRENT_SOURCE_DIR}/embed_text.cmake
  COMMENT "Embedding the viewer's page and three.js" VERBATIM)

add_library(wae_viewer STATIC viewer_layout.cpp viewer_page.cpp ${assets_cpp})
target_link_libraries(wae_viewer PUBLIC wae_motion)
target_include_directories(wae_viewer PRIVATE ${PROJECT_SOURCE_DIR})
