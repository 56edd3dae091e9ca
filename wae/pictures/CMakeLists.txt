# Pictures: PNG line plots, skeleton filmstrips and confusion matrices, drawn with Cairo.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
add_library(wae_pictures STATIC axis_ticks.cpp canvas.cpp confusion_picture.cpp filmstrip.cpp line_plot.cpp)
target_link_libraries(wae_pictures PUBLIC wae_motion PkgConfig::CAIRO)
