// tape-example: the library in one screen. Fits y = tanh(x·W1ᵀ + b1)·W2ᵀ to a noisy sine with the
// tape and plain gradient descent, printing the loss as it falls.
//   B = 64 points, 1 input, H = 16 hidden units, 1 output.
//   tape-example --dot FILE   also writes the last step's tape as Graphviz DOT (dot -Tsvg FILE).

#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <random>

#include "autodiff/autodiff.hpp"
#include "autodiff/random.hpp"
#include "autodiff/tape_graph.hpp"
#include "nn/io/atomic_file.hpp"

int main(int argc, char** argv) {
  const char* dot = argc == 3 && std::strcmp(argv[1], "--dot") == 0 ? argv[2] : nullptr;
  if (argc != 1 && !dot) {
    std::fprintf(stderr, "usage: tape-example [--dot FILE]\n");
    return 2;
  }
  using M = ad::Tensor<float>;
  std::mt19937_64 rng(7);
  auto normal = [](std::mt19937_64& r) { return float(ad::standard_normal(r)); };
  const int B = 64, H = 16;
  M X(B, 1), Y(B, 1);
  for (int i = 0; i < B; ++i) {
    X(i, 0) = -3 + 6.0f * i / (B - 1);
    Y(i, 0) = std::sin(X(i, 0)) + 0.05f * normal(rng);
  }
  M W1(H, 1), b1 = M::Zero(1, H), W2(1, H);
  for (int k = 0; k < H; ++k) W1(k, 0) = normal(rng), W2(0, k) = 0.3f * normal(rng);

  ad::Tape<float> tape;
  const float lr = 0.05f;
  ad::NodeNames names;
  for (int step = 0; step <= 2000; ++step) {
    tape.clear();  // same shapes every step: the tape reuses its memory
    auto w1 = tape.leaf(W1), c1 = tape.leaf(b1), w2 = tape.leaf(W2), x = tape.constant(X), y = tape.constant(Y);
    auto h = ad::tanh(ad::matmul_nt(x, w1) + c1);  // [B, H]
    auto err = ad::matmul_nt(h, w2) - y;           // [B, 1]
    auto loss = ad::mean(ad::square(err));         // [1, 1]
    tape.backward(loss);
    W1 -= lr * w1.grad();
    b1 -= lr * c1.grad();
    W2 -= lr * w2.grad();
    if (step % 250 == 0) std::printf("step %4d  loss %.5f\n", step, loss.value()(0, 0));
    names = {{w1.id(), "W1"}, {c1.id(), "b1"}, {w2.id(), "W2"}, {x.id(), "X"}, {y.id(), "Y"}};
  }
  if (dot) {
    try {
      io::write_file_atomically(dot, ad::tape_dot(tape, names));  // the last step's tape, still recorded
    } catch (const std::exception& e) {
      std::fprintf(stderr, "error: %s\n", e.what());
      return 1;
    }
    std::printf("the last step's tape (%ld nodes): %s\n", static_cast<long>(tape.size()), dot);
  }
}
