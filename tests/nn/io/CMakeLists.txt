# One binary per *_test.cpp file, linked to nn_io only; the gzip reader's test also to nn_io_gzip
# and to zlib, which writes its gzip files.
find_package(ZLIB REQUIRED)
file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src ${test_sources})
  get_filename_component(name ${src} NAME_WE)
  if(name STREQUAL "gzip_file_test")
    mwae_test(nn_io_${name} SOURCES ${src} LIBS nn_io_gzip ZLIB::ZLIB LABELS nn)
  else()
    mwae_test(nn_io_${name} SOURCES ${src} LIBS nn_io LABELS nn)
  endif()
endforeach()
