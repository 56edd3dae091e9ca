# The verification suite: one binary holding every op case (autodiff's and nn's), run as one
# ctest test so that it prints the evidence table for all ops together.
file(GLOB case_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/*/*_cases.cpp ${PROJECT_SOURCE_DIR}/tests/autodiff/op_checks.cpp)

add_executable(verification verification_test.cpp ${case_sources})
target_link_libraries(verification PRIVATE autodiff_gradcheck nn GTest::gtest GTest::gtest_main)
target_include_directories(verification PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(verification PRIVATE MWAE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME verification COMMAND verification)
set_tests_properties(verification PROPERTIES LABELS verification)

mwae_test(autodiff_test SOURCES tape_test.cpp composite_test.cpp cross_entropy_test.cpp dropout_test.cpp LIBS autodiff_gradcheck LABELS autodiff)
mwae_test(autodiff_random_test SOURCES random_test.cpp LIBS autodiff LABELS autodiff)
mwae_test(autodiff_huge_pages_test SOURCES huge_pages_test.cpp LIBS autodiff LABELS autodiff)
mwae_test(autodiff_tape_graph_test SOURCES tape_graph_test.cpp LIBS autodiff_graph LABELS autodiff)
