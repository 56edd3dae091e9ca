#pragma once
// The library names its own fields in its errors ("TrainOptions::batch = 1", "ModelConfig::residual
// = false"); the program says them in its flags ("--batch 1", "--no-residual"), so that a user is
// told what to type. Every other word passes through.
//
//   with_flags("TrainOptions::lr = 0: must be > 0")   // "--lr 0: must be > 0"

#include <string>

namespace app {

std::string with_flags(const std::string& message);

}  // namespace app
