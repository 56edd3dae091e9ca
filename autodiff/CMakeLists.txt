# Header-only: every op is a template over the scalar type.
add_library(autodiff INTERFACE)
target_include_directories(autodiff INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(autodiff INTERFACE Eigen3::Eigen fmt::fmt)
if(MWAE_OPENMP)
  target_link_libraries(autodiff INTERFACE OpenMP::OpenMP_CXX)
endif()

# gradcheck.hpp needs ceres/jet.h only (header-only use of Ceres).
find_package(Ceres REQUIRED)
add_library(autodiff_gradcheck INTERFACE)
target_include_directories(autodiff_gradcheck SYSTEM INTERFACE ${CERES_INCLUDE_DIRS})
target_link_libraries(autodiff_gradcheck INTERFACE autodiff)

# tape_graph.hpp: the tape as Graphviz DOT and as JSON.
find_package(nlohmann_json 3 REQUIRED)
add_library(autodiff_graph INTERFACE)
target_link_libraries(autodiff_graph INTERFACE autodiff nlohmann_json::nlohmann_json)
