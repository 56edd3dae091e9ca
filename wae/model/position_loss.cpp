#include "wae/model/position_loss.hpp"

namespace wae {

Eigen::RowVectorXd position_std(const std::vector<Sequence>& normalized, const Normalization& stats) {
  Eigen::RowVectorXd sum = Eigen::RowVectorXd::Zero(3 * kNumJoints), sum_sq = sum;
  long frames = 0;
  for (const Sequence& s : normalized) {
    const Frames raw = stats.unnormalize(s.frames);
    for (Eigen::Index t = 0; t < raw.rows(); ++t, ++frames) {
      Eigen::RowVectorXd frame = raw.row(t);
      frame.head(3).setZero();  // the root at the origin, as the loss's own forward kinematics has it
      const Pose p = forward_kinematics(frame);
      const Eigen::RowVectorXd flat = Eigen::Map<const Eigen::RowVectorXd>(p.data(), p.size());
      sum += flat, sum_sq += flat.cwiseAbs2();
    }
  }
  if (frames < 2) throw std::invalid_argument("position_std: fewer than 2 training frames");
  const Eigen::RowVectorXd mean = sum / double(frames);
  return ((sum_sq / double(frames) - mean.cwiseAbs2()).cwiseMax(0.0) * (double(frames) / double(frames - 1)))
      .cwiseSqrt();
}

}  // namespace wae
