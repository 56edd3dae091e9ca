cmake_minimum_required(VERSION 3.18)
project(motion-wae VERSION 0.1 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MWAE_NATIVE "Optimize for this machine's processor (-march=native); OFF for portable binaries" ON)
option(MWAE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(MWAE_WERROR "Treat warnings as errors" OFF)
option(MWAE_TESTS "Build the tests" ON)
option(MWAE_BENCH "Build the Google Benchmark binaries (bench/)" ON)
option(MWAE_OPENMP "Use both cores (OpenMP) for the large matrix products" ON)
option(MWAE_MPI "Data-parallel training over OpenMPI when it is found (mpirun -np N motion-wae train; docs/distributed.md)" ON)
option(MWAE_FUZZ "Build only the libraries and the libFuzzer targets (tests/fuzz/; Clang; bench/fuzz.sh)" OFF)

add_compile_options(-Wall -Wextra)
if(MWAE_WERROR)
  add_compile_options(-Werror)
endif()
if(MWAE_NATIVE)
  add_compile_options(-march=native)
  # GCC 12's own AVX-512 intrinsic headers trip -Wmaybe-uninitialized when Eigen uses them
  # (GCC bug 105593); the warning points into the compiler's headers, not at our code.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    add_compile_options(-Wno-maybe-uninitialized)
  endif()
endif()
if(CMAKE_BUILD_TYPE STREQUAL "Release")
  add_compile_options(-O3)
endif()
if(MWAE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  # GCC's manual: the sanitizers' instrumentation makes -Wmaybe-uninitialized report false positives
  # (seen in libstdc++'s <regex> and <functional> with GCC 12).
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-Wno-maybe-uninitialized)
  endif()
  add_link_options(-fsanitize=address,undefined)
endif()
if(MWAE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "MWAE_FUZZ needs Clang's libFuzzer: configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # Coverage for libFuzzer in every library; the targets alone link its main (tests/fuzz/).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
if(MWAE_OPENMP)
  # Eigen splits its large products over OpenMP's threads, and nn/packed_product.hpp its weight's rows.
  find_package(OpenMP REQUIRED)
endif()
set(MWAE_HAVE_MPI OFF)
if(MWAE_MPI AND NOT MWAE_FUZZ)
  # Optional: without it, train runs as one process (nn/distributed/communicator.hpp).
  set(MPI_CXX_SKIP_MPICXX ON)  # the C API only: MPI's C++ bindings are deprecated
  find_package(MPI COMPONENTS CXX)
  if(MPI_CXX_FOUND)
    set(MWAE_HAVE_MPI ON)
  else()
    message(STATUS "OpenMPI not found (Debian: libopenmpi-dev): train runs as one process only")
  endif()
endif()

# Under the sanitizers the libraries and programs are compiled at -O1, the level AddressSanitizer's
# manual advises, and the tests at the build type's level (scripts/test.sh: -O0). The tests'
# translation units instantiate the most templates (Jets, three scalar types) and compile about
# twice as fast at -O0; the libraries do the tests' work: at -O0 a sanitized `evaluate` of the
# Commands tests took 76 s, at -O1 10 s.
get_directory_property(compile_options_before_libraries COMPILE_OPTIONS)
if(MWAE_SANITIZE)
  add_compile_options(-O1)
endif()
# Source lists: a library or program names its sources (a new .cpp is one word in its folder's
# CMakeLists.txt, and nothing is compiled by accident); a folder of conventions globs its pattern,
# so that a new file of the kind joins by its name alone: tests/**/*_test.cpp (a binary each),
# tests/*/*_cases.cpp (op checks, one binary), bench/*_bench.cpp, docs/tour/*.cpp.
add_subdirectory(autodiff)
foreach(dir nn wae)  # in dependency order
  add_subdirectory(${dir})
endforeach()
if(NOT MWAE_FUZZ)
  add_subdirectory(apps)
endif()
if(MWAE_BENCH AND NOT MWAE_FUZZ)
  add_subdirectory(bench)
endif()
set_directory_properties(PROPERTIES COMPILE_OPTIONS "${compile_options_before_libraries}")

if(MWAE_FUZZ)
  add_subdirectory(tests/fuzz)
elseif(MWAE_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
