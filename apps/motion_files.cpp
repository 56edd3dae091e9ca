#include "apps/motion_files.hpp"

#include <filesystem>

#include "wae/motion/bvh.hpp"
#include "wae/motion/h36m.hpp"
#include "wae/motion/skeleton.hpp"
#include "wae/motion/synthetic.hpp"

namespace app {

wae::FilmstripRow write_motion(const std::string& out, const std::string& name, const wae::Frames& motion,
                               int boundary) {
  const std::filesystem::path dir(out);
  wae::write_bvh((dir / (name + ".bvh")).string(), motion);
  wae::write_expmap_file((dir / (name + ".txt")).string(), motion);
  return {name, wae::forward_kinematics_sequence(motion), boundary};
}

}  // namespace app
