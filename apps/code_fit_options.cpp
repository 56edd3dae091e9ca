#include "apps/commands.hpp"

namespace app {

void add_code_fit_options(CLI::App& cmd, wae::CodeFitOptions& fit, long& starts, const std::string& starts_help) {
  cmd.add_option("--starts", starts, starts_help)->check(CLI::Range(1L, 1024L))->capture_default_str();
  cmd.add_option("--iterations", fit.iterations, "Adam steps on the codes")->check(at_least(0))->capture_default_str();
  cmd.add_option("--lr", fit.lr, "Adam's learning rate on the codes")->check(more_than(0))->capture_default_str();
  cmd.add_option("--prior-weight", fit.prior_weight, "weight of the prior term 1/2 |z|^2 (0: none)")
      ->check(at_least(0))
      ->capture_default_str();
}

}  // namespace app
