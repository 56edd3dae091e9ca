#include "wae/evaluation/c2st.hpp"

#include <cmath>
#include <random>
#include <stdexcept>

#include <fmt/format.h>

#include "autodiff/autodiff.hpp"
#include "nn/adam.hpp"
#include "nn/linear.hpp"

namespace wae {

namespace {

// n of the rows of x, evenly spread (all of them when n is x's count).
Eigen::MatrixXd thin(const Eigen::MatrixXd& x, Eigen::Index n) {
  Eigen::MatrixXd out(n, x.cols());
  for (Eigen::Index i = 0; i < n; ++i) out.row(i) = x.row(i * x.rows() / n);
  return out;
}

// 0 .. n − 1 shuffled by Fisher–Yates on the raw 64-bit draws (std::shuffle's use of the
// generator is the library's own: the folds would differ between standard libraries).
std::vector<Eigen::Index> shuffled(Eigen::Index n, std::mt19937_64& rng) {
  std::vector<Eigen::Index> order(static_cast<size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) order[size_t(i)] = i;
  for (Eigen::Index i = n - 1; i > 0; --i) std::swap(order[size_t(i)], order[size_t(rng() % std::uint64_t(i + 1))]);
  return order;
}

// Fits logistic regression on (x, y) and returns how many rows of (x_test, y_test) it classifies right.
// y is 0 (set a) or 1 (set b), one a row.
long fit_and_score(const Eigen::MatrixXd& x, const Eigen::VectorXd& y, const Eigen::MatrixXd& x_test,
                   const Eigen::VectorXd& y_test, const C2stOptions& o) {
  // Standardize with the training rows' statistics only: the held-out rows must not shape the fit.
  const Eigen::RowVectorXd mean = x.colwise().mean();
  Eigen::RowVectorXd std = ((x.rowwise() - mean).array().square().colwise().mean()).sqrt();
  for (Eigen::Index f = 0; f < std.size(); ++f)
    if (!(std(f) > 1e-12)) std(f) = 1;
  const Eigen::MatrixXd xs = (x.rowwise() - mean).array().rowwise() / std.array();
  const Eigen::MatrixXd xs_test = (x_test.rowwise() - mean).array().rowwise() / std.array();

  std::mt19937_64 unused(0);
  nn::Linear<double> model(x.cols(), 1, unused);
  model.weight.value.setZero();
  model.bias.value.setZero();
  nn::Adam<double>::Options adam_options;
  adam_options.lr = o.lr;
  nn::Adam<double> adam(model.parameters(), adam_options);
  const ad::Tensor<double> sign = (2 * y.array() - 1).matrix();  // ±1: the label as the logit's sign
  ad::Tape<double> tape;
  for (int step = 0; step < o.steps; ++step) {
    tape.clear();
    model.place_on(tape);
    const ad::Var<double> logit = model.forward(tape.constant(xs));  // [N, 1]
    // −log σ(±z): the logistic loss of each row; + (λ/2)‖w‖²
    const ad::Var<double> fit = -ad::mean(ad::log(ad::sigmoid(ad::mul(tape.constant(sign), logit))));
    const ad::Var<double> loss = fit + (0.5 * o.l2) * ad::sum(ad::square(model.weight.var(tape)));
    tape.backward(loss);
    model.zero_grad();
    model.take_grads();
    adam.step();
  }
  const Eigen::VectorXd z = (xs_test * model.weight.value.transpose()).array() + model.bias.value(0, 0);
  long right = 0;
  for (Eigen::Index i = 0; i < z.size(); ++i) right += (z(i) > 0) == (y_test(i) > 0.5);
  return right;
}

}  // namespace

C2stResult classifier_two_sample_test(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, const C2stOptions& o) {
  if (o.folds < 2 || o.steps < 1 || !(o.lr > 0) || !(o.l2 >= 0) || !std::isfinite(o.lr) || !std::isfinite(o.l2))
    throw std::invalid_argument(
        fmt::format("classifier_two_sample_test: options folds {} (≥ 2), steps {} (≥ 1), lr {} (> 0), l2 {} (≥ 0)",
                    o.folds, o.steps, o.lr, o.l2));
  if (a.cols() != b.cols() || a.cols() == 0)
    throw std::invalid_argument(
        fmt::format("classifier_two_sample_test: the first set has {} features, the second {}", a.cols(), b.cols()));
  const Eigen::Index n = std::min(a.rows(), b.rows());
  if (n < o.folds)
    throw std::invalid_argument(
        fmt::format("classifier_two_sample_test: sets of {} and {} rows; {} folds need at least {} each", a.rows(),
                    b.rows(), o.folds, o.folds));
  if (!a.allFinite() || !b.allFinite())
    throw std::invalid_argument("classifier_two_sample_test: a feature is NaN or infinite");

  const Eigen::MatrixXd sets[2] = {thin(a, n), thin(b, n)};
  std::mt19937_64 rng(o.seed);
  // fold_of[s][i]: the fold of row i of set s; each fold gets n/k or n/k + 1 rows of each set.
  std::vector<int> fold_of[2];
  for (int s = 0; s < 2; ++s) {
    fold_of[s].resize(size_t(n));
    const std::vector<Eigen::Index> order = shuffled(n, rng);
    for (Eigen::Index i = 0; i < n; ++i) fold_of[s][size_t(order[size_t(i)])] = int(i % o.folds);
  }
  C2stResult result;
  result.rows_each = long(n);
  long right = 0, total = 0;
  for (int fold = 0; fold < o.folds; ++fold) {
    Eigen::Index train_rows = 0, test_rows = 0;
    for (int s = 0; s < 2; ++s)
      for (int f : fold_of[s]) (f == fold ? test_rows : train_rows) += 1;
    Eigen::MatrixXd x(train_rows, a.cols()), x_test(test_rows, a.cols());
    Eigen::VectorXd y(train_rows), y_test(test_rows);
    Eigen::Index tr = 0, te = 0;
    for (int s = 0; s < 2; ++s)
      for (Eigen::Index i = 0; i < n; ++i) {
        if (fold_of[s][size_t(i)] == fold)
          x_test.row(te) = sets[s].row(i), y_test(te++) = s;
        else
          x.row(tr) = sets[s].row(i), y(tr++) = s;
      }
    const long fold_right = fit_and_score(x, y, x_test, y_test, o);
    result.fold_accuracy.push_back(double(fold_right) / double(test_rows));
    right += fold_right;
    total += long(test_rows);
  }
  result.accuracy = double(right) / double(total);
  return result;
}

}  // namespace wae
