# One binary per *_test.cpp file (a broken test file stays its own failure), each linked to the
# library it tests: tests/wae/<part>/ mirrors wae/<part>/.
foreach(part evaluation model motion pictures recognition viewer)
  file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/*_test.cpp)
  foreach(src ${test_sources})
    get_filename_component(name ${src} NAME_WE)
    mwae_test(wae_${name} SOURCES ${src} LIBS wae_${part} autodiff_gradcheck LABELS wae)
  endforeach()
endforeach()
# The Human3.6M test writes its .txt.gz files with zlib itself.
find_package(ZLIB REQUIRED)
target_link_libraries(wae_h36m_test PRIVATE ZLIB::ZLIB)
