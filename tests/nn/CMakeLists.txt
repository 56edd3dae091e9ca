# One binary per *_test.cpp file (a broken test file stays its own failure);
# *_cases.cpp files are op checks and join the verification binary (tests/autodiff).
file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src ${test_sources})
  get_filename_component(name ${src} NAME_WE)
  mwae_test(nn_${name} SOURCES ${src} LIBS nn autodiff_gradcheck LABELS nn)
endforeach()
add_subdirectory(io)
add_subdirectory(distributed)
# The float products again through Eigen's kernel (MWAE_KERNEL=eigen), which the builds without
# AVX-512 run, where ours (nn/tile_kernel.hpp) is the default: the fused GRU against the composed
# one, the PyTorch references, whole training steps. Registered in the builds for this machine's
# processor (MWAE_NATIVE), the ones that may have AVX-512 (unless CMAKE_CXX_FLAGS asks for it
# otherwise); in the others, the sanitizers' pass among them, Eigen's kernel is the default and
# these runs would repeat the plain ones (141 of that pass's 813 test-seconds).
if(MWAE_NATIVE)
  foreach(name nn_gru_fused_test nn_gru_test nn_training_test)
    add_test(NAME ${name}_eigen_kernel COMMAND ${name} --gtest_brief=1)
    set_tests_properties(${name}_eigen_kernel PROPERTIES LABELS nn
      ENVIRONMENT "MWAE_KERNEL=eigen;MWAE_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  endforeach()
endif()
