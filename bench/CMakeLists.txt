# Google Benchmark binaries, one per *_bench.cpp.
find_package(benchmark REQUIRED)
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(src ${bench_sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE wae_model autodiff_gradcheck benchmark::benchmark)
endforeach()
# A cross-check, in the benchmarks only: oneDNN's GRU beside ours, where Debian's libdnnl-dev is
# installed (nothing else needs it, and the build goes on without it).
find_package(dnnl CONFIG QUIET)
if(dnnl_FOUND)
  foreach(name gru_bench product_bench)
    target_link_libraries(${name} PRIVATE DNNL::dnnl)
    target_compile_definitions(${name} PRIVATE MWAE_HAVE_DNNL)
  endforeach()
endif()
