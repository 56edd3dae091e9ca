#pragma once
// The tables `motion-wae evaluate` prints, for any front end (to_json gives the same as JSON): an
// Evaluation's reconstruction by action, in the loss's units and in joint positions, beside every
// baseline, then the realism of the generated sets; an ActionEvaluation's ACTOR measures.

#include <cstdio>
#include <string>

#include "wae/evaluation/action_evaluation.hpp"
#include "wae/evaluation/evaluation.hpp"

namespace wae {

// o: the options e was computed with; test_subjects names the held-out part ("S5"); dims and frames
// the model's D and T.
void print_evaluation(std::FILE* out, const Evaluation& e, const EvaluationOptions& o, const std::string& test_subjects,
                      long dims, long frames);

// recognizer: the file the recognizer was read from.
void print_action_evaluation(std::FILE* out, const ActionEvaluation& e, const ActionEvaluationOptions& o,
                             const std::string& recognizer, const std::string& test_subjects);

}  // namespace wae
