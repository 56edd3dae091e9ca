// for_each_part: every part runs once, on threads of its own, and an exception thrown in a part
// (a std::bad_alloc from add_product's buffer, say) reaches the caller instead of ending the program.
#include "nn/batch_parts.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <new>
#include <stdexcept>
#include <string>
#include <vector>

#include "tests/eigen_threads.hpp"

namespace {

using nn::detail::Index;

TEST(BatchParts, EveryRowIsInOnePart) {
  const EigenThreads threads(2);
  for (Index B : {0, 1, 7, 8, 31, 64, 1001}) {
    const nn::detail::BatchParts parts = nn::detail::batch_parts(B);
    std::vector<std::atomic<int>> seen(static_cast<std::size_t>(B));
    nn::detail::for_each_part(parts, [&](Index begin, Index rows) {
      for (Index r = begin; r < begin + rows; ++r) ++seen[static_cast<std::size_t>(r)];
    });
    for (Index r = 0; r < B; ++r) EXPECT_EQ(seen[static_cast<std::size_t>(r)], 1) << "B " << B << " row " << r;
  }
}

TEST(BatchParts, AnExceptionInAPartReachesTheCaller) {
  const EigenThreads threads(2);
  const nn::detail::BatchParts parts = nn::detail::batch_parts(64);
  ASSERT_GE(parts.count, 1);
  for (Index failing = 0; failing < parts.count; ++failing) {
    std::atomic<int> ran{0};
    EXPECT_THROW(nn::detail::for_each_part(parts,
                                           [&](Index begin, Index) {
                                             ++ran;
                                             if (begin == parts.begin(failing)) throw std::bad_alloc();
                                           }),
                 std::bad_alloc)
        << "part " << failing;
    EXPECT_EQ(ran, parts.count);  // the other parts finished before the exception came out
  }
  // Its message too, when every part fails: one of them is rethrown.
  try {
    nn::detail::for_each_part(parts, [](Index begin, Index) { throw std::runtime_error("part at " + std::to_string(begin)); });
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("part at ", 0), 0u) << e.what();
  }
}

}  // namespace
