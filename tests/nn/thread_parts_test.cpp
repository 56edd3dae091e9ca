// How the fused ops share their work among threads (nn/thread_parts.hpp): every item is in one
// part, parts start on multiples of their alignment, a recurrence is cut by rows or by units as
// its batch allows, and an exception thrown in a part (a std::bad_alloc from a
// thread's buffer, say) reaches the caller instead of ending the program or leaving a thread at a
// barrier.
#include "nn/thread_parts.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <new>
#include <stdexcept>
#include <string>
#include <vector>

#include "tests/eigen_threads.hpp"

namespace {

using nn::detail::Index;

TEST(ThreadParts, EveryItemIsInOnePart) {
  const EigenThreads threads(2);
  for (Index n : {0, 1, 7, 8, 31, 64, 1001}) {
    const nn::detail::Parts parts = nn::detail::split_for_threads(n, 4, 8);
    std::vector<std::atomic<int>> seen(static_cast<std::size_t>(n));
    nn::detail::for_each_part(parts, [&](Index begin, Index count) {
      for (Index r = begin; r < begin + count; ++r) ++seen[static_cast<std::size_t>(r)];
    });
    for (Index r = 0; r < n; ++r) EXPECT_EQ(seen[static_cast<std::size_t>(r)], 1) << "n " << n << " item " << r;
  }
}

TEST(ThreadParts, ATeamsSharesCoverTheRangeOnMultiplesOfTheAlignment) {
  for (Index size : {1, 2, 3, 5}) {
    for (Index n : {0, 1, 23, 24, 54, 256, 1000}) {
      Index next = 0;
      for (Index t = 0; t < size; ++t) {
        const nn::detail::Range r = nn::detail::Team{t, size}.share(n, 24);
        EXPECT_EQ(r.begin, next) << "thread " << t << " of " << size << ", n " << n;
        EXPECT_GE(r.count, 0);
        if (r.count > 0 && r.begin + r.count < n) {
          EXPECT_EQ(r.count % 24, 0) << "n " << n;
        }
        EXPECT_TRUE(r.begin % 24 == 0 || r.begin == n) << "begins at " << r.begin;
        next = r.begin + r.count;
      }
      EXPECT_EQ(next, n) << size << " threads, n " << n;
    }
  }
}

// A recurrence is cut by batch rows when every thread gets 16 of them (each then has every unit),
// and by hidden units below that (each then has every row); the parts tile what is cut.
TEST(ThreadParts, ARecurrenceIsCutByRowsWhenEachThreadGetsSixteen) {
  const Index H = 72;
  for (Index size : {1, 2, 3})
    for (Index B : {8, 20, 31, 32, 40, 48, 100}) {
      const bool by_rows = B >= nn::detail::kMinPartRows * size;
      Index next_row = 0, next_unit = 0;
      for (Index t = 0; t < size; ++t) {
        const nn::detail::FrameShare s = nn::detail::frame_share<float>(nn::detail::Team{t, size}, B, H);
        const std::string what =
            "thread " + std::to_string(t) + " of " + std::to_string(size) + ", B " + std::to_string(B);
        EXPECT_EQ(s.by_units, !by_rows) << what;
        const nn::detail::Range& cut = by_rows ? s.rows : s.units;
        const nn::detail::Range& whole = by_rows ? s.units : s.rows;
        EXPECT_EQ(whole.begin, 0) << what;
        EXPECT_EQ(whole.count, by_rows ? H : B) << what;
        Index& next = by_rows ? next_row : next_unit;
        EXPECT_EQ(cut.begin, next) << what;
        next = cut.begin + cut.count;
      }
      EXPECT_EQ(by_rows ? next_row : next_unit, by_rows ? B : H) << size << " threads, B " << B;
    }
}

TEST(ThreadParts, AnExceptionInAPartReachesTheCaller) {
  const EigenThreads threads(2);
  const nn::detail::Parts parts = nn::detail::split_for_threads(64, 4, 8);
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
    nn::detail::for_each_part(parts,
                              [](Index begin, Index) { throw std::runtime_error("part at " + std::to_string(begin)); });
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("part at ", 0), 0u) << e.what();
  }
}

// A region's threads meet at every barrier: what one wrote before it, the others read after it.
TEST(ThreadParts, TheBarrierOrdersTheThreadsSteps) {
  const EigenThreads threads(2);
  constexpr int kSteps = 200;
  std::vector<int> written(2, 0);
  std::atomic<int> wrong{0}, teams{0};
  nn::detail::in_parallel(
      2, [&](const nn::detail::Team&) { ++teams; },
      [&](const nn::detail::Team& team, const nn::detail::Barrier& sync) {
        for (int s = 1; s <= kSteps; ++s) {
          written[static_cast<std::size_t>(team.thread)] = s;
          sync();
          for (Index t = 0; t < team.size; ++t)
            if (written[static_cast<std::size_t>(t)] != s) ++wrong;
          sync();
        }
      });
  EXPECT_GE(teams, 1);
  EXPECT_EQ(wrong, 0);
}

// A thread that fails in prepare stops every thread before the body, and its exception comes out.
TEST(ThreadParts, AnExceptionInPrepareSkipsTheBodyAndReachesTheCaller) {
  const EigenThreads threads(2);
  std::atomic<int> bodies{0};
  EXPECT_THROW(nn::detail::in_parallel(
                   2,
                   [](const nn::detail::Team& team) {
                     if (team.thread == team.size - 1) throw std::bad_alloc();
                   },
                   [&](const nn::detail::Team&, const nn::detail::Barrier& sync) {
                     ++bodies;
                     sync();
                   }),
               std::bad_alloc);
  EXPECT_EQ(bodies, 0);
}

}  // namespace
