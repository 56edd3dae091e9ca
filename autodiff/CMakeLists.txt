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
