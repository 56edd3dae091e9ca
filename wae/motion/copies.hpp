#pragma once
// Files of one subject that are byte-for-byte another subject's. The Human3.6M copy this project is
// measured on holds such copies: S8's smoking_1 and smoking_2 are S5's, and S6's posing_1 and
// posing_2 are S5's too. Trained on, a copy of a test file is the test set leaking into training
// (the nearest-clip baseline then finds every S5 smoking clip at distance 0); validated on, it lets
// the test subject choose the model. So the loaders drop from each part every sequence that repeats
// one of a part held out further, and say which.
//
//   std::vector<std::string> dropped = wae::drop_copies(train, test);
//   // train no longer holds a sequence whose frames equal a test sequence's;
//   // dropped == {"S8/smoking_1 (the frames of S5/smoking_1)", ...}

#include <string>
#include <vector>

#include "wae/motion/h36m.hpp"

namespace wae {

// Removes from `from` every sequence whose frames (shape and every value) equal those of a sequence
// of `of`, keeping the order of the rest; returns one line for each removed sequence, naming it and
// the sequence it copies.
std::vector<std::string> drop_copies(std::vector<Sequence>& from, const std::vector<Sequence>& of);

}  // namespace wae
