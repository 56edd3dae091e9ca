#pragma once
// The tape as a picture and as data: what a forward pass recorded, and the order backward visits it.
//
//   ad::Tape<float> tape;  ...  tape.backward(loss);
//   std::ofstream("step.dot") << ad::tape_dot(tape, {{w.id(), "W"}});   // dot -Tsvg step.dot > step.svg
//   nlohmann::json j = ad::tape_json(tape);                               // the same, as data
//   fmt::print("{}", ad::format_summary(ad::tape_summary(tape)));        // nodes and memory by op
//   nlohmann::json s = ad::summary_json(ad::tape_summary(tape));           // the same, as data
//
// Each node shows its id, its op, its shape and whether it needs a gradient, and the bytes of its
// value, its gradient and what its op saved for backward (Node::saved, Node::scratch: the memory its
// slot holds, which clear() keeps for the next op recorded there); each edge runs from an input to
// the op that read it. A node that needs a gradient and has a backward also shows its turn in the
// reverse sweep, which visits the tape newest first: backward(loss) from the newest node, as a
// training step's, makes the loss turn 1.
// A fused op is one node; its `parts` name the composed ops it stands for.
//
// `names` labels leaves (parameters by their dotted names, say); nodes not in it show their op.

#include <algorithm>
#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "autodiff/tape.hpp"

namespace ad {

using NodeNames = std::map<Index, std::string>;

// The bytes a node holds, by what for.
struct NodeBytes {
  std::size_t value = 0, grad = 0, saved = 0;  // saved: Node::saved and Node::scratch together
  std::size_t total() const { return value + grad + saved; }
  NodeBytes& operator+=(const NodeBytes& b) {
    value += b.value, grad += b.grad, saved += b.saved;
    return *this;
  }
};

// The gradient counts once backward has sized it (it keeps that memory across clear()).
template <typename T>
NodeBytes node_bytes(const Node<T>& n) {
  NodeBytes b;
  b.value = static_cast<std::size_t>(n.value.size()) * sizeof(T);
  if (n.requires_grad) b.grad = static_cast<std::size_t>(n.grad.size()) * sizeof(T);
  for (const Tensor<T>& s : n.saved) b.saved += static_cast<std::size_t>(s.size()) * sizeof(T);
  for (const Tensor<T>& s : n.scratch) b.saved += static_cast<std::size_t>(s.size()) * sizeof(T);
  return b;
}

// Each node's turn in the reverse sweep (1 = first visited), 0 for nodes backward skips (those
// that need no gradient, and leaves, which have no backward).
template <typename T>
std::vector<Index> backward_turns(const Tape<T>& tape) {
  std::vector<Index> turn(static_cast<std::size_t>(tape.size()), 0);
  Index k = 0;
  for (Index id = tape.size() - 1; id >= 0; --id) {
    const Node<T>& n = tape.node(id);
    if (n.requires_grad && n.backward) turn[static_cast<std::size_t>(id)] = ++k;
  }
  return turn;
}

inline std::string format_bytes(std::size_t bytes) {
  if (bytes < 1024) return fmt::format("{} B", bytes);
  if (bytes < 1024 * 1024) return fmt::format("{:.1f} KiB", double(bytes) / 1024);
  return fmt::format("{:.1f} MiB", double(bytes) / (1024.0 * 1024.0));
}

namespace detail {

// A DOT double-quoted string's content: '"' and '\' escaped, and a line break as DOT's "\n".
inline std::string dot_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n')
      out += "\\n";
    else
      out += c;
  }
  return out;
}

}  // namespace detail

// Graphviz DOT: leaves as boxes (filled when they need a gradient: parameters; white: data),
// ops as ellipses, fused ops as double octagons with their parts, edges from input to op.
template <typename T>
std::string tape_dot(const Tape<T>& tape, const NodeNames& names = {}) {
  const std::vector<Index> turn = backward_turns(tape);
  std::string dot = "digraph tape {\n  rankdir=TB;\n  node [fontname=\"DejaVu Sans\", fontsize=10];\n";
  for (Index id = 0; id < tape.size(); ++id) {
    const Node<T>& n = tape.node(id);
    const bool leaf = n.inputs.empty() && !n.backward;
    const NodeBytes b = node_bytes(n);
    const auto name = names.find(id);
    std::string label = fmt::format("#{} {}", id, name != names.end() ? name->second : std::string(n.op));
    label += fmt::format("\n{}{}", shape_str(n.value), n.requires_grad ? "  needs grad" : "");
    if (n.parts) label += fmt::format("\n= {}", n.parts);
    label += fmt::format("\nvalue {}", format_bytes(b.value));
    if (b.grad) label += fmt::format(", grad {}", format_bytes(b.grad));
    if (b.saved) label += fmt::format(", saved {}", format_bytes(b.saved));
    if (turn[static_cast<std::size_t>(id)])
      label += fmt::format("\nbackward turn {}", turn[static_cast<std::size_t>(id)]);
    const char* style = leaf      ? (n.requires_grad ? "shape=box, style=filled, fillcolor=\"#dbe8f5\"" : "shape=box")
                        : n.parts ? "shape=doubleoctagon, style=filled, fillcolor=\"#f7e3d6\""
                                  : "shape=ellipse";
    dot += fmt::format("  n{} [label=\"{}\", {}];\n", id, detail::dot_escape(label), style);
    for (Index in : n.inputs) dot += fmt::format("  n{} -> n{};\n", in, id);
  }
  return dot + "}\n";
}

