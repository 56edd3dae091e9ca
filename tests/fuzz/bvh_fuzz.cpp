// BVH text (wae/motion/bvh.hpp): the hierarchy, the motion, and the positions computed from them,
// which is what the viewer's check and the metrics do with a file they are given.
#include <stdexcept>

#include "tests/fuzz/fuzz_target.hpp"
#include "wae/motion/bvh.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string source = "walk.bvh";
  try {
    const wae::Bvh bvh = wae::parse_bvh(fuzz::text(data, size), source);
    fuzz::require(!bvh.nodes.empty(), "an accepted BVH has no node");
    int channels = 0;
    for (std::size_t j = 0; j < bvh.nodes.size(); ++j) {
      const wae::BvhNode& node = bvh.nodes[j];
      fuzz::require(node.parent < int(j), "a node's parent does not precede it");
      fuzz::require(node.first_channel == channels, "a node's channels are not where the previous ones end");
      channels += int(node.channels.size());
    }
    fuzz::require(channels == bvh.channels(), "the channels do not add up to the motion's columns");
    const std::vector<wae::JointPositions> positions = wae::bvh_positions(bvh);
    fuzz::require(positions.size() == std::size_t(bvh.motion.rows()), "not one set of positions a frame");
    for (const wae::JointPositions& p : positions)
      fuzz::require(p.rows() == long(bvh.nodes.size()), "not one position a node");
  } catch (const std::exception& e) {
    fuzz::refused(e, source);
  }
  return 0;
}
