// The verification suite: runs every registered op case, asserts the tape agrees with forward
// mode, and prints the evidence: per op, the worst relative error seen by each witness.

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "tests/autodiff/op_cases.hpp"

namespace ad_test {
namespace {

struct Evidence {
  int cases = 0;
  double jet = 0, jacobian = 0, fd = 0;
};

std::map<std::string, Evidence>& evidence() {
  static std::map<std::string, Evidence> e;
  return e;
}

class OpCheck : public testing::TestWithParam<size_t> {};

TEST_P(OpCheck, TapeAgreesWithJets) {
  const OpCase& c = op_cases()[GetParam()];
  const ad::GradcheckReport r = c.check({});
  EXPECT_TRUE(r.ops.count(c.op)) << "the case for '" << c.op << "' (" << c.variant << ") never records that op";
  EXPECT_TRUE(r.ok()) << "op '" << c.op << "' (" << c.variant << "):\n" << r.summary();
  for (const ad::InputCheck& in : r.inputs) EXPECT_GE(in.jacobian_error, 0) << "full Jacobian not built";
  Evidence& e = evidence()[c.op];
  e.cases += 1;
  e.jet = std::max(e.jet, r.worst_jet());
  e.jacobian = std::max(e.jacobian, r.worst_jacobian());
  e.fd = std::max(e.fd, r.worst_fd());
}

std::string case_name(const testing::TestParamInfo<size_t>& info) {
  const OpCase& c = op_cases()[info.param];
  std::string name = c.op + "_" + std::to_string(info.param);
  return name;
}

INSTANTIATE_TEST_SUITE_P(Ops, OpCheck, testing::Range<size_t>(0, op_cases().size()), case_name);

// The ops that the sources record: every `record("name"` (or `unary("name"`, which records) in
// every library folder and the program: an op written anywhere but the tour's own example needs
// its check.
std::set<std::string> ops_in_sources() {
  namespace fs = std::filesystem;
  std::set<std::string> ops;
  std::vector<fs::path> files;
  for (const char* dir : {"autodiff", "nn", "wae", "apps"}) {
    const fs::path root = fs::path(MWAE_SOURCE_DIR) / dir;
    if (!fs::exists(root)) continue;
    for (const auto& entry : fs::recursive_directory_iterator(root))
      if (entry.path().extension() == ".hpp" || entry.path().extension() == ".cpp") files.push_back(entry.path());
  }
  for (const fs::path& file : files) {
    std::ifstream in(file);
    if (!in) ADD_FAILURE() << "cannot read " << file;
    std::stringstream text;
    text << in.rdbuf();
    const std::string s = text.str();
    for (const char* call : {"record(", "unary("}) {
      for (std::size_t at = s.find(call); at != std::string::npos; at = s.find(call, at + 1)) {
        std::size_t begin = at + std::strlen(call);
        while (begin < s.size() && std::isspace(static_cast<unsigned char>(s[begin]))) ++begin;
        if (begin >= s.size() || s[begin] != '"') continue;  // a declaration, or a name held in a variable
        const std::size_t end = s.find('"', begin + 1);
        if (end != std::string::npos) ops.insert(s.substr(begin + 1, end - begin - 1));
      }
    }
  }
  return ops;
}

TEST(OpCoverage, EveryOpInTheSourcesHasAJetCheck) {
  const std::set<std::string> sources = ops_in_sources();
  ASSERT_GE(sources.size(), 27u) << "the source scan found almost no ops: is MWAE_SOURCE_DIR right?";
  std::set<std::string> checked;
  for (const OpCase& c : op_cases()) checked.insert(c.op);
  for (const std::string& op : sources) EXPECT_TRUE(checked.count(op)) << "op '" << op << "' has no Jet check";
  for (const std::string& op : checked)
    EXPECT_TRUE(sources.count(op)) << "a check names '" << op << "', which no source records";
}

// docs/autodiff.md's table of the ops ("| op | forward | …", under "## The ops") has a row for every
// op the sources record, and none for an op they do not (step 4 of "Adding an op").
TEST(OpCoverage, EveryOpHasARowInTheDocsTable) {
  std::ifstream in(std::string(MWAE_SOURCE_DIR) + "/docs/autodiff.md");
  ASSERT_TRUE(in) << "cannot read docs/autodiff.md";
  std::set<std::string> rows;
  bool in_table = false;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("## ", 0) == 0) in_table = line == "## The ops";
    if (!in_table || line.rfind("| ", 0) != 0 || line.rfind("| op |", 0) == 0) continue;
    const std::size_t end = line.find(" |", 2);
    if (end != std::string::npos) rows.insert(line.substr(2, end - 2));
  }
  const std::set<std::string> sources = ops_in_sources();
  for (const std::string& op : sources)
    EXPECT_TRUE(rows.count(op)) << "op '" << op << "' has no row in docs/autodiff.md";
  for (const std::string& op : rows)
    EXPECT_TRUE(sources.count(op)) << "docs/autodiff.md has a row of '" << op << "', which no source records";
}

// Prints the evidence table after the run: one line per op.
class EvidenceTable : public testing::Environment {
 public:
  void TearDown() override {
    if (evidence().empty()) return;
    std::printf("\nverification evidence (worst relative error over each op's cases; tolerances 1e-10, fd 1e-5)\n");
    std::printf("%-18s %6s %12s %12s %12s\n", "op", "cases", "jet", "jacobian", "finite-diff");
    for (const auto& [op, e] : evidence())
      std::printf("%-18s %6d %12.2e %12.2e %12.2e\n", op.c_str(), e.cases, e.jet, e.jacobian, e.fd);
  }
};
const auto* const kTable = testing::AddGlobalTestEnvironment(new EvidenceTable);

}  // namespace
}  // namespace ad_test
