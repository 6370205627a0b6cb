// Why an engine answered what it did: every rule's activation and every
// output's aggregated set, for one input vector. Allocates; not the hot path.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "rapport/perception/fuzzy/engine.hpp"

namespace rapport::fuzzy {

struct RuleExplanation {
  std::size_t block = 0;
  std::string label;
  std::string text;
  double strength = 0.0;  // weight x antecedent
  bool fired = false;     // strength >= kFiringThreshold
};

struct OutputExplanation {
  std::string name;
  double value = kNaN;
  bool used_default = false;                                // no rule concluded on it
  std::vector<std::pair<std::string, double>> activations;  // term, degree
  // The aggregated fuzzy set sampled at the output's resolution (x_i, mu_i);
  // for COGS outputs the fired singletons (z, summed weight).
  std::vector<Knot> aggregated;
};

struct Explanation {
  EvalStatus status = EvalStatus::ok;
  std::vector<double> inputs;  // after clamping
  std::vector<RuleExplanation> rules;
  std::vector<OutputExplanation> outputs;
};

Result<Explanation> explain(const Engine& engine, std::span<const double> inputs);

}  // namespace rapport::fuzzy
