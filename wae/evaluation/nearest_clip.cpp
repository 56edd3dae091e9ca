#include "wae/evaluation/nearest_clip.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace wae {

namespace {

using Columns = Eigen::MatrixXf;  // column-major: one dim's frames contiguous

// A sequence cut into `stride` phases: phase r holds frames r, r + s, r + 2s, ... column-major, so
// that frame k·s + t of the sequence, for every grid start k·s at once, is the contiguous segment
// phase[t mod s].col(d).segment(t / s, K).
struct Phases {
  std::vector<Columns> phase;
  Eigen::Index starts = 0;  // K: grid starts 0, s, ..., (K − 1)s
};

Phases phases_of(const Frames& frames, int T, int s) {
  Phases p;
  const Eigen::Index N = frames.rows();
  p.starts = (N - T) / s + 1;
  for (int r = 0; r < s; ++r) {
    const Eigen::Index rows = (N - r + s - 1) / s;
    Columns c(rows, frames.cols());
    for (Eigen::Index i = 0; i < rows; ++i) c.row(i) = frames.row(r + i * s).cast<float>();
    p.phase.push_back(std::move(c));
  }
  return p;
}

// acc[k] = T·J · joint_distance(query, frames k·s .. k·s + T − 1), for every grid start k at once.
void grid_distances(const Eigen::MatrixXf& query, const Phases& p, int s, Eigen::ArrayXf& acc) {
  const Eigen::Index K = p.starts;
  acc.head(K).setZero();
  for (Eigen::Index t = 0; t < query.rows(); ++t) {
    const Columns& c = p.phase[size_t(t % s)];
    const Eigen::Index first = t / s;
    for (Eigen::Index g = 0; g < query.cols(); g += 3) {
      const auto dx = c.col(g).segment(first, K).array() - query(t, g);
      const auto dy = c.col(g + 1).segment(first, K).array() - query(t, g + 1);
      const auto dz = c.col(g + 2).segment(first, K).array() - query(t, g + 2);
      acc.head(K) += (dx.square() + dy.square() + dz.square()).sqrt();
    }
  }
}

// joint_distance(query, frames start .. start + T − 1), in double, without copying the clip out.
double distance_at(const Frames& query, const Frames& frames, Eigen::Index start) {
  double sum = 0;
  for (Eigen::Index t = 0; t < query.rows(); ++t)
    for (Eigen::Index g = 0; g < query.cols(); g += 3)
      sum += (query.row(t).segment(g, 3) - frames.row(start + t).segment(g, 3)).norm();
  return sum / double(query.rows() * (query.cols() / 3));
}

}  // namespace

std::vector<NearestClip> nearest_clips(const std::vector<Frames>& queries, const std::vector<Sequence>& sequences,
                                       int stride, int keep) {
  if (queries.empty()) throw std::invalid_argument("nearest_clips: no query clip");
  if (stride < 1 || keep < 1)
    throw std::invalid_argument(fmt::format("nearest_clips: stride {} and keep {} must be at least 1", stride, keep));
  const Eigen::Index T = queries[0].rows(), D = queries[0].cols();
  if (T < 1 || D < 3 || D % 3 != 0)
    throw std::invalid_argument(fmt::format("nearest_clips: query 0 is [{}, {}], not [T, 3J]", T, D));
  for (size_t q = 0; q < queries.size(); ++q)
    if (queries[q].rows() != T || queries[q].cols() != D)
      throw std::invalid_argument(fmt::format("nearest_clips: query {} is [{}, {}], query 0 [{}, {}]", q,
                                              queries[q].rows(), queries[q].cols(), T, D));
  std::vector<Phases> phases(sequences.size());
  Eigen::Index most_starts = 0;
  for (size_t i = 0; i < sequences.size(); ++i) {
    const Frames& f = sequences[i].frames;
    if (f.cols() != D)
      throw std::invalid_argument(fmt::format("nearest_clips: sequence {} ({}) has {} dims, the queries {}", i,
                                              sequence_name(sequences[i]), f.cols(), D));
    if (f.rows() < T) continue;  // holds no clip: phases[i].starts stays 0
    phases[i] = phases_of(f, int(T), stride);
    most_starts = std::max(most_starts, phases[i].starts);
  }
  if (most_starts == 0)
    throw std::invalid_argument(fmt::format("nearest_clips: no sequence has the queries' {} frames", T));

  std::vector<NearestClip> best(queries.size());
  // Per thread: the accumulator, allocated here so that nothing inside the parallel region can throw.
#ifdef _OPENMP
  const int threads = std::max(1, Eigen::nbThreads());
#else
  const int threads = 1;
#endif
  std::vector<Eigen::ArrayXf> accs(size_t(threads), Eigen::ArrayXf::Zero(most_starts));
  std::vector<std::vector<NearestClip>> candidates(queries.size(), std::vector<NearestClip>(size_t(keep)));
  std::vector<Eigen::MatrixXf> query_f(queries.size());
  for (size_t q = 0; q < queries.size(); ++q) query_f[q] = queries[q].cast<float>();
  const auto by_error = [](const NearestClip& a, const NearestClip& b) { return a.error < b.error; };

#ifdef _OPENMP
#pragma omp parallel for num_threads(threads) schedule(dynamic)
#endif
  for (long q = 0; q < long(queries.size()); ++q) {
#ifdef _OPENMP
    Eigen::ArrayXf& acc = accs[size_t(omp_get_thread_num())];
#else
    Eigen::ArrayXf& acc = accs[0];
#endif
    // The `keep` best grid starts, worst last (error +inf until filled).
    std::vector<NearestClip>& top = candidates[size_t(q)];
    for (NearestClip& c : top) c = {std::numeric_limits<double>::infinity(), -1, 0};
    for (size_t i = 0; i < sequences.size(); ++i) {
      if (phases[i].starts == 0) continue;
      grid_distances(query_f[size_t(q)], phases[i], stride, acc);
      for (Eigen::Index k = 0; k < phases[i].starts; ++k) {
        if (acc(k) >= top.back().error) continue;
        top.back() = {double(acc(k)), int(i), int(k * stride)};
        std::sort(top.begin(), top.end(), by_error);
      }
    }
    // Every start within stride − 1 of each candidate, scored exactly.
    NearestClip found{std::numeric_limits<double>::infinity(), -1, 0};
    for (const NearestClip& c : top) {
      if (c.sequence < 0) continue;
      const Frames& f = sequences[size_t(c.sequence)].frames;
      const int first = std::max(0, c.start - stride + 1), last = std::min(int(f.rows() - T), c.start + stride - 1);
      for (int start = first; start <= last; ++start) {
        const double e = distance_at(queries[size_t(q)], f, start);
        if (e < found.error) found = {e, c.sequence, start};
      }
    }
    best[size_t(q)] = found;
  }
  return best;
}

}  // namespace wae
