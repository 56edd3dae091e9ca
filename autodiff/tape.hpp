#pragma once
// Tape<T>: the flat record of a computation, swept once in reverse by backward().
//
//   ad::Tape<double> tape;
//   auto w = tape.leaf(W);                  // requires a gradient
//   auto x = tape.constant(X);              // does not
//   auto loss = ad::sum(ad::square(ad::matmul(x, w)));
//   tape.backward(loss);                    // seeds d loss / d loss = 1
//   w.grad();                               // d loss / d W
//   tape.clear();                           // ready for the next step, memory kept
//
// Nodes are stored in creation order, which is already a topological order: an op's inputs
// exist before it. backward() visits them once, newest first, with a plain loop, so a
// recurrence of any length costs no stack. Each node's backward adds (+=) into its inputs'
// gradients, so a value used twice receives both contributions.

#include <atomic>
#include <cmath>
#include <cstdint>
#include <deque>
#include <initializer_list>
#include <stdexcept>
#include <vector>

#include "autodiff/huge_pages.hpp"
#include "autodiff/tensor.hpp"

namespace ad {

template <typename T>
class Tape;
template <typename T>
class NoGrad;

// A handle to one node of a tape: a leaf, or the output of an op. Cheap to copy.
//
// It also carries the tape's generation at its making. clear() starts a new generation and
// reuses the node ids, so a handle kept from before a clear() would otherwise silently address
// whatever node now holds its id; every use below compares the two generations (one integer
// compare) and throws std::logic_error for such a stale handle, or for an empty Var{}.
template <typename T>
class Var {
 public:
  Var() = default;

  Tape<T>& tape() const { return live("tape"); }
  Index id() const { return id_; }
  const Tensor<T>& value() const { return live("value").value(id_); }
  const Tensor<T>& grad() const { return live("grad").grad(id_); }
  Index rows() const { return value().rows(); }
  Index cols() const { return value().cols(); }
  bool requires_grad() const { return live("requires_grad").requires_grad(id_); }
  bool is_on(const Tape<T>& tape) const { return tape_ == &tape; }
  // True when this handle addresses a node of its tape's current generation (of `tape`'s).
  bool is_live() const { return tape_ && generation_ == tape_->generation(); }
  bool is_live_on(const Tape<T>& tape) const { return is_on(tape) && is_live(); }

 private:
  friend class Tape<T>;
  Var(Tape<T>* tape, Index id, std::uint64_t generation) : tape_(tape), id_(id), generation_(generation) {}

  // The tape, after checking that this handle is not empty and not from an earlier generation.
  Tape<T>& live(const char* use) const {
    if (!tape_) throw std::logic_error(fmt::format("{}: an empty Var (made by Var{{}}, on no tape)", use));
    if (generation_ != tape_->generation()) throw stale(use);
    return *tape_;
  }
  std::logic_error stale(const char* use) const {
    return std::logic_error(
        fmt::format("{}: the Var of node {} is from an earlier generation of the tape ({}, now {}): the tape was "
                    "cleared since it was made",
                    use, id_, generation_, tape_->generation()));
  }

  Tape<T>* tape_ = nullptr;
  Index id_ = -1;
  std::uint64_t generation_ = 0;
};

// One recorded value. An op fills `value` at forward time; its `backward` reads `grad`
// (d loss / d value) and adds into the gradients of `inputs`.
template <typename T>
struct Node {
  using Backward = void (*)(Tape<T>&, const Node&);

  const char* op = "leaf";
  const char* parts = nullptr;  // a fused op's composed parts, for the pictures (tape_graph.hpp)
  Index id = -1;                // its place on the tape
  Tensor<T> value;
  Tensor<T> grad;
  bool requires_grad = false;
  std::vector<Index> inputs;
  Backward backward = nullptr;
  double c = 0;        // the op's real constant, if any (scale factor, exponent)
  Index i = 0, j = 0;  // the op's integer constants, if any (slice start, group size)
  // What a fused op keeps for its backward beyond its value (`saved`), and working memory
  // (`scratch`): packed weights, gradients over all frames. Both are kept across clear() so that
  // a step allocates nothing. scratch is mutable because backward, which receives the node
  // const, writes there; what the forward saved stays const.
  std::vector<Tensor<T>> saved;
  mutable std::vector<Tensor<T>> scratch;

  Index a() const { return inputs[0]; }
  Index b() const { return inputs[1]; }
};

template <typename T>
class Tape {
 public:
  using Scalar = T;
  using Backward = typename Node<T>::Backward;

