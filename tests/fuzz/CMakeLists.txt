# Fuzz targets of every reader of outside bytes (fuzz_target.hpp says what each must hold to).
# With MWAE_FUZZ (Clang; bench/fuzz.sh) each is a libFuzzer binary <name>_fuzz; in every other
# build it is linked to fuzz_replay.cpp and replays corpus/<name>/ as the test fuzz_<name>: the
# seeds and every input that once was a finding, in seconds, under the sanitizers in their pass.
set(fuzz_targets
    h36m_text wae_motion
    h36m_gzip wae_motion
    bvh wae_motion
    safetensors nn
    checkpoint wae_model
    train_log nn_io
    view_layout wae_viewer)
while(fuzz_targets)
  list(POP_FRONT fuzz_targets name library)
  set(sources ${name}_fuzz.cpp)
  if(name STREQUAL "train_log")
    list(APPEND sources ${PROJECT_SOURCE_DIR}/apps/train_log.cpp)
  endif()
  if(MWAE_FUZZ)
    add_executable(${name}_fuzz ${sources})
    target_link_options(${name}_fuzz PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(${name}_fuzz ${sources} fuzz_replay.cpp)
    add_test(NAME fuzz_${name} COMMAND ${name}_fuzz ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
    set_tests_properties(fuzz_${name} PROPERTIES LABELS fuzz)
  endif()
  target_link_libraries(${name}_fuzz PRIVATE ${library})
  target_include_directories(${name}_fuzz PRIVATE ${PROJECT_SOURCE_DIR})
endwhile()
target_link_libraries(h36m_gzip_fuzz PRIVATE nn_io_gzip)
