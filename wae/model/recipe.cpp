#include "wae/model/recipe.hpp"

#include "wae/motion/h36m.hpp"

namespace wae {

Recipe recipe() {
  Recipe r;
  r.config.position_weight = 5;
  r.config.adversarial_weight = 0.1;
  r.config.adversarial_samples = true;
  r.config.speed_match_weight = 5;
  r.actions = h36m_actions();
  return r;
}

}  // namespace wae