  Tape() = default;
  Tape(const Tape&) = delete;  // Vars point at their tape
  Tape& operator=(const Tape&) = delete;

  // A leaf: an input of the computation. Gradients flow into it when requires_grad.
  Var<T> leaf(const Tensor<T>& value, bool requires_grad = true) {
    Node<T>& n = push("leaf", nullptr);
    n.requires_grad = requires_grad && grad_enabled_;
    n.value = value;
    return finish(n);
  }
  Var<T> constant(const Tensor<T>& value) { return leaf(value, false); }

  // The same value, cut from the graph: no gradient flows through it. (Under Jets the
  // derivative parts are kept, since forward mode has no graph to cut: gradcheck therefore
  // reports a function that detaches, whose tape gradient omits that path.)
  Var<T> detach(Var<T> x) { return leaf(Tensor<T>(x.value()), false); }

  // Appends an op's node; the op writes its value, then calls finish(). The node requires a
  // gradient when any input does (and gradients are enabled).
  Node<T>& record(const char* op, std::initializer_list<Var<T>> inputs, Backward backward) {
    Node<T>& n = push(op, backward);
    for (const Var<T>& v : inputs) add_input(n, v, op);
    return n;
  }
  Node<T>& record(const char* op, const std::vector<Var<T>>& inputs, Backward backward) {
    Node<T>& n = push(op, backward);
    for (const Var<T>& v : inputs) add_input(n, v, op);
    return n;
  }

  Var<T> finish(Node<T>& n) {
    const Index id = n.id;
    if (anomaly_ && !n.value.allFinite())
      throw std::runtime_error(fmt::format("anomaly: op '{}' (node {}) produced a non-finite value, shape {}", n.op, id,
                                           shape_str(n.value)));
    return Var<T>(this, id, generation_);
  }

  // Seeds d loss / d loss = 1 and sweeps the tape once, newest node first.
  void backward(Var<T> loss) {
    check_owned(loss, "backward");
    if (loss.rows() != 1 || loss.cols() != 1)
      throw std::invalid_argument(
          fmt::format("backward: the output has shape {}, not [1, 1]; pass an upstream gradient of that shape",
                      shape_str(loss.value())));
    backward(loss, Tensor<T>::Ones(1, 1));
  }

  // Seeds d loss / d y = dy for a non-scalar y.
  void backward(Var<T> y, const Tensor<T>& dy) {
    check_owned(y, "backward");
    if (dy.rows() != y.rows() || dy.cols() != y.cols())
      throw std::invalid_argument(fmt::format("backward: upstream gradient has shape {}, output has shape {}",
                                              shape_str(dy), shape_str(y.value())));
    for (Index k = 0; k < size_; ++k) {
      Node<T>& n = nodes_[k];
      if (!n.requires_grad) continue;
      resize_streamed(n.grad, n.value.rows(), n.value.cols());  // keeps the memory of the last step
      n.grad.setZero();
    }
    Node<T>& out = nodes_[y.id()];
    if (!out.requires_grad)
      throw std::invalid_argument("backward: the output does not depend on any leaf that requires a gradient");
    out.grad = dy;
    for (Index k = y.id(); k >= 0; --k) {
      const Node<T>& n = nodes_[k];
      if (!n.requires_grad || !n.backward) continue;
      n.backward(*this, n);
      if (anomaly_) check_input_grads(n, k);
    }
  }

  // Forgets every node but keeps their memory: the next step of the same shapes allocates nothing.
  // Handles made before it belong to the previous generation and are refused from now on.
  void clear() {
    size_ = 0;
    generation_ = fresh_generation();
  }
  Index size() const { return size_; }
  std::uint64_t generation() const { return generation_; }

  // Anomaly mode: every op's output (and, in backward, every gradient it produces) is checked,
  // and the first non-finite one throws with the op's name.
  void set_anomaly_detection(bool on) { anomaly_ = on; }
  // Whether ops record gradient paths; switched off only by a NoGrad scope (below).
  bool grad_enabled() const { return grad_enabled_; }

  const Node<T>& node(Index id) const { return nodes_[id]; }
  const Tensor<T>& value(Index id) const { return nodes_[id].value; }
  bool requires_grad(Index id) const { return nodes_[id].requires_grad; }
  const Tensor<T>& grad(Index id) const {
    const Node<T>& n = nodes_[id];
    if (!n.requires_grad)
      throw std::logic_error(fmt::format("grad: node {} ('{}') does not require a gradient", id, n.op));
    return n.grad;
  }