// The same graph as data: {"nodes": [{"id", "op", "name"?, "parts"?, "shape": [r, c], "requires_grad",
// "inputs": [...], "bytes": {"value", "grad", "saved"}, "backward_turn"}]}.
template <typename T>
nlohmann::json tape_json(const Tape<T>& tape, const NodeNames& names = {}) {
  const std::vector<Index> turn = backward_turns(tape);
  nlohmann::json nodes = nlohmann::json::array();
  for (Index id = 0; id < tape.size(); ++id) {
    const Node<T>& n = tape.node(id);
    const NodeBytes b = node_bytes(n);
    nlohmann::json j = {{"id", id},
                        {"op", n.op},
                        {"shape", {n.value.rows(), n.value.cols()}},
                        {"requires_grad", n.requires_grad},
                        {"inputs", n.inputs},
                        {"bytes", {{"value", b.value}, {"grad", b.grad}, {"saved", b.saved}}},
                        {"backward_turn", turn[static_cast<std::size_t>(id)]}};
    if (const auto name = names.find(id); name != names.end()) j["name"] = name->second;
    if (n.parts) j["parts"] = n.parts;
    nodes.push_back(j);
  }
  return {{"nodes", nodes}};
}

// A large tape in a few lines: nodes and memory by op, the most memory first.
struct OpSummary {
  std::string op;
  Index nodes = 0;
  NodeBytes bytes;
};
struct TapeSummary {
  Index nodes = 0;
  NodeBytes bytes;
  std::vector<OpSummary> ops;
};

template <typename T>
TapeSummary tape_summary(const Tape<T>& tape) {
  std::map<std::string, OpSummary> by_op;
  TapeSummary s;
  for (Index id = 0; id < tape.size(); ++id) {
    const Node<T>& n = tape.node(id);
    const NodeBytes b = node_bytes(n);
    OpSummary& o = by_op[n.op];
    o.op = n.op;
    ++o.nodes;
    o.bytes += b;
    ++s.nodes;
    s.bytes += b;
  }
  for (auto& [op, o] : by_op) s.ops.push_back(o);
  std::sort(s.ops.begin(), s.ops.end(), [](const OpSummary& a, const OpSummary& b) {
    return a.bytes.total() != b.bytes.total() ? a.bytes.total() > b.bytes.total() : a.op < b.op;
  });
  return s;
}

// The summary as data: {"nodes", "bytes", "ops": {op: {"nodes", "value_bytes", "grad_bytes", "saved_bytes"}}}.
inline nlohmann::json summary_json(const TapeSummary& s) {
  nlohmann::json ops = nlohmann::json::object();
  for (const OpSummary& o : s.ops)
    ops[o.op] = {{"nodes", o.nodes},
                 {"value_bytes", o.bytes.value},
                 {"grad_bytes", o.bytes.grad},
                 {"saved_bytes", o.bytes.saved}};
  return {{"nodes", s.nodes}, {"bytes", s.bytes.total()}, {"ops", ops}};
}

inline std::string format_summary(const TapeSummary& s) {
  std::string out = fmt::format("{:<16} {:>7} {:>11} {:>11} {:>11}\n", "op", "nodes", "values", "gradients", "saved");
  for (const OpSummary& o : s.ops)
    out += fmt::format("{:<16} {:>7} {:>11} {:>11} {:>11}\n", o.op, o.nodes, format_bytes(o.bytes.value),
                       format_bytes(o.bytes.grad), format_bytes(o.bytes.saved));
  out += fmt::format("{:<16} {:>7} {:>11} {:>11} {:>11}   ({} in all)\n", "all", s.nodes, format_bytes(s.bytes.value),
                     format_bytes(s.bytes.grad), format_bytes(s.bytes.saved), format_bytes(s.bytes.total()));
  return out;
}

}  // namespace ad
