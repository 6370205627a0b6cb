// Engine::evaluate(): fuzzify, rule strengths, conclusions, defuzzify (the
// integral defuzzifiers are in defuzzify.cpp). Results are formed with the
// same operations in the same order as a straightforward rule-by-rule pass,
// so they are bit-identical to it; only the data layout and the absence of
// data-dependent branches are tuned.
#include <algorithm>
#include <bit>
#include <cmath>

#include "norms.hpp"
#include "rapport/perception/fuzzy/engine.hpp"

namespace rapport::fuzzy {

// The hot path is evaluate() itself, kept to what the small Takagi-Sugeno
// systems (one input, a handful of one-proposition rules, COGS outputs) need;
// everything else is out of line so it costs them neither registers nor code.

void Engine::fuzzify_terms(const InputPlan& ip, double x, double* m) const noexcept {
  const Term* terms = flat_terms_.data() + ip.mu_begin;
  for (std::uint32_t t = 0; t < ip.term_count; ++t) m[t] = terms[t].membership(x);
}

void Engine::clear_integral(Workspace& ws) const noexcept {
  if (any_merge_) std::fill(ws.degree_.begin(), ws.degree_.end(), 0.0);
  for (const std::uint32_t o : integral_outputs_) ws.act_count_[o] = 0;
}

void Engine::compound_strengths(const double* mu, Workspace& ws) const noexcept {
  double* const strength = ws.strength_.data();
  double* const stack = ws.stack_.data();
  double* const degree = ws.degree_.data();
  std::uint32_t* const act_count = ws.act_count_.data();
  std::uint16_t* const act_term = ws.act_term_.data();
  double* const act_degree = ws.act_degree_.data();
  const CompiledOp* const ops = ops_.data();
  auto value = [mu](const CompiledOp& op) { return op.offset + op.scale * mu[op.mu]; };
  for (const SingleRule& sr : single_rules_) strength[sr.rule] = sr.weight * (sr.offset + sr.scale * mu[sr.mu]);
  for (const std::uint32_t r : other_rules_) {
    const CompiledRule& cr = rules_[r];
    double a = value(cr.first);
    switch (cr.form) {
      case Form::single: break;
      case Form::conjunction_min:
        for (std::uint32_t k = cr.op_begin + 1; k < cr.op_end; ++k) a = std::min(a, value(ops[k]));
        break;
      case Form::conjunction_prod:
        for (std::uint32_t k = cr.op_begin + 1; k < cr.op_end; ++k) a *= value(ops[k]);
        break;
      case Form::disjunction:
        for (std::uint32_t k = cr.op_begin + 1; k < cr.op_end; ++k) a = detail::snorm(cr.disjunction, a, value(ops[k]));
        break;
      case Form::postfix: {
        double* sp = stack;
        for (std::uint32_t k = cr.op_begin; k < cr.op_end; ++k) {
          const CompiledOp& op = ops[k];
          if (op.kind == RuleOp::Kind::is) {
            *sp++ = value(op);
          } else {
            const double b = *--sp;
            sp[-1] = op.kind == RuleOp::Kind::and_ ? detail::tnorm(cr.conjunction, sp[-1], b)
                                                   : detail::snorm(cr.disjunction, sp[-1], b);
          }
        }
        a = stack[0];
        break;
      }
    }
    const double s = cr.weight * a;
    strength[r] = s;
    if (!sparse_firing_ || !(s >= kFiringThreshold)) continue;
    for (std::uint32_t c = cr.concl_begin; c < cr.concl_end; ++c) {
      const InlineSink& k = inline_sinks_[c];
      if (k.kind == 1) {
        degree[k.slot] = std::max(degree[k.slot], s);
        ++act_count[k.output];
      } else if (k.kind == 2) {
        const std::uint32_t n = act_count[k.output]++;
        act_term[k.slot + n] = k.term;
        act_degree[k.slot + n] = s;
      }
    }
  }
}

// s if it fires, else +0 (also for NaN), by a mask: GCC makes the ternary a
// branch, mispredicted on random inputs.
static inline double fired_or_zero(double s) noexcept {
  const std::uint64_t mask = std::uint64_t{0} - static_cast<std::uint64_t>(s >= kFiringThreshold);
  return std::bit_cast<double>(std::bit_cast<std::uint64_t>(s) & mask);
}

// Whether a rule fires is data-dependent (a coin flip on random inputs), so
// the conclusions select rather than branch: an unfired rule adds 0 to the
// COGS sums and max(d, 0) = d to a degree, which leaves them exactly as
// skipping it would; a list entry is written but not counted. NaN strengths
// (never >= the threshold) count as unfired.
void Engine::conclude_integral(std::span<double> out, Workspace& ws) const noexcept {
  std::uint32_t* const act_count = ws.act_count_.data();
  if (sparse_firing_) {  // concluded in compound_strengths()
    for (const std::uint32_t o : integral_outputs_)
      out[o] = act_count[o] == 0 ? outputs_[o].default_value : defuzzify(o, ws);
    return;
  }
  // Only what these outputs use is cleared: per-term degrees (max
  // aggregation) and the activation counts.
  clear_integral(ws);
  const double* const strength = ws.strength_.data();
  double* const degree = ws.degree_.data();
  const std::uint32_t* const merge_rules = merge_rules_.data();
  for (const MergeGroup& g : merge_groups_) {
    // Two partial maxima halve the maxsd latency chain; max is exact in any order.
    double d0 = 0.0, d1 = 0.0;
    std::uint32_t fired = 0, j = g.rule_begin;
    for (; j + 1 < g.rule_end; j += 2) {
      const double s0 = strength[merge_rules[j]], s1 = strength[merge_rules[j + 1]];
      d0 = std::max(d0, fired_or_zero(s0)), d1 = std::max(d1, fired_or_zero(s1));
      fired += (s0 >= kFiringThreshold ? 1u : 0u) + (s1 >= kFiringThreshold ? 1u : 0u);
    }
    if (j < g.rule_end) {
      const double s0 = strength[merge_rules[j]];
      d0 = std::max(d0, fired_or_zero(s0));
      fired += s0 >= kFiringThreshold ? 1u : 0u;
    }
    degree[g.slot] = std::max(d0, d1);
    act_count[g.output] += fired;
  }
  for (const ListSink& k : list_sinks_) {
    const double s = strength[k.rule];
    std::uint32_t& count = act_count[k.output];
    ws.act_term_[k.slot + count] = k.term;
    ws.act_degree_[k.slot + count] = s;
    count += s >= kFiringThreshold ? 1u : 0u;
  }
  for (const std::uint32_t o : integral_outputs_)
    out[o] = act_count[o] == 0 ? outputs_[o].default_value : defuzzify(o, ws);
}

EvalStatus Engine::reject_nan(std::span<double> out, Workspace& ws) noexcept {
  std::fill(out.begin(), out.end(), kNaN);
  ++ws.rejected;
  ws.last_clamped = false;
  return EvalStatus::rejected_nan;
}

EvalStatus Engine::evaluate(std::span<const double> in, std::span<double> out, Workspace& ws) const noexcept {
  if (in.size() != input_count_ || out.size() != output_count_ || ws.engine_id_ != id_)
    return EvalStatus::bad_arguments;
  ++ws.evaluations;
  double* const mu = ws.mu_.data();
  std::uint32_t clamped = 0;
  const InputPlan* const plans = input_plans_.data();
  for (std::size_t i = 0; i < input_count_; ++i) {
    const InputPlan& ip = plans[i];
    double x = in[i];
    // One test for both NaN and out of range on the common in-range path.
    if (!(x >= ip.minimum && x <= ip.maximum)) [[unlikely]] {
      if (std::isnan(x)) return reject_nan(out, ws);
      x = x < ip.minimum ? ip.minimum : ip.maximum;
      ++clamped;
    }
    double* const m = mu + ip.mu_begin;
    if (!ip.segmented) [[unlikely]] {
      fuzzify_terms(ip, x, m);
      continue;
    }
    const std::uint32_t n = ip.term_count;
    const double* const bp = breakpoints_.data() + ip.bp_offset;
    // Sorted breakpoints: the segment is the count of those <= x, counted
    // without branches (no mispredicts on random inputs).
    std::uint32_t seg = 0;
    for (std::uint32_t k = 0; k < ip.bp_count; ++k) seg += bp[k] <= x ? 1u : 0u;
    // Exactly on a knot (a fifth of the test inputs, so not rare enough to
    // branch on) the row is {membership, 0}: value + 0 * dx is the value.
    // Below the first breakpoint x < bp[0]: never "on" it, and dx clamps to
    // 0 (the row is flat), so no case needs a branch.
    const double left = bp[seg == 0 ? 0 : seg - 1];
    const std::uint32_t row = seg + (left == x ? ip.bp_count : 0u);
    const double dx = std::max(0.0, x - left);
    const double* c = coefs_.data() + ip.coef_offset + 2 * static_cast<std::size_t>(row) * n;
    for (std::uint32_t t = 0; t < n; ++t) m[t] = c[2 * t] + c[2 * t + 1] * dx;
  }
  ws.clamped_inputs += clamped;
  ws.last_clamped = clamped != 0;

  double* const strength = ws.strength_.data();
  const PlainRule* const plain = plain_rules_.data();
  for (std::size_t r = 0, n = plain_rules_.size(); r < n; ++r) strength[plain[r].rule] = mu[plain[r].mu];
  if (sparse_firing_) clear_integral(ws);
  if (compound_) compound_strengths(mu, ws);

  const WeightedSink* const sinks = weighted_sinks_.data();
  for (const WeightedOutput& wo : weighted_outputs_) {
    double sum = 0.0, weights = 0.0;  // in rule order, as a pass over the activations
    for (std::uint32_t j = wo.sink_begin; j < wo.sink_end; ++j) {
      const WeightedSink& k = sinks[j];
      double s;
      if (k.mu != kNoMu)  // a fixed pattern per engine: predicted
        s = mu[k.mu], strength[k.rule] = s;
      else s = strength[k.rule];
      const double sf = fired_or_zero(s);
      sum += sf * k.z;
      weights += sf;
    }
    // Every fired rule adds >= kFiringThreshold, so zero weight is "none fired".
    out[wo.output] = weights > 0.0 ? sum / weights : wo.default_value;
  }
  if (!integral_outputs_.empty()) conclude_integral(out, ws);
  return clamped ? EvalStatus::clamped : EvalStatus::ok;
}

}  // namespace rapport::fuzzy
