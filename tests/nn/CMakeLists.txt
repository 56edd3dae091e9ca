# One binary per *_test.cpp file (a broken test file stays its own failure);
# *_cases.cpp files are op checks and join the verification binary (tests/autodiff).
file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src ${test_sources})
  get_filename_component(name ${src} NAME_WE)
  mwae_test(nn_${name} SOURCES ${src} LIBS nn autodiff_gradcheck LABELS nn)
endforeach()
add_subdirectory(io)
add_subdirectory(distributed)
