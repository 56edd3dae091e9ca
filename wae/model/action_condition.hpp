#pragma once
// The condition of a conditional model (config.actions > 0, model.hpp): each clip's action as a
// one-hot row over the model's actions, in the order its checkpoint lists them.
//
//   ad::Tensor<float> c = wae::one_hot_actions({"walking", "eating"}, m.actions);   // [2, A]
//   std::vector<std::string> names = wae::actions_of(sampler, clips);             // one a clip
//   std::vector<std::string> six = wae::in_turn(m.actions, 6);                     // a, b, c, a, b, c

#include <string>
#include <vector>

#include "autodiff/tensor.hpp"
#include "wae/motion/clips.hpp"

namespace wae {

// [N, A] with row n the one-hot of names[n] among `actions` (A = actions.size()); throws naming the
// first name that is not among them and listing those that are.
ad::Tensor<float> one_hot_actions(const std::vector<std::string>& names, const std::vector<std::string>& actions);

// n names taking `names` in turn: names[k mod names.size()] for k = 0 … n − 1 (none when names is
// empty), so that n samples hold the actions as evenly as they can.
std::vector<std::string> in_turn(const std::vector<std::string>& names, long n);

// The action of each clip's sequence, in the clips' order.
std::vector<std::string> actions_of(const ClipSampler& sampler, const std::vector<Clip>& clips);

}  // namespace wae
