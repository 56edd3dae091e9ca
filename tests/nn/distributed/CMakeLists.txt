# One binary per *_test.cpp file, linked to nn_distributed (and the header-only tensors).
file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src ${test_sources})
  get_filename_component(name ${src} NAME_WE)
  mwae_test(nn_distributed_${name} SOURCES ${src} LIBS nn_distributed autodiff LABELS nn)
endforeach()
