// GRUCell and GRU against torch.nn.GRUCell / torch.nn.GRU (names, shapes, gate order, forward,
// gradients), against a scalar transcription of the equations, and through ad::gradcheck.

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "autodiff/autodiff.hpp"
#include "autodiff/gradcheck.hpp"
#include "nn/gru.hpp"
#include "tests/nn/torch_reference.hpp"

namespace {

using nn::Index;
using nn::Tensor;

using torch_reference::expect_close;
using torch_reference::filled;
using torch_reference::reference;

// Printed by tests/nn/make_torch_reference.py. Both modules: I = 3, H = 4, weight_ih = filled(12, 3, 0.5, 0.5),
// weight_hh = filled(12, 4, 0.6, 0.5), bias_ih = filled(1, 12, 0.7, 0.5), bias_hh = filled(1, 12, 0.8, 0.5).
// GRUCell: x = filled(2, 3, 0.9, 1), h = filled(2, 4, 1.0, 0.8), upstream gradient filled(2, 4, 1.1, 1).
// GRU: T = 3, B = 2, X = filled(6, 3, 1.2, 1), h0 = filled(2, 4, 1.3, 0.8), loss = Σ states ⊙ filled(6, 4, 1.4, 1)
// + Σ last ⊙ filled(2, 4, 1.5, 1).
const std::vector<double> kCellH = {-0.37262230719681355, 0.9291345423729244,     0.28659653129985185,
                                    0.1668687068612711,   -0.0007459399309880932, -0.7049110033562467,
                                    0.5590170076040839,   0.1995535081246392};
const std::vector<double> kCellGrad_weight_ih = {
    -0.01183286890525861,  0.02340651311185719,  0.04763744627561043,   0.015325340901929614,  0.007290249834700925,
    -0.004173559643083536, -0.01888999072722062, -0.007573409734462836, 0.0073050641942042326, -0.001833669644218607,
    -0.011406091322747378, -0.01561405002709485, 0.2716254300199556,    0.23377884163784957,   0.08598241113829827,
    -0.017855850396059268, -0.03929188091555991, -0.0422483258878977,   0.07786965651085305,   -0.07463641971770305,
    -0.19203982152679527,  0.00909355411133634,  -0.01883511105034013,  -0.0379053291783131,   0.03385053795330127,
    0.2512937312036317,    0.35054955609603067,  -0.010662953462389956, 0.25632227068591806,   0.4027551257846785,
    0.28226882562357,      0.4105622385058326,   0.3457618154068638,    -0.0433474574240075,   0.057640589096654024,
    0.1315193659061101};
const std::vector<double> kCellGrad_weight_hh = {
    0.02295900987235056,    0.03818542393623893,   0.03545263645920634,   0.01604592009268342,    0.0026176189925176587,
    -0.0004600653457914657, -0.003321373763255541, -0.004620588201963889, -0.0020112180862629433, 0.0024074740957719283,
    0.005693893592744841,   0.0063023859635082625, -0.009375784044958424, -0.013669456690572068,  -0.01153417026345703,
    -0.003974183335056289,  0.13635684031777717,   0.12808596569778746,   0.059574260011706265,   -0.036956151031370864,
    -0.02954625450385851,   -0.03959049600726086,  -0.0310147086198839,   -0.007852219150385304,  -0.0827806534318822,
    -0.1478440655689463,    -0.14337410354168628,  -0.07147306033660573,  -0.01837287656550345,   -0.030449318470562994,
    -0.0282049701151913,    -0.012695383599830095, 0.10177677317979628,   0.1375408461399829,     0.10861731002553138,
    0.028609355813786735,   0.18845849622895336,   0.2928010999125577,    0.25943477116389607,    0.10405221575673226,
    0.17503305775266942,    0.2148982654363535,    0.15369346100729703,   0.02020422033993511,    0.026912554035465983,
    0.04863039784630556,    0.04747660567910047,   0.023993824018587163};
const std::vector<double> kCellGrad_bias_ih = {-0.05957461341631309, 0.033729642698257935, -0.04320637847494352,
                                               0.008129259290996609, 0.477062942522211,    -0.0037320879460958356,
                                               0.3003564369998775,   0.046761471777078414, -0.19710890551525528,
                                               -0.32534016704436103, 0.30217654763520463,  -0.18578346480405078};
const std::vector<double> kCellGrad_bias_hh = {-0.05957461341631309, 0.033729642698257935, -0.04320637847494352,
                                               0.008129259290996609, 0.477062942522211,    -0.0037320879460958356,
                                               0.3003564369998775,   0.046761471777078414, 0.003048015251017208,
                                               -0.31524237705447117, 0.1874163677264476,   -0.10240652818171748};
const std::vector<double> kCellGradX = {0.18762885247820354, -0.02883593757580969, -0.23173873561396588,
                                        0.2170602803026804,  0.0730312213020881,   -0.10534556222118731};
const std::vector<double> kCellGradH = {0.08750409558637479, 0.017256835322941977, 0.15686309650642957,
                                        0.05927280355065262, -0.5475220240637169,  -0.5426858933049723,
                                        -0.3402116003489603, -0.06903713122492672};
const std::vector<double> kSeqStates = {
    -0.36378452674034156, 0.9060875345477616,  0.3631256445226703,  -0.05386937357098011, -0.04971932707289206,
    -0.7643230795655327,  0.6078856537471801,  0.4538295130028047,  -0.03042372511282848, 0.7267647110311433,
    0.19411034035844965,  0.5398569974204175,  -0.308565756265328,  0.7372263088649345,   0.5888256833862936,
    0.14755529058359235,  0.08378390511343756, 0.31116186054241746, 0.6310957418581166,   0.6667755334766421,
    -0.04645722820923709, 0.6693012149948482,  0.17982738537886006, 0.6192147107154018};
const std::vector<double> kSeqLast = {0.08378390511343756, 0.31116186054241746,  0.6310957418581166,
                                      0.6667755334766421,  -0.04645722820923709, 0.6693012149948482,
                                      0.17982738537886006, 0.6192147107154018};
const std::vector<double> kSeqGrad_weight_ih_l0 = {
    0.02870819555671866,   0.06244075813843667,   0.06680645650388856,   -0.029445672687943097, -0.14502280416720342,
    -0.1923934448028045,   -0.026056465177066543, 0.0016587939276616363, 0.028593896328840407,  -0.0698229894319211,
    -0.09680937562199673,  -0.0782647997688262,   0.43494219774030757,   0.24156836243441285,   -0.06541884833417078,
    -0.021076902435113305, -0.11999240096110701,  -0.16247359838210726,  0.04176238412168311,   -0.1799373021113966,
    -0.3170096635635839,   -0.07209787803328876,  -0.03450520153155232,  0.019315810409119546,  -0.3768589664547437,
    -0.14358007019172847,  0.15722677658294007,   -0.22209861693601018,  -0.5519321607700399,   -0.6221833852160115,
    0.0673838345703659,    -0.4773430753596887,   -0.7975680782567828,   -0.5671071270218931,   -0.5995481639231407,
    -0.35001233113285524};
const std::vector<double> kSeqGrad_weight_hh_l0 = {
    0.04257919853121406,   -0.021691267966297924,  0.011247605849882734,  -0.008961292840811957, -0.010136499437301669,
    0.1560622770850565,    -0.0014933932798908605, 0.06378246373970223,   0.014287957951548849,  0.044717697595324096,
    0.009444811120900475,  -0.008691504906312245,  -0.015873176320786185, 0.013383396121575436,  -0.06719090540144367,
    -0.022103235833916993, 0.2015205850958242,     -0.02908169241561967,  -0.07296248973396713,  -0.15006921942686482,
    -0.07651689461335803,  0.10536325186701062,    0.11327028329881152,   0.1708955452841946,    -0.17343333572128078,
    -0.3801820939176134,   -0.276548594645803,     -0.08638724795031713,  -0.014120891021931654, 0.06642894718803352,
    0.01172416835168765,   -0.027339328874123707,  -0.001276579520472776, 0.7860915793270997,    0.15735278092965432,
    -0.00764953904769812,  0.17725386021767425,    0.8851398254451635,    0.20410071221887632,   0.26297155172490405,
    0.14153850646625454,   0.2979280324539966,     -0.294923109529749,    0.04034173571425389,   -0.08496726987138986,
    0.12682747405310144,   -0.2544092863789098,    -0.10187948608170341};
const std::vector<double> kSeqGrad_bias_ih_l0 = {-0.13536782918751597, 0.20077120145218416,  -0.039393405581679516,
                                                 -0.1032771549328097,  0.5489914395918306,   0.3836395153255403,
                                                 0.1257890628980925,   0.0880661447747689,   0.6596127979611418,
                                                 0.5777257906573953,   -0.21047596078273556, -0.8594480154640349};
const std::vector<double> kSeqGrad_bias_hh_l0 = {-0.13536782918751594, 0.20077120145218416,  -0.03939340558167951,
                                                 -0.1032771549328097,  0.5489914395918306,   0.3836395153255403,
                                                 0.12578906289809247,  0.08806614477476891,  0.5846660787324591,
                                                 0.33651361933360774,  -0.10916641489199425, -0.5821665950143747};
const std::vector<double> kSeqGradX = {
    0.20891736242699194,  0.013477858364459569,  -0.1883004930842244,  0.26900959108086997,   0.11460839187764166,
    -0.09369492483116344, -0.24400881747823844,  -0.17264286421867034, -0.020080274297895506, 0.0973031537276727,
    0.10312836832404547,  0.06045069987241319,   0.026473554984480147, 0.07477172998942273,   0.08790359203983042,
    -0.14395475724594414, -0.022338509358209344, 0.10978388852952832};
const std::vector<double> kSeqGradH0 = {0.19362324333102135,  0.09147162727903439, 0.034262362675649194,
                                        -0.12857559653132336, -0.7949254136215373, -0.5746674264864641,
                                        -0.32765879820760113, 0.06202866301627451};

template <typename M>
void set_weights(M& gru) {
  using T = typename std::decay_t<decltype(gru.weight_ih.value)>::Scalar;
  gru.weight_ih.value = filled<T>(12, 3, 0.5, 0.5);
  gru.weight_hh.value = filled<T>(12, 4, 0.6, 0.5);
  gru.bias_ih.value = filled<T>(1, 12, 0.7, 0.5);
  gru.bias_hh.value = filled<T>(1, 12, 0.8, 0.5);
}

// In double, only rounding separates us from torch's float64. In float, the inputs' rounding
// (6e-8 relative) and each op's carried through 3 steps of O(1) values, with gradients that sum
// up to 6 products per entry: a few times 1e-7.
template <typename T>
double tolerance();
template <>
double tolerance<double>() {
  return 1e-14;
}
template <>
double tolerance<float>() {
  return 2e-6;
}

template <typename T>
class GRUTyped : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(GRUTyped, Scalars);

TYPED_TEST(GRUTyped, CellMatchesTorch) {
  using T = TypeParam;
  std::mt19937_64 rng(1);
  nn::GRUCell<T> cell(3, 4, rng);
  set_weights(cell);
  ad::Tape<T> tape;
  cell.place_on(tape);
  auto x = tape.leaf(filled<T>(2, 3, 0.9, 1.0));
  auto h = tape.leaf(filled<T>(2, 4, 1.0, 0.8));
  auto h1 = cell.forward(x, h);
  tape.backward(h1, filled<T>(2, 4, 1.1, 1.0));
  cell.take_grads();

  const double tol = tolerance<T>();
  expect_close(h1.value(), reference(2, 4, kCellH), tol, "h'");
  expect_close(cell.weight_ih.grad, reference(12, 3, kCellGrad_weight_ih), tol, "d weight_ih");
  expect_close(cell.weight_hh.grad, reference(12, 4, kCellGrad_weight_hh), tol, "d weight_hh");
  expect_close(cell.bias_ih.grad, reference(1, 12, kCellGrad_bias_ih), tol, "d bias_ih");
  expect_close(cell.bias_hh.grad, reference(1, 12, kCellGrad_bias_hh), tol, "d bias_hh");
  expect_close(x.grad(), reference(2, 3, kCellGradX), tol, "d x");
  expect_close(h.grad(), reference(2, 4, kCellGradH), tol, "d h");
}

TYPED_TEST(GRUTyped, SequenceMatchesTorch) {
  using T = TypeParam;
  std::mt19937_64 rng(2);
  nn::GRU<T> gru(3, 4, rng);
  set_weights(gru);
  ad::Tape<T> tape;
  gru.place_on(tape);
  auto X = tape.leaf(filled<T>(6, 3, 1.2, 1.0));
  auto h0 = tape.leaf(filled<T>(2, 4, 1.3, 0.8));
  const nn::GRUOutput<T> out = gru.forward(X, h0, 2);
  auto loss = ad::sum(ad::mul(out.states, tape.constant(filled<T>(6, 4, 1.4, 1.0)))) +
              ad::sum(ad::mul(out.last, tape.constant(filled<T>(2, 4, 1.5, 1.0))));
  tape.backward(loss);
  gru.take_grads();

  const double tol = tolerance<T>();
  expect_close(out.states.value(), reference(6, 4, kSeqStates), tol, "states");
  expect_close(out.last.value(), reference(2, 4, kSeqLast), tol, "last");
  expect_close(gru.weight_ih.grad, reference(12, 3, kSeqGrad_weight_ih_l0), tol, "d weight_ih_l0");
  expect_close(gru.weight_hh.grad, reference(12, 4, kSeqGrad_weight_hh_l0), tol, "d weight_hh_l0");
  expect_close(gru.bias_ih.grad, reference(1, 12, kSeqGrad_bias_ih_l0), tol, "d bias_ih_l0");
  expect_close(gru.bias_hh.grad, reference(1, 12, kSeqGrad_bias_hh_l0), tol, "d bias_hh_l0");
  expect_close(X.grad(), reference(6, 3, kSeqGradX), tol, "d X");
  expect_close(h0.grad(), reference(2, 4, kSeqGradH0), tol, "d h0");
}

TEST(GRUCell, ParametersHaveTorchsNamesAndShapes) {
  std::mt19937_64 rng(3);
  nn::GRUCell<float> cell(5, 7, rng);
  const nn::NamedParameters<float> ps = cell.parameters();
  ASSERT_EQ(ps.size(), 4u);
  const std::vector<std::string> names = {"weight_ih", "weight_hh", "bias_ih", "bias_hh"};
  const std::vector<std::vector<std::int64_t>> shapes = {{21, 5}, {21, 7}, {21}, {21}};
  const std::vector<std::pair<Index, Index>> stored = {{21, 5}, {21, 7}, {1, 21}, {1, 21}};
  for (size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(ps[k].first, names[k]);
    EXPECT_EQ(ps[k].second->shape, shapes[k]) << names[k];
    EXPECT_EQ(ps[k].second->value.rows(), stored[k].first) << names[k];
    EXPECT_EQ(ps[k].second->value.cols(), stored[k].second) << names[k];
  }
  EXPECT_EQ(ps[0].second, &cell.weight_ih);
  EXPECT_EQ(ps[3].second, &cell.bias_hh);
  EXPECT_EQ(cell.parameter_count(), 3 * 7 * (5 + 7 + 2));
  EXPECT_EQ(cell.input_size(), 5);
  EXPECT_EQ(cell.hidden_size(), 7);
}

TEST(GRU, ParametersHaveTorchsNamesAndShapes) {
  std::mt19937_64 rng(4);
  nn::GRU<float> gru(5, 7, rng);
  nn::ConstNamedParameters<float> ps;
  gru.collect("encoder.", ps);
  ASSERT_EQ(ps.size(), 4u);
  const std::vector<std::string> names = {"encoder.weight_ih_l0", "encoder.weight_hh_l0", "encoder.bias_ih_l0",
                                          "encoder.bias_hh_l0"};
  const std::vector<std::vector<std::int64_t>> shapes = {{21, 5}, {21, 7}, {21}, {21}};
  for (size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(ps[k].first, names[k]);
    EXPECT_EQ(ps[k].second->shape, shapes[k]) << names[k];
  }
  EXPECT_EQ(ps[1].second, &gru.weight_hh);
  EXPECT_EQ(gru.parameter_count(), 3 * 7 * (5 + 7 + 2));
}

TEST(GRU, InitializationIsUniformWithinOneOverSqrtHidden) {
  std::mt19937_64 rng(5);
  nn::GRU<double> gru(30, 64, rng);  // k = 1/8, not 1/√30: torch's GRU bound uses H for every parameter
  const double k = 1.0 / 8;
  for (auto& [name, p] : gru.parameters()) {
    EXPECT_LE(p->value.cwiseAbs().maxCoeff(), k) << name;
    EXPECT_GT(p->value.cwiseAbs().maxCoeff(), 0.95 * k) << name;
  }
  const auto& W = gru.weight_hh.value;  // 12 288 draws
  EXPECT_NEAR(W.mean(), 0.0, 0.03 * k);
  EXPECT_NEAR((W.array() - W.mean()).square().mean() / (k * k / 3), 1.0, 0.05);
}

// An independent transcription of the equations, one unit j at a time, with the gate blocks
// addressed explicitly: rows j, H + j and 2H + j of the weights are unit j's r, z and n.
Tensor<double> gru_step_by_hand(const nn::GRUCell<double>& c, const Tensor<double>& x, const Tensor<double>& h) {
  const Index H = h.cols();
  auto sigma = [](double v) { return 1 / (1 + std::exp(-v)); };
  Tensor<double> out(h.rows(), H);
  for (Index b = 0; b < h.rows(); ++b)
    for (Index j = 0; j < H; ++j) {
      auto wx = [&](Index row) { return c.weight_ih.value.row(row).dot(x.row(b)) + c.bias_ih.value(0, row); };
      auto uh = [&](Index row) { return c.weight_hh.value.row(row).dot(h.row(b)) + c.bias_hh.value(0, row); };
      const double r = sigma(wx(j) + uh(j));
      const double z = sigma(wx(H + j) + uh(H + j));
      const double n = std::tanh(wx(2 * H + j) + r * uh(2 * H + j));
      out(b, j) = (1 - z) * n + z * h(b, j);
    }
  return out;
}

TEST(GRUCell, GatesAreInTheOrderRZNAsInTheEquations) {
  std::mt19937_64 rng(6);
  nn::GRUCell<double> cell(3, 2, rng);
  const Tensor<double> x = filled<double>(4, 3, 0.2, 1.5), h = filled<double>(4, 2, 0.4, 0.9);
  ad::Tape<double> tape;
  cell.place_on(tape);
  expect_close(cell.forward(tape.constant(x), tape.constant(h)).value(), gru_step_by_hand(cell, x, h), 1e-15,
               "h' against the equations");

  // A cell whose only non-zero parameters are biases isolates each gate: with z ≈ 0 (bias −30)
  // h' = n = tanh(b_in + r·b_hn), and r = σ(b_ir + b_hr) = σ(0) = 1/2 scales b_hn.
  for (auto& [name, p] : cell.parameters()) p->value.setZero();
  cell.bias_ih.value << 0.3, -0.3, -30, -30, 0.2, 0.2;  // r: b_ir = ±0.3, z: −30, n: b_in = 0.2
  cell.bias_hh.value << -0.3, 0.3, 0, 0, 0.8, 0.8;      // r: b_hr = ∓0.3, n: b_hn = 0.8
  tape.clear();
  cell.place_on(tape);
  const Tensor<double> y = cell.forward(tape.constant(x), tape.constant(h)).value();
  for (Index b = 0; b < 4; ++b)
    for (Index j = 0; j < 2; ++j) EXPECT_NEAR(y(b, j), std::tanh(0.2 + 0.5 * 0.8), 1e-12);
  // Now z = 1 exactly in float terms (bias +40): h' = h, whatever n is.
  cell.bias_ih.value << 0.3, -0.3, 40, 40, 0.2, 0.2;
  tape.clear();
  cell.place_on(tape);
  expect_close(cell.forward(tape.constant(x), tape.constant(h)).value(), h, 1e-15, "h' with z = 1");
}

TEST(GRU, EqualsTheCellAppliedFrameByFrame) {
  std::mt19937_64 rng_a(7), rng_b(7);
  nn::GRU<double> gru(3, 5, rng_a);
  nn::GRUCell<double> cell(3, 5, rng_b);  // the same draws, so the same weights
  ASSERT_EQ(gru.weight_hh.value, cell.weight_hh.value);
  const Index T = 4, B = 3;
  const Tensor<double> X = filled<double>(T * B, 3, 0.1, 1.0), h0 = filled<double>(B, 5, 0.2, 0.5);
  ad::Tape<double> tape;
  gru.place_on(tape);
  cell.place_on(tape);
  const nn::GRUOutput<double> out = gru.forward(tape.constant(X), tape.constant(h0), B);
  ASSERT_EQ(out.states.rows(), T * B);
  ASSERT_EQ(out.states.cols(), 5);
  ad::Var<double> h = tape.constant(h0);
  for (Index t = 0; t < T; ++t) {
    h = cell.forward(tape.constant(X.middleRows(t * B, B)), h);
    expect_close(Tensor<double>(out.states.value().middleRows(t * B, B)), h.value(), 1e-14,
                 "frame " + std::to_string(t));
  }
  expect_close(out.last.value(), h.value(), 1e-14, "last");
  EXPECT_EQ(out.last.value(), out.states.value().bottomRows(B)) << "last is not the final frame of states";
}

TEST(GRU, OneFrameIsOneCellStep) {
  std::mt19937_64 rng(8);
  nn::GRU<double> gru(2, 3, rng);
  ad::Tape<double> tape;
  gru.place_on(tape);
  const nn::GRUOutput<double> out =
      gru.forward(tape.constant(filled<double>(4, 2, 0.3, 1)), tape.constant(Tensor<double>::Zero(4, 3)), 4);
  EXPECT_EQ(out.states.rows(), 4);
  EXPECT_EQ(out.states.value(), out.last.value());
}

TEST(GRUCell, GradcheckInDouble) {
  auto f = [](auto& tape, const auto& p) {
    using S = typename std::decay_t<decltype(tape)>::Scalar;
    std::mt19937_64 rng(0);
    nn::GRUCell<S> cell(3, 4, rng);
    cell.weight_ih.place_as(p[2]);  // the checked leaves stand in for place_on()
    cell.weight_hh.place_as(p[3]);
    cell.bias_ih.place_as(p[4]);
    cell.bias_hh.place_as(p[5]);
    return cell.forward(p[0], p[1]);
  };
  const ad::GradcheckReport r = ad::gradcheck(
      f, {filled<double>(2, 3, 0.1, 1.0), filled<double>(2, 4, 0.2, 0.8), filled<double>(12, 3, 0.3, 0.6),
          filled<double>(12, 4, 0.4, 0.6), filled<double>(1, 12, 0.5, 0.5), filled<double>(1, 12, 0.6, 0.5)});
  EXPECT_TRUE(r.ok()) << r.summary();
  EXPECT_LE(r.worst_jet(), 1e-10);
  EXPECT_GE(r.worst_jacobian(), 0) << "the full Jacobian was not built";
  for (const char* op : {"matmul_nt", "add", "slice_cols", "sigmoid", "tanh", "mul", "sub"})
    EXPECT_TRUE(r.ops.count(op)) << op;
}

// Backpropagation through time: 4 frames, every input including h0, states and last both read.
TEST(GRU, GradcheckThroughFourFramesInDouble) {
  auto f = [](auto& tape, const auto& p) {
    using S = typename std::decay_t<decltype(tape)>::Scalar;
    std::mt19937_64 rng(0);
    nn::GRU<S> gru(3, 3, rng);
    gru.weight_ih.place_as(p[2]);
    gru.weight_hh.place_as(p[3]);
    gru.bias_ih.place_as(p[4]);
    gru.bias_hh.place_as(p[5]);
    const nn::GRUOutput<S> out = gru.forward(p[0], p[1], 2);
    return ad::concat_rows(std::vector<ad::Var<S>>{out.states, out.last});
  };
  // Weights of scale ~1, so that h0 and the first frame still matter at the fourth.
  const ad::GradcheckReport r = ad::gradcheck(
      f, {filled<double>(8, 3, 0.1, 1.0), filled<double>(2, 3, 0.2, 0.8), filled<double>(9, 3, 0.3, 1.0),
          filled<double>(9, 3, 0.4, 1.0), filled<double>(1, 9, 0.5, 0.5), filled<double>(1, 9, 0.6, 0.5)});
  EXPECT_TRUE(r.ok()) << r.summary();
  EXPECT_LE(r.worst_jet(), 1e-10);
  EXPECT_GE(r.worst_jacobian(), 0) << "the full Jacobian was not built";
  EXPECT_TRUE(r.ops.count("slice_rows") && r.ops.count("concat_rows"));
}

TEST(GRU, BadShapesThrowNamingTheLayer) {
  std::mt19937_64 rng(9);
  nn::GRU<float> gru(3, 4, rng);
  nn::GRUCell<float> cell(3, 4, rng);
  ad::Tape<float> tape;
  auto X = tape.constant(Tensor<float>::Zero(6, 3));
  auto h0 = tape.constant(Tensor<float>::Zero(2, 4));
  EXPECT_THROW(gru.forward(X, h0, 2), std::logic_error);  // not placed on the tape yet
  EXPECT_THROW(cell.forward(tape.constant(Tensor<float>::Zero(2, 3)), h0), std::logic_error);
  gru.place_on(tape);
  cell.place_on(tape);
  EXPECT_EQ(gru.forward(X, h0, 2).states.rows(), 6);
  auto message = [](auto&& call) {
    try {
      call();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  EXPECT_NE(message([&] { gru.forward(X, h0, 4); }).find("GRU(3 → 4): input X has shape [6, 3]"), std::string::npos);
  EXPECT_NE(message([&] { gru.forward(tape.constant(Tensor<float>::Zero(6, 2)), h0, 2); }).find("[6, 2]"),
            std::string::npos);
  EXPECT_NE(message([&] { gru.forward(X, tape.constant(Tensor<float>::Zero(2, 5)), 2); }).find("h0 has shape [2, 5]"),
            std::string::npos);
  EXPECT_THROW(gru.forward(X, h0, 0), std::invalid_argument);
  EXPECT_NE(message([&] { cell.forward(tape.constant(Tensor<float>::Zero(3, 3)), h0); }).find("GRUCell(3 → 4)"),
            std::string::npos);
  EXPECT_THROW(nn::GRU<float>(0, 4, rng), std::invalid_argument);
  EXPECT_THROW(nn::GRUCell<float>(3, 0, rng), std::invalid_argument);
}

}  // namespace
