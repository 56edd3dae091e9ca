// The tape's pictures and data (autodiff/tape_graph.hpp): every node with its op, shape, gradient
// need and bytes, every input as an edge, and backward's turns newest first.

#include "autodiff/tape_graph.hpp"

#include <gtest/gtest.h>

#include <string>

#include "autodiff/autodiff.hpp"

namespace {

using M = ad::Tensor<float>;

// loss = sum(tanh(x · wᵀ)): x [4, 3] data, w [2, 3] a parameter.
struct Step {
  ad::Tape<float> tape;
  ad::Var<float> w, x, h, loss;
  Step() {
    w = tape.leaf(M::Constant(2, 3, 0.1f));
    x = tape.constant(M::Constant(4, 3, 1.0f));
    h = ad::tanh(ad::matmul_nt(x, w));
    loss = ad::sum(h);
    tape.backward(loss);
  }
};

TEST(TapeGraph, JsonHoldsEveryNodeItsInputsAndBytes) {
  Step s;
  const nlohmann::json j = ad::tape_json(s.tape, {{s.w.id(), "w \"weight\""}});
  const nlohmann::json& nodes = j.at("nodes");
  ASSERT_EQ(nodes.size(), 5u);  // w, x, matmul_nt, tanh, sum
  EXPECT_EQ(nodes[0].at("name"), "w \"weight\"");
  EXPECT_EQ(nodes[0].at("op"), "leaf");
  EXPECT_EQ(nodes[1].at("requires_grad"), false);
  EXPECT_EQ(nodes[2].at("op"), "matmul_nt");
  EXPECT_EQ(nodes[2].at("inputs"), nlohmann::json::parse("[1, 0]"));
  EXPECT_EQ(nodes[2].at("shape"), nlohmann::json::parse("[4, 2]"));
  // Bytes: the value always; the gradient where one is needed; nothing saved by these ops.
  EXPECT_EQ(nodes[2].at("bytes").at("value"), 4 * 2 * sizeof(float));
  EXPECT_EQ(nodes[2].at("bytes").at("grad"), 4 * 2 * sizeof(float));
  EXPECT_EQ(nodes[0].at("bytes").at("grad"), 2 * 3 * sizeof(float));
  EXPECT_EQ(nodes[1].at("bytes").at("grad"), 0u);  // data: no gradient
  // Backward visits the newest node first: the sum, then tanh, then the product; leaves never.
  EXPECT_EQ(nodes[4].at("backward_turn"), 1);
  EXPECT_EQ(nodes[3].at("backward_turn"), 2);
  EXPECT_EQ(nodes[2].at("backward_turn"), 3);
  EXPECT_EQ(nodes[0].at("backward_turn"), 0);
  EXPECT_FALSE(nodes[2].contains("parts"));
}

TEST(TapeGraph, DotDrawsNodesEdgesAndTurns) {
  Step s;
  const std::string dot = ad::tape_dot(s.tape, {{s.w.id(), "w \"weight\""}});
  EXPECT_EQ(dot.rfind("digraph tape {", 0), 0u);
  EXPECT_EQ(dot.substr(dot.size() - 2), "}\n");
  for (const char* edge : {"n0 -> n2;", "n1 -> n2;", "n2 -> n3;", "n3 -> n4;"})
    EXPECT_NE(dot.find(edge), std::string::npos) << edge;
  EXPECT_EQ(dot.find("n4 ->"), std::string::npos);  // the loss feeds nothing
  // Names are escaped for DOT; a parameter is a filled box, data a plain one, an op an ellipse.
  EXPECT_NE(
      dot.find(R"(n0 [label="#0 w \"weight\"\n[2, 3]  needs grad\nvalue 24 B, grad 24 B", shape=box, style=filled)"),
      std::string::npos)
      << dot;
  EXPECT_NE(dot.find(R"(n1 [label="#1 leaf\n[4, 3]\nvalue 48 B", shape=box];)"), std::string::npos) << dot;
  EXPECT_NE(dot.find(R"(#4 sum\n[1, 1]  needs grad\nvalue 4 B, grad 4 B\nbackward turn 1", shape=ellipse)"),
            std::string::npos)
      << dot;
}

TEST(TapeGraph, SummaryAddsUpByOp) {
  Step s;
  ad::tanh(s.h);  // a second tanh, after the backward: no gradient sized for it
  const ad::TapeSummary sum = ad::tape_summary(s.tape);
  EXPECT_EQ(sum.nodes, 6);
  std::size_t total = 0;
  for (const ad::OpSummary& o : sum.ops) {
    total += o.bytes.total();
    if (o.op == "tanh") {
      EXPECT_EQ(o.nodes, 2);
      EXPECT_EQ(o.bytes.value, 2 * 4 * 2 * sizeof(float));
    }
  }
  EXPECT_EQ(total, sum.bytes.total());
  for (std::size_t k = 1; k < sum.ops.size(); ++k)  // the most memory first
    EXPECT_GE(sum.ops[k - 1].bytes.total(), sum.ops[k].bytes.total()) << sum.ops[k].op;
  const std::string table = ad::format_summary(sum);
  EXPECT_NE(table.find("tanh"), std::string::npos);
  EXPECT_NE(table.find("all"), std::string::npos);
}

TEST(TapeGraph, BytesReadNaturally) {
  EXPECT_EQ(ad::format_bytes(512), "512 B");
  EXPECT_EQ(ad::format_bytes(1536), "1.5 KiB");
  EXPECT_EQ(ad::format_bytes(3 * 1024 * 1024), "3.0 MiB");
}

}  // namespace
