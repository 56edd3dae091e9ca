// Checkpoints: parameters under their state_dict names and torch shapes, strict loading that
// changes nothing on failure, and training checkpoints that resume bit for bit.

#include <gtest/gtest.h>

#include <unistd.h>
#include <type_traits>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "autodiff/autodiff.hpp"
#include "nn/adam.hpp"
#include "nn/checkpoint.hpp"
#include "nn/init.hpp"
#include "nn/io/atomic_file.hpp"
#include "nn/linear.hpp"
#include "nn/sgd.hpp"
#include "tests/temporary_files.hpp"

namespace {

namespace fs = std::filesystem;
using nn::Index;
using nn::Tensor;

// x [B, in] → tanh(x W₁ᵀ + b₁) [B, H] → y [B, out]; its parameters are named as a torch
// nn.Module with submodules `encoder` and `decoder` would name them.
template <typename T>
struct Mlp : nn::Module<T> {
  Mlp(Index in, Index hidden, Index out, std::mt19937_64& rng) : encoder(in, hidden, rng), decoder(hidden, out, rng) {}

  ad::Var<T> forward(ad::Var<T> x) const { return decoder.forward(ad::tanh(encoder.forward(x))); }

  void collect(const std::string& prefix, nn::ConstNamedParameters<T>& out) const override {
    encoder.collect(prefix + "encoder.", out);
    decoder.collect(prefix + "decoder.", out);
  }

  nn::Linear<T> encoder;
  nn::Linear<T> decoder;
};

constexpr Index kIn = 4, kHidden = 6, kOut = 3, kBatch = 8;

// One training step on a fresh random batch drawn from `rng`: so that resuming also needs the
// generator's state, as real training (batch order, MMD prior samples) does.
template <typename Optimizer>
void train(Mlp<float>& model, Optimizer& optimizer, std::mt19937_64& rng, int steps) {
  ad::Tape<float> tape;
  for (int s = 0; s < steps; ++s) {
    tape.clear();
    model.zero_grad();
    model.place_on(tape);
    auto x = tape.constant(nn::uniform<float>(kBatch, kIn, 1.0, rng));
    auto y = tape.constant(nn::uniform<float>(kBatch, kOut, 1.0, rng));
    auto loss = ad::mean(ad::square(model.forward(x) - y));
    tape.backward(loss);
    model.take_grads();
    optimizer.step();
  }
}

// Bitwise equality (== would call -0 and 0 equal, and NaN unequal to itself).
template <typename T>
bool same_bits(const Tensor<T>& a, const Tensor<T>& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(T) * std::size_t(a.size())) == 0;
}

template <typename T>
void expect_same_parameters(Mlp<T>& a, Mlp<T>& b) {
  auto pa = a.parameters(), pb = b.parameters();
  ASSERT_EQ(pa.size(), pb.size());
  for (std::size_t k = 0; k < pa.size(); ++k)
    EXPECT_TRUE(same_bits(pa[k].second->value, pb[k].second->value)) << pa[k].first;
}

class Checkpoint : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("mwae_checkpoint_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string file(const std::string& name) const { return (dir_ / name).string(); }

  fs::path dir_;
};

// Runs f, which must throw std::runtime_error whose message holds every fragment.
template <typename F>
void expect_runtime_error(F f, const std::vector<std::string>& fragments) {
  try {
    f();
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    const std::string message = e.what();
    for (const std::string& s : fragments)
      EXPECT_NE(message.find(s), std::string::npos) << "'" << s << "' not in: " << message;
  }
}

// ---- parameters ----

