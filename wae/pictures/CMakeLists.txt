# Pictures: PNG line plots, skeleton filmstrips and confusion matrices, drawn with Cairo.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
file(GLOB wae_pictures_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(wae_pictures STATIC ${wae_pictures_sources})
target_link_libraries(wae_pictures PUBLIC wae_motion PkgConfig::CAIRO)