  // For an op's backward: the gradient to add into, or nullptr when that input needs none.
  Tensor<T>* grad_of(Index id) { return nodes_[id].requires_grad ? &nodes_[id].grad : nullptr; }

  // For an op's backward: grad(id) += g, evaluated only when input id needs a gradient.
  template <typename Expr>
  void accumulate(Index id, const Eigen::MatrixBase<Expr>& g) {
    if (Tensor<T>* d = grad_of(id)) d->noalias() += g;
  }

  // grad(id) += g summed over the axes along which input id was broadcast.
  template <typename Expr>
  void accumulate_reduced(Index id, const Eigen::MatrixBase<Expr>& g) {
    Tensor<T>* d = grad_of(id);
    if (!d) return;
    if (d->rows() == g.rows() && d->cols() == g.cols())
      d->noalias() += g;
    else if (d->rows() == 1 && d->cols() == g.cols())
      d->noalias() += g.colwise().sum();
    else if (d->cols() == 1 && d->rows() == g.rows())
      d->noalias() += g.rowwise().sum();
    else if (d->rows() == 1 && d->cols() == 1)
      (*d)(0, 0) += g.sum();
    else  // an op's backward produced a gradient that is no broadcast of its input: a bug in that op
      throw std::logic_error(fmt::format(
          "accumulate_reduced: node {} ('{}') has shape {}, the gradient added into it {}: neither the same, "
          "a broadcast row or column, nor a [1, 1] scalar",
          id, nodes_[id].op, shape_str(*d), shape_str(g.rows(), g.cols())));
  }

  // Throws unless v is a handle of this tape's current generation, naming `op`.
  void check_owned(Var<T> v, const char* op) const { check_input(v, op, size_); }

 private:
  friend class NoGrad<T>;

  Node<T>& push(const char* op, Backward backward) {
    if (size_ == static_cast<Index>(nodes_.size())) nodes_.emplace_back();  // deque: old nodes stay put
    Node<T>& n = nodes_[size_];
    n.id = size_++;
    n.op = op;
    n.parts = nullptr;
    n.backward = backward;
    n.requires_grad = false;
    n.inputs.clear();  // keeps its capacity; `saved` and `scratch` are kept whole for the op to reuse
    n.c = 0;
    n.i = n.j = 0;
    return n;
  }

  void add_input(Node<T>& n, Var<T> v, const char* op) {
    check_input(v, op, size_ - 1);  // the node being recorded is not its own input
    n.inputs.push_back(v.id());
    n.requires_grad = n.requires_grad || (grad_enabled_ && nodes_[v.id()].requires_grad);
  }

  void check_input(Var<T> v, const char* op, Index live_nodes) const {
    if (v.tape_ == this && v.generation_ != generation_) throw v.stale(op);
    if (v.tape_ != this || v.id_ < 0 || v.id_ >= live_nodes)
      throw std::invalid_argument(fmt::format("{}: an input is not a live node of this tape", op));
  }

  void check_input_grads(const Node<T>& n, Index k) const {
    for (Index in : n.inputs)
      if (nodes_[in].requires_grad && !nodes_[in].grad.allFinite())
        throw std::runtime_error(
            fmt::format("anomaly: the backward of op '{}' (node {}) produced a non-finite gradient for node {} ('{}')",
                        n.op, k, in, nodes_[in].op));
  }

  std::deque<Node<T>> nodes_;
  Index size_ = 0;
  // A number no other tape nor clear() has had in this process, so that a handle outliving its tape
  // is refused by a new tape built at the same address too.
  static std::uint64_t fresh_generation() {
    static std::atomic<std::uint64_t> counter{0};
    return ++counter;
  }
  std::uint64_t generation_ = fresh_generation();  // the Vars made since the last clear() carry it
  bool anomaly_ = false;
  bool grad_enabled_ = true;
};

// The one way to say "this pass records no gradients" (evaluation, sampling): for the lifetime of
// the scope, no op on `tape` records a gradient path; the previous setting comes back at its end.
// `active` = false makes it a no-op, for a pass that records gradients only sometimes:
//   ad::NoGrad<float> no_grad(tape, /*active=*/!train);
template <typename T>
class NoGrad {
 public:
  explicit NoGrad(Tape<T>& tape, bool active = true) : tape_(tape), was_(tape.grad_enabled_) {
    if (active) tape_.grad_enabled_ = false;
  }
  ~NoGrad() { tape_.grad_enabled_ = was_; }
  NoGrad(const NoGrad&) = delete;
  NoGrad& operator=(const NoGrad&) = delete;

 private:
  Tape<T>& tape_;
  bool was_;
};

}  // namespace ad