TEST_F(Checkpoint, ParametersAreStoredUnderTorchNamesAndShapes) {
  std::mt19937_64 rng(1);
  Mlp<float> model(kIn, kHidden, kOut, rng);
  nn::save_parameters(file("m.safetensors"), model, {{"hidden", "6"}});

  const nn::SafetensorsFile f = nn::read_safetensors(file("m.safetensors"));
  EXPECT_EQ(f.metadata(), (std::map<std::string, std::string>{{"hidden", "6"}}));
  ASSERT_EQ(f.tensors().size(), 4u);
  using Shape = std::vector<std::int64_t>;
  EXPECT_EQ(f.at("encoder.weight").shape, (Shape{kHidden, kIn}));
  EXPECT_EQ(f.at("encoder.bias").shape, (Shape{kHidden}));
  EXPECT_EQ(f.at("decoder.weight").shape, (Shape{kOut, kHidden}));
  EXPECT_EQ(f.at("decoder.bias").shape, (Shape{kOut}));
  EXPECT_EQ(f.at("encoder.weight").dtype, nn::DType::F32);
  // Row-major values: weight[i][j] is W(i, j), as torch lays out [out, in].
  const std::vector<double> w = f.values("encoder.weight");
  for (Index i = 0; i < kHidden; ++i)
    for (Index j = 0; j < kIn; ++j) EXPECT_EQ(w[std::size_t(i * kIn + j)], double(model.encoder.weight.value(i, j)));

  std::mt19937_64 rng64(1);
  Mlp<double> model64(kIn, kHidden, kOut, rng64);
  nn::save_parameters(file("m64.safetensors"), model64);
  EXPECT_EQ(nn::read_safetensors(file("m64.safetensors")).at("decoder.bias").dtype, nn::DType::F64);
}

TEST_F(Checkpoint, LoadParametersRestoresEveryValueExactly) {
  std::mt19937_64 rng_a(1), rng_b(2);
  Mlp<float> a(kIn, kHidden, kOut, rng_a), b(kIn, kHidden, kOut, rng_b);
  ASSERT_FALSE(same_bits(a.encoder.weight.value, b.encoder.weight.value));
  nn::save_parameters(file("a.safetensors"), a, {{"k", "v"}});
  const auto metadata = nn::load_parameters(file("a.safetensors"), b);
  EXPECT_EQ(metadata.at("k"), "v");
  expect_same_parameters(a, b);
}

TEST_F(Checkpoint, F64FileLoadsIntoAFloatModelAndBack) {
  std::mt19937_64 rng(3);
  Mlp<double> model64(kIn, kHidden, kOut, rng);
  nn::save_parameters(file("m64.safetensors"), model64);
  std::mt19937_64 other(4);
  Mlp<float> model32(kIn, kHidden, kOut, other);
  nn::load_parameters(file("m64.safetensors"), model32);
  auto p64 = model64.parameters();
  auto p32 = model32.parameters();
  for (std::size_t k = 0; k < p64.size(); ++k)
    EXPECT_TRUE(same_bits(Tensor<float>(p64[k].second->value.cast<float>()), p32[k].second->value)) << p64[k].first;

  nn::save_parameters(file("m32.safetensors"), model32);
  Mlp<double> back(kIn, kHidden, kOut, other);
  nn::load_parameters(file("m32.safetensors"), back);
  EXPECT_TRUE(same_bits(Tensor<double>(model32.decoder.weight.value.cast<double>()), back.decoder.weight.value));
}

TEST_F(Checkpoint, AFileThatDoesNotFitTheModelChangesNothing) {
  std::mt19937_64 rng(5);
  Mlp<float> model(kIn, kHidden, kOut, rng);
  Mlp<float> original = model;

  // Missing: a lone Linear has no "encoder." / "decoder." tensors; unexpected: its own.
  nn::Linear<float> lone(kIn, kHidden, rng);
  nn::save_parameters(file("lone.safetensors"), lone);
  expect_runtime_error([&] { nn::load_parameters(file("lone.safetensors"), model); },
                       {file("lone.safetensors"), "'encoder.weight' [6, 4] is missing", "'decoder.bias' [3] is missing",
                        "'weight' [6, 4] is not in the model"});

  // Wrong shape, same number of values: [in, hidden] for [hidden, in].
  Mlp<float> transposed(kHidden, kIn, kOut, rng);
  nn::save_parameters(file("transposed.safetensors"), transposed);
  expect_runtime_error(
      [&] { nn::load_parameters(file("transposed.safetensors"), model); },
      {file("transposed.safetensors"), "'encoder.weight' has shape [4, 6] in the file, the model expects [6, 4]"});

  // A diverged run's NaN.
  Mlp<float> diverged = model;
  diverged.decoder.bias.value(0, 1) = std::numeric_limits<float>::quiet_NaN();
  nn::save_parameters(file("nan.safetensors"), diverged);
  expect_runtime_error([&] { nn::load_parameters(file("nan.safetensors"), model); },
                       {file("nan.safetensors"), "'decoder.bias'", "non-finite"});

  // An F64 value beyond float's range, for a float model.
  std::mt19937_64 rng64(5);
  Mlp<double> huge(kIn, kHidden, kOut, rng64);
  huge.encoder.bias.value(0, 2) = 1e300;
  nn::save_parameters(file("huge.safetensors"), huge);
  expect_runtime_error([&] { nn::load_parameters(file("huge.safetensors"), model); },
                       {file("huge.safetensors"), "'encoder.bias'", "non-finite", "as F32"});

  // A damaged file.
  io::write_file_atomically(file("junk.safetensors"), "not a safetensors file");
  expect_runtime_error([&] { nn::load_parameters(file("junk.safetensors"), model); }, {file("junk.safetensors")});

  expect_same_parameters(model, original);
}

