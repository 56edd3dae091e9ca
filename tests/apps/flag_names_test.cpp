// The library's field names become the program's flags in what a user reads.

#include <gtest/gtest.h>

#include "apps/flag_names.hpp"

namespace {

TEST(FlagNames, FieldsAndValuesBecomeFlags) {
  EXPECT_EQ(app::with_flags("TrainOptions::lr = 0: must be > 0"), "--lr 0: must be > 0");
  EXPECT_EQ(app::with_flags("TrainOptions::lr_decay_every = -2: must be ≥ 0"), "--lr-decay-every -2: must be ≥ 0");
  EXPECT_EQ(app::with_flags("it holds another model: ModelConfig::hidden = 12 (this run: ModelConfig::hidden = 16), "
                            "ModelConfig::residual = true (this run: ModelConfig::residual = false)"),
            "it holds another model: --hidden 12 (this run: --hidden 16), --residual (this run: --no-residual)");
  EXPECT_EQ(app::with_flags("ModelConfig::dims = 54"), "the data's 54 dims");
  EXPECT_EQ(app::with_flags("ModelConfig::fused = false"), "--fused 0");
  EXPECT_EQ(app::with_flags("ModelConfig::position_weight"), "--position-weight");
  EXPECT_EQ(app::with_flags("ModelConfig::speed_match_weight = 5 (this run: ModelConfig::accel_match_weight = 1)"),
            "--speed-match 5 (this run: --accel-match 1)");
  EXPECT_EQ(app::with_flags("ModelConfig::actions = 15 (this run: ModelConfig::actions = 0)"),
            "--conditional (15 actions) (this run: --no-conditional)");
  EXPECT_EQ(app::with_flags("ModelConfig::sample_units_from_training = true (this run: "
                            "ModelConfig::sample_units_from_training = false)"),
            "--sample-units training (this run: --sample-units batch)");
  EXPECT_EQ(app::with_flags("ModelConfig::sample_units_from_training: needs"), "--sample-units: needs");
  EXPECT_EQ(app::with_flags("no field here: 3 = 3"), "no field here: 3 = 3");
}

}  // namespace
