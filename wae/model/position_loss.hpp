#pragma once
// The loss on joint positions (Jang & Lee 2020's FK loss; QuaterNet's position loss): the decoded
// clip and its target go through the skeleton's forward kinematics on the tape and are compared
// joint by joint, so that an error counts by how far it moves a joint, not by its angle alone: a hip
// angle moves the whole leg, a wrist's moves a hand.
//
// Shapes: Y, target [T·B, D] normalized joint angles; P [T·B, 96] positions (32 joints × xyz).
//   raw  = (Y ⊙ σ + μ)·S + c          S [D, 99] puts used dim k in its column, c holds the ignored
//                                      dims' constant values: the 99-dim frame the data stores
//   P    = forward_kinematics(raw)     root at the origin (wae/model/forward_kinematics.hpp)
//   loss = mean over rows and the J' moving joints of ‖(P_Y − P_target)_j ⊘ s_j‖
// s [96] is each coordinate's std over the training frames: the anchor's normalized positions, so
// that its weight (5) means what it means there. A joint whose coordinates all vary by less than
// 1 mm (the hips, at the origin, and the spine, 0.1 mm from them) is left out: dividing by its
// tiny std would weigh the root's rotation a thousandfold.
//
//   wae::PositionLoss<float> positions(data.stats, wae::position_std(data.train, data.stats));
//   ad::Var<float> loss = positions(Y, target);   // [1, 1]

#include <cmath>
#include <stdexcept>
#include <vector>

#include <fmt/format.h>

#include "autodiff/autodiff.hpp"
#include "wae/model/forward_kinematics.hpp"
#include "wae/motion/h36m.hpp"
#include "wae/motion/normalization.hpp"
#include "wae/motion/skeleton.hpp"

namespace wae {

// Each coordinate's std [96] of the joint positions (root at the origin) over the frames of
// normalized sequences [N, D].
Eigen::RowVectorXd position_std(const std::vector<Sequence>& normalized, const Normalization& stats);

template <typename T>
class PositionLoss {
 public:
  static constexpr double kMinMovement = 1.0;  // mm: a joint's largest coordinate std to count

  PositionLoss(const Normalization& stats, const Eigen::RowVectorXd& coordinate_std) {
    const long D = stats.dims();
    if (coordinate_std.size() != 3 * kNumJoints)
      throw std::invalid_argument(
          fmt::format("PositionLoss: {} position stds, not {}", coordinate_std.size(), 3 * kNumJoints));
    sigma_.resize(1, D), mu_.resize(1, D);
    scatter_ = ad::Tensor<T>::Zero(D, stats.values());
    constant_ = stats.mean.cast<T>();
    for (long k = 0; k < D; ++k) {
      const int dim = stats.used[size_t(k)];
      sigma_(0, k) = T(stats.std(dim)), mu_(0, k) = T(stats.mean(dim));
      scatter_(k, dim) = T(1);
      constant_(0, dim) = T(0);
    }
    std::vector<int> moving;
    for (int j = 0; j < kNumJoints; ++j)
      if (coordinate_std.segment(3 * j, 3).maxCoeff() >= kMinMovement) moving.push_back(j);
    if (moving.empty())
      throw std::invalid_argument("PositionLoss: no joint moves by 1 mm or more in the training frames");
    select_ = ad::Tensor<T>::Zero(3 * kNumJoints, 3 * long(moving.size()));
    for (size_t m = 0; m < moving.size(); ++m)
      for (int c = 0; c < 3; ++c) {
        const int coordinate = 3 * moving[m] + c;
        // A coordinate that does not move (an arm's along its bone, say) is compared in mm over the
        // joint's largest std rather than divided by ~0.
        const double s =
            std::max(coordinate_std(coordinate), coordinate_std.segment(3 * moving[m], 3).maxCoeff() * 1e-3);
        select_(coordinate, 3 * long(m) + c) = T(1.0 / s);
      }
  }

  long joints() const { return select_.cols() / 3; }  // J'

  // Y [N, D] → [N, 96] positions in mm
  ad::Var<T> positions(ad::Var<T> Y) const {
    ad::Tape<T>& tape = Y.tape();
    const ad::Var<T> raw = ad::matmul(ad::mul(Y, tape.constant(sigma_)) + tape.constant(mu_), tape.constant(scatter_)) +
                           tape.constant(constant_);
    return forward_kinematics(raw);
  }

  // Y, target [N, D] → [1, 1]
  ad::Var<T> operator()(ad::Var<T> Y, ad::Var<T> target) const {
    const ad::Var<T> difference = positions(Y) - positions(target);
    return ad::mean(ad::groupwise_norm(ad::matmul(difference, Y.tape().constant(select_)), 3));
  }

 private:
  ad::Tensor<T> sigma_, mu_;  // [1, D]
  ad::Tensor<T> scatter_;     // S [D, 99]
  ad::Tensor<T> constant_;    // c [1, 99]
  ad::Tensor<T> select_;      // [96, 3J']: the moving joints' coordinates, each over its std
};

}  // namespace wae