TEST_F(Checkpoint, ALayerWithAnInconsistentTorchShapeIsRefusedBeforeWriting) {
  std::mt19937_64 rng(6);
  Mlp<float> model(kIn, kHidden, kOut, rng);
  model.decoder.bias.shape = {kOut + 1};
  EXPECT_THROW(nn::save_parameters(file("m.safetensors"), model), std::invalid_argument);
  EXPECT_FALSE(fs::exists(file("m.safetensors")));
  EXPECT_TRUE(temporary_files(file("m.safetensors")).empty());
}

// ---- training checkpoints ----

TEST_F(Checkpoint, AdamResumedFromACheckpointContinuesBitForBit) {
  nn::Adam<float>::Options options;
  options.lr = 0.01;

  // 10 steps straight.
  std::mt19937_64 rng_straight(7);
  Mlp<float> straight(kIn, kHidden, kOut, rng_straight);
  nn::Adam<float> adam_straight(straight.parameters(), options);
  train(straight, adam_straight, rng_straight, 10);

  // 5 steps, a checkpoint, then 5 more in a fresh model, optimizer and generator.
  std::mt19937_64 rng_first(7);
  Mlp<float> first(kIn, kHidden, kOut, rng_first);
  nn::Adam<float> adam_first(first.parameters(), options);
  train(first, adam_first, rng_first, 5);
  nn::save_checkpoint(file("ckpt.safetensors"), first, adam_first, rng_first, {{"epoch", "0"}});

  std::mt19937_64 rng_resumed(99);
  Mlp<float> resumed(kIn, kHidden, kOut, rng_resumed);
  nn::Adam<float> adam_resumed(resumed.parameters(), options);
  const auto metadata = nn::load_checkpoint(file("ckpt.safetensors"), resumed, adam_resumed, rng_resumed);
  EXPECT_EQ(metadata.at("epoch"), "0");
  EXPECT_EQ(metadata.at("step"), "5");
  EXPECT_EQ(adam_resumed.step_count(), 5);
  EXPECT_TRUE(rng_resumed == rng_first);
  expect_same_parameters(first, resumed);
  train(resumed, adam_resumed, rng_resumed, 5);

  expect_same_parameters(straight, resumed);
  EXPECT_EQ(adam_resumed.step_count(), 10);
  EXPECT_TRUE(rng_resumed == rng_straight);
  auto s_straight = adam_straight.state(), s_resumed = adam_resumed.state();
  ASSERT_EQ(s_straight.size(), s_resumed.size());
  for (std::size_t k = 0; k < s_straight.size(); ++k)
    EXPECT_TRUE(same_bits(*s_straight[k].second, *s_resumed[k].second)) << s_straight[k].first;
}

