#pragma once
// One rank's part of a batch in a data-parallel run: clips begin … begin + count − 1 of `total`.
// The ranks' parts are contiguous, in rank order, and as equal as can be (the first total mod N
// ranks get one clip more), so every rank knows every part without a message.
//
//   const nn::BatchShard shard = nn::BatchShard::of(32, world.rank(), world.size());
//   const ad::Tensor<float> mine = shard.rows_of(X);   // X time-major [T·32, D] → [T·count, D]
//
// The default is the whole batch, whatever its size: a run of one process.

#include <stdexcept>
#include <vector>

#include <fmt/format.h>

#include "autodiff/tensor.hpp"

namespace nn {

struct BatchShard {
  ad::Index begin = 0, count = 0, total = 0;  // count = total: the whole batch (also the default 0, 0, 0)

  static BatchShard of(ad::Index total, int rank, int ranks) {
    if (ranks < 1 || rank < 0 || rank >= ranks)
      throw std::invalid_argument(fmt::format("BatchShard: rank {} of {} ranks", rank, ranks));
    if (total < ranks)
      throw std::invalid_argument(fmt::format(
          "a batch of {} clips cannot be split over {} processes: each needs a clip or more", total, ranks));
    const ad::Index base = total / ranks, extra = total % ranks, r = rank;
    return {r * base + std::min(r, extra), base + (r < extra ? 1 : 0), total};
  }

  bool whole() const { return count == total; }
  // Each rank's count: what a gather of one row a clip receives from each.
  static std::vector<ad::Index> counts(ad::Index total, int ranks) {
    std::vector<ad::Index> c;
    for (int r = 0; r < ranks; ++r) c.push_back(of(total, r, ranks).count);
    return c;
  }

  // The shard's rows of a time-major tensor [k·total, C] (k frames of `total` clips, frame-major)
  // → [k·count, C]; the tensor itself for the whole batch.
  template <typename T>
  ad::Tensor<T> rows_of(const ad::Tensor<T>& all) const {
    if (whole()) return all;
    if (total <= 0 || all.rows() % total != 0)
      throw std::invalid_argument(
          fmt::format("BatchShard: {} rows are not whole frames of a {}-clip batch", all.rows(), total));
    const ad::Index frames = all.rows() / total;
    ad::Tensor<T> mine(frames * count, all.cols());
    for (ad::Index t = 0; t < frames; ++t) mine.middleRows(t * count, count) = all.middleRows(t * total + begin, count);
    return mine;
  }
};

}  // namespace nn
