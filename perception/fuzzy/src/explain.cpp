#include "rapport/perception/fuzzy/explain.hpp"

#include <algorithm>

#include "norms.hpp"

namespace rapport::fuzzy {

Result<Explanation> explain(const Engine& engine, std::span<const double> inputs) {
  if (inputs.size() != engine.inputs().size())
    return Result<Explanation>::error("expected " + std::to_string(engine.inputs().size()) + " inputs, got " +
                                      std::to_string(inputs.size()));
  Workspace ws = engine.make_workspace();
  std::vector<double> out(engine.outputs().size());
  Explanation ex;
  ex.status = engine.evaluate(inputs, out, ws);
  if (ex.status == EvalStatus::rejected_nan) return Result<Explanation>::error("an input is NaN");
  for (std::size_t i = 0; i < inputs.size(); ++i)
    ex.inputs.push_back(std::clamp(inputs[i], engine.inputs()[i].minimum, engine.inputs()[i].maximum));
  std::size_t r = 0;
  for (std::size_t b = 0; b < engine.rule_blocks().size(); ++b) {
    for (const Rule& rule : engine.rule_blocks()[b].rules) {
      const double s = ws.rule_strengths()[r++];
      ex.rules.push_back({b, rule.label, rule.text, s, s >= kFiringThreshold});
    }
  }
  // The implication each output's rules use.
  std::vector<TNorm> implication(engine.outputs().size(), TNorm::minimum);
  for (const RuleBlock& b : engine.rule_blocks())
    for (const Rule& rule : b.rules)
      for (const Conclusion& c : rule.consequent) implication[c.variable] = b.implication;
  for (std::size_t o = 0; o < engine.outputs().size(); ++o) {
    const OutputVariable& v = engine.outputs()[o];
    OutputExplanation oe;
    oe.name = v.name;
    oe.value = out[o];
    const auto acts = engine.activations(ws, o);
    oe.used_default = acts.empty();
    for (const auto& [t, d] : acts) oe.activations.emplace_back(v.terms[static_cast<std::size_t>(t)].name(), d);
    if (v.defuzzifier == Defuzzifier::weighted_average) {
      for (const auto& [t, d] : acts) {
        const double z = v.terms[static_cast<std::size_t>(t)].value();
        auto it = std::find_if(oe.aggregated.begin(), oe.aggregated.end(), [&](const Knot& k) { return k.x == z; });
        if (it == oe.aggregated.end()) oe.aggregated.push_back({z, d});
        else it->y += d;
      }
    } else {
      const double dx = (v.maximum - v.minimum) / v.resolution;
      for (int i = 0; i < v.resolution; ++i) {
        const double x = v.minimum + (i + 0.5) * dx;
        double y = 0.0;
        for (const auto& [t, d] : acts)
          y = detail::snorm(v.aggregation, y,
                            detail::tnorm(implication[o], v.terms[static_cast<std::size_t>(t)].membership(x), d));
        oe.aggregated.push_back({x, y});
      }
    }
    ex.outputs.push_back(std::move(oe));
  }
  return ex;
}

}  // namespace rapport::fuzzy