// Saving reads and never writes: it takes the model and the optimizer as const (it once needed a
// const_cast in the trainer), and what a const save wrote restores them exactly.
TEST_F(Checkpoint, SavesFromAConstModelAndOptimizer) {
  nn::Adam<float>::Options options;
  options.lr = 0.01;
  std::mt19937_64 rng(12);
  Mlp<float> model(kIn, kHidden, kOut, rng);
  nn::Adam<float> adam(model.parameters(), options);
  train(model, adam, rng, 3);
  const Mlp<float>& frozen = model;
  const nn::Adam<float>& frozen_adam = adam;
  static_assert(std::is_same_v<decltype(frozen.parameters()), nn::ConstNamedParameters<float>>);
  nn::save_checkpoint(file("const.safetensors"), frozen, frozen_adam, rng);

  std::mt19937_64 other(99);
  Mlp<float> back(kIn, kHidden, kOut, other);
  nn::Adam<float> back_adam(back.parameters(), options);
  nn::load_checkpoint(file("const.safetensors"), back, back_adam, other);
  expect_same_parameters(back, model);
  EXPECT_EQ(back_adam.step_count(), 3);
  const auto a = adam.state(), b = back_adam.state();
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) EXPECT_EQ(*a[k].second, *b[k].second) << a[k].first;
  EXPECT_EQ(other, rng);
}

TEST_F(Checkpoint, OptimizerStateIsStoredBesideTheParametersInTheirShapes) {
  std::mt19937_64 rng(8);
  Mlp<float> model(kIn, kHidden, kOut, rng);
  nn::Adam<float> adam(model.parameters(), nn::Adam<float>::Options{});
  train(model, adam, rng, 2);
  nn::save_checkpoint(file("ckpt.safetensors"), model, adam, rng);

  const nn::SafetensorsFile f = nn::read_safetensors(file("ckpt.safetensors"));
  EXPECT_EQ(f.tensors().size(), 4u * 3);  // each parameter, its m and its v
  using Shape = std::vector<std::int64_t>;
  EXPECT_EQ(f.at("optimizer.exp_avg.encoder.weight").shape, (Shape{kHidden, kIn}));
  EXPECT_EQ(f.at("optimizer.exp_avg_sq.decoder.bias").shape, (Shape{kOut}));
  EXPECT_EQ(f.values("optimizer.exp_avg.decoder.bias"),
            (std::vector<double>(adam.state()[6].second->data(), adam.state()[6].second->data() + kOut)));
  EXPECT_EQ(adam.state()[6].first, "exp_avg.decoder.bias");
  EXPECT_EQ(f.metadata().at("step"), "2");

  // The weights alone load from a training checkpoint.
  std::mt19937_64 other(9);
  Mlp<float> weights_only(kIn, kHidden, kOut, other);
  nn::load_parameters(file("ckpt.safetensors"), weights_only);
  expect_same_parameters(model, weights_only);
}

TEST_F(Checkpoint, SgdMomentumResumesBitForBit) {
  nn::SGD<float>::Options options;
  options.lr = 0.05;
  options.momentum = 0.9;
  std::mt19937_64 rng_straight(10), rng_first(10), rng_resumed(11);
  Mlp<float> straight(kIn, kHidden, kOut, rng_straight), first(kIn, kHidden, kOut, rng_first);
  nn::SGD<float> sgd_straight(straight.parameters(), options), sgd_first(first.parameters(), options);
  train(straight, sgd_straight, rng_straight, 6);
  train(first, sgd_first, rng_first, 3);
  nn::save_checkpoint(file("ckpt.safetensors"), first, sgd_first, rng_first);

  Mlp<float> resumed(kIn, kHidden, kOut, rng_resumed);
  nn::SGD<float> sgd_resumed(resumed.parameters(), options);
  nn::load_checkpoint(file("ckpt.safetensors"), resumed, sgd_resumed, rng_resumed);
  train(resumed, sgd_resumed, rng_resumed, 3);
  expect_same_parameters(straight, resumed);
}

