// Filling clips with the autoencoder: the seen part stays exactly as given, and each round replaces
// the rest by the decoding of the last round's clip.

#include <gtest/gtest.h>

#include <random>

#include "wae/model/autoencoder_fill.hpp"

namespace {

wae::TrainedModel tiny_trained(long T) {
  wae::TrainedModel m;
  m.config.dims = 6, m.config.hidden = 5, m.config.latent = 3, m.config.frames = T;
  std::mt19937_64 rng(21);
  m.model = std::make_unique<wae::SequentialWAE<float>>(m.config, rng);
  return m;
}

std::vector<wae::Frames> random_clips(long n, long T, std::mt19937_64& rng) {
  std::vector<wae::Frames> clips;
  for (long k = 0; k < n; ++k) {
    wae::Frames x(T, 6);
    for (Eigen::Index i = 0; i < x.size(); ++i) x.data()[i] = ad::standard_normal(rng);
    clips.push_back(x);
  }
  return clips;
}

// Clip 0 misses its second joint, clip 1 frames 3..5, clip 2 nothing.
std::vector<wae::Frames> masks(long T) {
  std::vector<wae::Frames> seen(3, wae::Frames::Ones(T, 6));
  seen[0].middleCols(3, 3).setZero();
  seen[1].middleRows(3, 3).setZero();
  return seen;
}

TEST(AutoencoderFill, EachRoundDecodesTheLastAndKeepsTheSeenPart) {
  const long T = 8;
  const wae::TrainedModel m = tiny_trained(T);
  std::mt19937_64 rng(22);
  const std::vector<wae::Frames> given = random_clips(3, T, rng), seen = masks(T);
  const std::vector<wae::Frames> two = wae::autoencoder_fill(m, given, seen, 2),
                                 three = wae::autoencoder_fill(m, given, seen, 3);
  const std::vector<wae::Frames> decoded = m.decode_normalized(m.encode(two));
  for (size_t n = 0; n < given.size(); ++n)
    for (Eigen::Index t = 0; t < T; ++t)
      for (Eigen::Index d = 0; d < 6; ++d) {
        const double expected = seen[n](t, d) == 1 ? given[n](t, d) : decoded[n](t, d);
        EXPECT_EQ(three[n](t, d), expected) << "clip " << n << " frame " << t << " dim " << d;
      }
  // the fill moved the missing part: round 3 is not round 2
  EXPECT_GT((three[0] - two[0]).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_GT((three[1] - two[1]).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_EQ(three[2], given[2]);  // nothing missing, nothing changed
}

TEST(AutoencoderFill, NoRoundsGiveTheGuessesBack) {
  const long T = 8;
  const wae::TrainedModel m = tiny_trained(T);
  std::mt19937_64 rng(23);
  const std::vector<wae::Frames> given = random_clips(3, T, rng);
  const std::vector<wae::Frames> out = wae::autoencoder_fill(m, given, masks(T), 0);
  for (size_t n = 0; n < given.size(); ++n) EXPECT_EQ(out[n], given[n]);
}

TEST(AutoencoderFill, BadShapesAndRoundsAreRefused) {
  const long T = 8;
  const wae::TrainedModel m = tiny_trained(T);
  std::mt19937_64 rng(24);
  const std::vector<wae::Frames> given = random_clips(3, T, rng);
  const auto message = [&](const std::vector<wae::Frames>& clips, const std::vector<wae::Frames>& seen, int rounds) {
    try {
      wae::autoencoder_fill(m, clips, seen, rounds);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(given, masks(T), -1).find("-1 rounds"), std::string::npos);
  EXPECT_NE(message(given, {masks(T)[0]}, 1).find("1 masks for 3 clips"), std::string::npos);
  std::vector<wae::Frames> short_clip = given;
  short_clip[1] = given[1].topRows(5);
  EXPECT_NE(message(short_clip, masks(T), 1).find("clip 1 is [5, 6]"), std::string::npos)
      << message(short_clip, masks(T), 1);
}

}  // namespace
