# The tour's programs (docs/tour/*.cpp): each built and run as a test, so that the tour cannot go
# stale; tour_test checks that docs/tour.md shows each file exactly as it is. A program exits 0
# when what it shows holds; the two "broken" runs must exit 1, as their checks catch the mistake.
file(GLOB tour_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/docs/tour/*.cpp)
foreach(src ${tour_sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(tour_${name} ${src})
  target_link_libraries(tour_${name} PRIVATE wae_model autodiff_gradcheck autodiff_graph)
  target_include_directories(tour_${name} PRIVATE ${PROJECT_SOURCE_DIR})
  add_test(NAME tour_${name} COMMAND tour_${name})
  set_tests_properties(tour_${name} PROPERTIES LABELS docs)
endforeach()
# Exit status 1 (not a crash) and the verdict printed.
foreach(broken "softplus_op --broken" "check_your_function --detached")
  separate_arguments(words UNIX_COMMAND "${broken}")
  list(GET words 0 name)
  list(GET words 1 flag)
  add_test(NAME tour_${name}_${flag}
           COMMAND sh -c "out=$($<TARGET_FILE:tour_${name}> ${flag}); status=$?; echo \"$out\"; [ $status -eq 1 ] && echo \"$out\" | grep -q WRONG")
  set_tests_properties(tour_${name}_${flag} PROPERTIES LABELS docs)
endforeach()
mwae_test(docs_tour_test SOURCES tour_test.cpp LIBS nn_io LABELS docs)
