find_package(GTest REQUIRED)
include(GoogleTest)

# In the Release build the tests compile at -O1, and the libraries' sources and the programs at -O3.
# A test's cost is instantiating the ops and the model for three scalar types (float, double, Jet),
# and optimizing all of it at -O3 made the tests two thirds of the build's CPU time
# (tests/wae/model/model_test.cpp: 144 s at -O3, 109 s at -O1, 65 s to parse and instantiate it)
# for code that runs for seconds. The tape's ops and most of nn are headers, so in a test binary
# they run at -O1 too; motion-wae, which the Commands tests and the demo's test run, is all -O3.
# So a test that compares an inline function's result, computed in the test, with the library's
# must allow for rounding: from -O2 GCC fuses a·b + c into one FMA (-ffp-contract=fast, its
# default for C++), as the libraries are compiled.
if(CMAKE_BUILD_TYPE STREQUAL "Release")
  add_compile_options(-O1)
  # GCC bug 105593 again (CMakeLists.txt): below -O3, GCC 12 reports the same placeholders of its
  # own AVX-512 intrinsics' headers, which Eigen uses, as -Wuninitialized.
  if(MWAE_NATIVE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    add_compile_options(-Wno-uninitialized)
  endif()
endif()

# mwae_test(NAME SOURCES ... LIBS ... LABELS ... [FIXTURES ...]): one GoogleTest binary, its tests
# known to ctest (each needing the CTest fixtures named, which ctest then runs first).
function(mwae_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS;FIXTURES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  set(fixtures)
  if(ARG_FIXTURES)
    set(fixtures FIXTURES_REQUIRED "${ARG_FIXTURES}")
  endif()
  gtest_discover_tests(${name} PROPERTIES LABELS "${ARG_LABELS}" ${fixtures}
    ENVIRONMENT "MWAE_SOURCE_DIR=${PROJECT_SOURCE_DIR}" DISCOVERY_TIMEOUT 60)
endfunction()

foreach(dir autodiff nn wae apps fuzz)  # mirrors the source tree (fuzz: the readers of outside bytes)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
# The tour's programs (docs/tour/): run by the Release pass only. Their code is the library's,
# which the sanitizer pass's own tests already run, and their Jet instantiations cost minutes to
# compile (CI's time limit).
if(NOT MWAE_SANITIZE)
  add_subdirectory(docs)
endif()

# Every header compiles on its own (includes what it uses): one translation unit per header holding
# only its #include. -O0: nothing is instantiated, so it costs the parsing only, yet that is about
# 3.5 CPU-minutes, so it is an option: scripts/test.sh turns it on for its Release pass alone.
option(MWAE_HEADER_CHECK "Compile every header alone (target headers_alone)" OFF)
if(MWAE_HEADER_CHECK)
find_package(CLI11 REQUIRED)
file(GLOB_RECURSE project_headers RELATIVE ${PROJECT_SOURCE_DIR} CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/autodiff/*.hpp ${PROJECT_SOURCE_DIR}/nn/*.hpp ${PROJECT_SOURCE_DIR}/wae/*.hpp
     ${PROJECT_SOURCE_DIR}/apps/*.hpp)
set(header_units)
foreach(header ${project_headers})
  string(MAKE_C_IDENTIFIER ${header} unit)
  file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/headers/${unit}.cpp CONTENT "#include \"${header}\"\n")
  list(APPEND header_units ${CMAKE_CURRENT_BINARY_DIR}/headers/${unit}.cpp)
endforeach()
add_library(headers_alone OBJECT ${header_units})
target_link_libraries(headers_alone PRIVATE wae_model wae_pictures autodiff_gradcheck CLI11::CLI11)
target_compile_options(headers_alone PRIVATE -O0)
endif()