TEST_F(Checkpoint, ABadTrainingCheckpointChangesNothing) {
  std::mt19937_64 rng(12);
  Mlp<float> model(kIn, kHidden, kOut, rng);
  nn::Adam<float> adam(model.parameters(), nn::Adam<float>::Options{});
  train(model, adam, rng, 3);
  nn::save_checkpoint(file("good.safetensors"), model, adam, rng);

  std::mt19937_64 fresh_rng(13);
  Mlp<float> fresh(kIn, kHidden, kOut, fresh_rng);
  nn::Adam<float> fresh_adam(fresh.parameters(), nn::Adam<float>::Options{});
  const Mlp<float> fresh_before = fresh;
  const std::mt19937_64 fresh_rng_before = fresh_rng;
  auto unchanged = [&] {
    Mlp<float> copy = fresh_before;
    expect_same_parameters(fresh, copy);
    EXPECT_EQ(fresh_adam.step_count(), 0);
    EXPECT_TRUE(fresh_adam.state()[0].second->isZero(0));
    EXPECT_TRUE(fresh_rng == fresh_rng_before);
  };

  // Parameters only: no optimizer state, no step, no generator.
  nn::save_parameters(file("weights.safetensors"), model);
  expect_runtime_error([&] { nn::load_checkpoint(file("weights.safetensors"), fresh, fresh_adam, fresh_rng); },
                       {file("weights.safetensors"), "not a training checkpoint"});
  unchanged();

  // Rewrites the good checkpoint with one metadata value replaced.
  const nn::SafetensorsFile good = nn::read_safetensors(file("good.safetensors"));
  auto with_metadata = [&](const std::string& key, const std::string& value) {
    std::vector<std::vector<float>> values;
    std::vector<nn::TensorView> views;
    for (const nn::TensorInfo& t : good.tensors()) {
      values.emplace_back(t.count());
      good.copy_values(t.name, values.back().data(), t.count());
    }
    for (std::size_t k = 0; k < good.tensors().size(); ++k)
      views.emplace_back(good.tensors()[k].name, good.tensors()[k].shape, values[k].data());
    auto metadata = good.metadata();
    metadata[key] = value;
    nn::write_safetensors(file("bad.safetensors"), views, metadata);
    return file("bad.safetensors");
  };
  expect_runtime_error([&] { nn::load_checkpoint(with_metadata("step", "-3"), fresh, fresh_adam, fresh_rng); },
                       {file("bad.safetensors"), "'step' is '-3'"});
  expect_runtime_error([&] { nn::load_checkpoint(with_metadata("step", "3x"), fresh, fresh_adam, fresh_rng); },
                       {"'step' is '3x'"});
  expect_runtime_error([&] { nn::load_checkpoint(with_metadata("rng", "1 2 3"), fresh, fresh_adam, fresh_rng); },
                       {file("bad.safetensors"), "'rng'"});
  const std::string rng_text = good.metadata().at("rng");
  expect_runtime_error(
      [&] { nn::load_checkpoint(with_metadata("rng", rng_text + " 7"), fresh, fresh_adam, fresh_rng); }, {"'rng'"});
  unchanged();

  // A different optimizer's state: SGD with momentum has momentum buffers, Adam's file has none.
  nn::SGD<float>::Options momentum;
  momentum.momentum = 0.9;
  nn::SGD<float> sgd(fresh.parameters(), momentum);
  expect_runtime_error([&] { nn::load_checkpoint(file("good.safetensors"), fresh, sgd, fresh_rng); },
                       {"'optimizer.momentum_buffer.encoder.weight' [6, 4] is missing",
                        "'optimizer.exp_avg.encoder.weight' [6, 4] is not in the model"});
  unchanged();

  // The same checkpoint loads.
  nn::load_checkpoint(file("good.safetensors"), fresh, fresh_adam, fresh_rng);
  expect_same_parameters(model, fresh);
  EXPECT_TRUE(fresh_rng == rng);
}

TEST_F(Checkpoint, TheCheckpointsOwnMetadataKeysAreReserved) {
  std::mt19937_64 rng(14);
  Mlp<float> model(kIn, kHidden, kOut, rng);
  nn::Adam<float> adam(model.parameters(), nn::Adam<float>::Options{});
  EXPECT_THROW(nn::save_checkpoint(file("c.safetensors"), model, adam, rng, {{"step", "1"}}), std::invalid_argument);
  EXPECT_THROW(nn::save_checkpoint(file("c.safetensors"), model, adam, rng, {{"rng", "1"}}), std::invalid_argument);
  EXPECT_FALSE(fs::exists(file("c.safetensors")));
}

}  // namespace
