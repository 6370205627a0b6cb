#include "rapport/perception/fuzzy/engine.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <set>

#include "norms.hpp"

namespace rapport::fuzzy {

const char* to_string(TNorm n) noexcept { return n == TNorm::minimum ? "MIN" : "PROD"; }
const char* to_string(SNorm n) noexcept {
  switch (n) {
    case SNorm::maximum: return "MAX";
    case SNorm::probabilistic_sum: return "ASUM";
    case SNorm::bounded_sum: return "BSUM";
  }
  return "?";
}
const char* to_string(Defuzzifier d) noexcept {
  switch (d) {
    case Defuzzifier::centroid: return "COG";
    case Defuzzifier::bisector: return "COA";
    case Defuzzifier::mean_of_maximum: return "MM";
    case Defuzzifier::smallest_of_maximum: return "LM";
    case Defuzzifier::largest_of_maximum: return "RM";
    case Defuzzifier::weighted_average: return "COGS";
  }
  return "?";
}

namespace {

template <typename Terms>
int find_term(const Terms& terms, std::string_view name) {
  for (std::size_t i = 0; i < terms.size(); ++i)
    if (terms[i].name() == name) return static_cast<int>(i);
  return -1;
}

std::atomic<std::uint64_t> g_next_id{1};

Status check_range(double lo, double hi, const std::string& where) {
  if (std::isnan(lo) || std::isnan(hi) || !(lo < hi)) return Status::error(where + ": RANGE needs minimum < maximum");
  return Status::ok();
}

}  // namespace

int InputVariable::term_index(std::string_view term) const noexcept { return find_term(terms, term); }
int OutputVariable::term_index(std::string_view term) const noexcept { return find_term(terms, term); }

int Engine::input_index(std::string_view n) const noexcept {
  for (std::size_t i = 0; i < inputs_.size(); ++i)
    if (inputs_[i].name == n) return static_cast<int>(i);
  return -1;
}
int Engine::output_index(std::string_view n) const noexcept {
  for (std::size_t i = 0; i < outputs_.size(); ++i)
    if (outputs_[i].name == n) return static_cast<int>(i);
  return -1;
}

Result<Engine> Engine::create(std::string name, std::vector<InputVariable> inputs, std::vector<OutputVariable> outputs,
                              std::vector<RuleBlock> blocks, Integration integration) {
  Engine e;
  e.name_ = std::move(name);
  e.inputs_ = std::move(inputs);
  e.outputs_ = std::move(outputs);
  e.blocks_ = std::move(blocks);
  e.integration_ = integration;
  if (Status s = e.compile(); !s) return s;
  return e;
}

Status Engine::compile() {
  if (inputs_.empty()) return Status::error("engine has no input variables");
  if (outputs_.empty()) return Status::error("engine has no output variables");
  if (inputs_.size() > 65535 || outputs_.size() > 65535) return Status::error("too many variables");
  std::set<std::string> names;
  for (const auto& v : inputs_) {
    const std::string where = "input '" + v.name + "'";
    if (!names.insert(v.name).second) return Status::error(where + " declared twice");
    if (!(std::isinf(v.minimum) && std::isinf(v.maximum))) {
      if (Status s = check_range(v.minimum, v.maximum, where); !s) return s;
    }
    if (v.terms.empty()) return Status::error(where + " has no terms (missing FUZZIFY?)");
    for (std::size_t i = 0; i < v.terms.size(); ++i) {
      const Term& t = v.terms[i];
      if (find_term(v.terms, t.name()) != static_cast<int>(i))
        return Status::error(where + ": term '" + t.name() + "' defined twice");
      if (t.kind() == TermKind::singleton)
        return Status::error(where + ": term '" + t.name() + "': singletons are output levels for METHOD : COGS");
      if (Status s = check_term(t); !s) return Status::error(where + ": " + s.message());
    }
  }
  for (const auto& v : outputs_) {
    const std::string where = "output '" + v.name + "'";
    if (!names.insert(v.name).second) return Status::error(where + " declared twice");
    if (v.terms.empty()) return Status::error(where + " has no terms (missing DEFUZZIFY?)");
    const bool weighted = v.defuzzifier == Defuzzifier::weighted_average;
    if (!weighted) {
      if (Status s = check_range(v.minimum, v.maximum, where); !s) return s;
      if (!std::isfinite(v.minimum) || !std::isfinite(v.maximum))
        return Status::error(where + ": integral defuzzifiers need a finite RANGE");
      if (v.resolution < 1 || v.resolution > 1000000)
        return Status::error(where + ": resolution must be in [1, 1000000]");
      if (v.aggregation == SNorm::probabilistic_sum)
        return Status::error(where + ": ACCU : ASUM is not supported (use MAX or BSUM)");
    }
    for (std::size_t i = 0; i < v.terms.size(); ++i) {
      const Term& t = v.terms[i];
      if (find_term(v.terms, t.name()) != static_cast<int>(i))
        return Status::error(where + ": term '" + t.name() + "' defined twice");
      if (Status s = check_term(t); !s) return Status::error(where + ": " + s.message());
      if (weighted != (t.kind() == TermKind::singleton))
        return Status::error(where + ": term '" + t.name() + "': " +
                             (weighted ? "METHOD : COGS needs singleton terms (TERM t := value;)"
                                       : "singleton terms need METHOD : COGS"));
    }
  }
  if (blocks_.empty()) return Status::error("engine has no RULEBLOCK");

  // Memberships: one slot per input term.
  mu_offset_.clear();
  flat_terms_.clear();
  for (const auto& v : inputs_) {
    mu_offset_.push_back(static_cast<std::uint32_t>(flat_terms_.size()));
    flat_terms_.insert(flat_terms_.end(), v.terms.begin(), v.terms.end());
  }
  mu_count_ = flat_terms_.size();

  plans_.assign(outputs_.size(), OutputPlan{});
  std::vector<int> implication(outputs_.size(), -1);
  std::vector<std::uint32_t> conclusions_per_output(outputs_.size(), 0);
  ops_.clear();
  rules_.clear();
  conclusions_.clear();
  stack_depth_ = 1;
  for (const auto& b : blocks_) {
    const std::string where = "RULEBLOCK '" + b.name + "'";
    if (b.rules.empty()) return Status::error(where + " has no rules");
    for (const auto& r : b.rules) {
      const std::string rw = where + " rule " + r.label;
      if (r.antecedent.empty()) return Status::error(rw + " has no antecedent");
      if (r.consequent.empty()) return Status::error(rw + " has no consequent");
      if (!(r.weight >= 0.0 && r.weight <= 1.0)) return Status::error(rw + ": weight must be in [0, 1]");
      CompiledRule cr{};
      cr.op_begin = static_cast<std::uint32_t>(ops_.size());
      std::size_t depth = 0;
      for (const RuleOp& op : r.antecedent) {
        if (op.kind == RuleOp::Kind::is) {
          if (op.variable >= inputs_.size() || op.term >= inputs_[op.variable].terms.size())
            return Status::error(rw + ": proposition names an unknown input or term");
          ops_.push_back({op.kind, mu_offset_[op.variable] + op.term, op.negated ? 1.0 : 0.0, op.negated ? -1.0 : 1.0});
          stack_depth_ = std::max(stack_depth_, ++depth);
        } else {
          if (depth < 2) return Status::error(rw + ": malformed antecedent");
          --depth;
          ops_.push_back({op.kind, 0, 0.0, 1.0});
        }
      }
      if (depth != 1) return Status::error(rw + ": malformed antecedent");
      bool any_and = false, any_or = false;
      for (std::size_t k = cr.op_begin; k < ops_.size(); ++k)
        any_and |= ops_[k].kind == RuleOp::Kind::and_, any_or |= ops_[k].kind == RuleOp::Kind::or_;
      cr.form = Form::postfix;
      if (!(any_and && any_or)) {
        // Associative fold: keep just the propositions, in order.
        cr.form = any_or ? Form::disjunction : Form::conjunction_min;  // refined below
        auto first = ops_.begin() + cr.op_begin;
        ops_.erase(std::remove_if(first, ops_.end(), [](const CompiledOp& o) { return o.kind != RuleOp::Kind::is; }),
                   ops_.end());
      }
      cr.op_end = static_cast<std::uint32_t>(ops_.size());
      if (cr.form == Form::conjunction_min)
        cr.form = b.conjunction == TNorm::minimum ? Form::conjunction_min : Form::conjunction_prod;
      if (cr.form != Form::postfix && cr.op_end - cr.op_begin == 1) cr.form = Form::single;
      cr.first = ops_[cr.op_begin];
      cr.concl_begin = static_cast<std::uint32_t>(conclusions_.size());
      for (const Conclusion& c : r.consequent) {
        if (c.variable >= outputs_.size() || c.term >= outputs_[c.variable].terms.size())
          return Status::error(rw + ": conclusion names an unknown output or term");
        const int imp = static_cast<int>(b.implication);
        if (implication[c.variable] >= 0 && implication[c.variable] != imp)
          return Status::error(rw + ": rule blocks concluding on '" + outputs_[c.variable].name +
                               "' use different ACT operators");
        implication[c.variable] = imp;
        ++conclusions_per_output[c.variable];
        conclusions_.push_back(c);
      }
      cr.concl_end = static_cast<std::uint32_t>(conclusions_.size());
      cr.weight = r.weight;
      cr.conjunction = b.conjunction;
      cr.disjunction = b.disjunction;
      rules_.push_back(cr);
    }
  }
  degree_count_ = 0;
  act_count_total_ = 0;
  for (std::size_t o = 0; o < outputs_.size(); ++o) {
    if (conclusions_per_output[o] == 0)
      return Status::error("output '" + outputs_[o].name + "' is the conclusion of no rule");
    OutputPlan& p = plans_[o];
    p.implication = static_cast<TNorm>(implication[o]);
    p.weighted = outputs_[o].defuzzifier == Defuzzifier::weighted_average;
    p.merge = outputs_[o].aggregation == SNorm::maximum && outputs_[o].defuzzifier != Defuzzifier::weighted_average;
    p.degree_offset = static_cast<std::uint32_t>(degree_count_);
    degree_count_ += outputs_[o].terms.size();
    p.act_offset = static_cast<std::uint32_t>(act_count_total_);
    p.act_capacity = conclusions_per_output[o];
    act_count_total_ += p.act_capacity;
  }
  any_merge_ = false;
  for (const OutputPlan& p : plans_) any_merge_ = any_merge_ || p.merge;
  single_rules_.clear();
  plain_rules_.clear();
  other_rules_.clear();
  merge_groups_.clear();
  merge_rules_.clear();
  std::map<std::uint32_t, std::pair<std::uint32_t, std::vector<std::uint32_t>>> merge_of;  // slot -> output, rules
  list_sinks_.clear();
  std::vector<std::vector<WeightedSink>> weighted_of(outputs_.size());
  for (std::uint32_t r = 0; r < rules_.size(); ++r) {
    const CompiledRule& cr = rules_[r];
    // 1 * (0 + mu) is mu exactly: a plain rule's strength is a membership.
    const bool plain = cr.form == Form::single && cr.first.offset == 0.0 && cr.first.scale == 1.0 && cr.weight == 1.0;
    bool stored = false;  // by a COGS conclusion, which reads the membership anyway
    for (std::uint32_t k = cr.concl_begin; k < cr.concl_end; ++k) {
      const Conclusion& c = conclusions_[k];
      const OutputPlan& p = plans_[c.variable];
      if (p.weighted)
        weighted_of[c.variable].push_back({r, plain ? cr.first.mu : kNoMu, outputs_[c.variable].terms[c.term].value()}),
            stored = stored || plain;
      else if (p.merge)
        merge_of[p.degree_offset + c.term].first = c.variable, merge_of[p.degree_offset + c.term].second.push_back(r);
      else list_sinks_.push_back({r, p.act_offset, c.variable, c.term});
    }
    if (cr.form != Form::single) other_rules_.push_back(r);
    else if (plain && !stored) plain_rules_.push_back({r, cr.first.mu});
    else if (!plain) single_rules_.push_back({r, cr.first.mu, cr.first.offset, cr.first.scale, cr.weight});
  }
  for (const auto& [slot, of] : merge_of) {
    const auto begin = static_cast<std::uint32_t>(merge_rules_.size());
    merge_rules_.insert(merge_rules_.end(), of.second.begin(), of.second.end());
    merge_groups_.push_back({slot, of.first, begin, static_cast<std::uint32_t>(merge_rules_.size())});
  }
  weighted_sinks_.clear();
  weighted_outputs_.clear();
  integral_outputs_.clear();
  for (std::uint32_t o = 0; o < outputs_.size(); ++o) {
    if (!plans_[o].weighted) {
      integral_outputs_.push_back(o);
      continue;
    }
    const auto begin = static_cast<std::uint32_t>(weighted_sinks_.size());
    weighted_sinks_.insert(weighted_sinks_.end(), weighted_of[o].begin(), weighted_of[o].end());
    weighted_outputs_.push_back({o, begin, static_cast<std::uint32_t>(weighted_sinks_.size()),
                                 outputs_[o].default_value});
  }
  sparse_firing_ = rules_.size() > kSparseRules;
  inline_sinks_.clear();
  if (sparse_firing_) {
    plain_rules_.clear();
    single_rules_.clear();
    other_rules_.clear();
    for (std::uint32_t r = 0; r < rules_.size(); ++r) other_rules_.push_back(r);
    for (WeightedSink& k : weighted_sinks_) k.mu = kNoMu;
    for (const Conclusion& c : conclusions_) {
      const OutputPlan& p = plans_[c.variable];
      inline_sinks_.push_back({c.variable, p.merge ? p.degree_offset + c.term : p.act_offset, c.term,
                               static_cast<std::uint8_t>(p.weighted ? 0
                                                         : p.merge  ? 1
                                                                    : 2)});
    }
  }
  compound_ = !single_rules_.empty() || !other_rules_.empty();
  input_count_ = inputs_.size();
  output_count_ = outputs_.size();
  build_input_tables();
  build_output_tables();
  id_ = g_next_id.fetch_add(1, std::memory_order_relaxed);
  return Status::ok();
}

void Engine::build_input_tables() {
  input_plans_.assign(inputs_.size(), InputPlan{});
  breakpoints_.clear();
  coefs_.clear();
  for (std::size_t i = 0; i < inputs_.size(); ++i) {
    const InputVariable& v = inputs_[i];
    InputPlan& p = input_plans_[i];
    p.minimum = v.minimum;
    p.maximum = v.maximum;
    p.mu_begin = mu_offset_[i];
    p.term_count = static_cast<std::uint32_t>(v.terms.size());
    std::vector<double> bp;
    std::vector<std::vector<Knot>> outlines;
    bool pl = true;
    for (const Term& t : v.terms) {
      pl = pl && t.is_piecewise_linear();
      if (!pl) break;
      outlines.push_back(t.outline());
      for (const Knot& k : outlines.back()) bp.push_back(k.x);
    }
    if (!pl) continue;
    std::sort(bp.begin(), bp.end());
    bp.erase(std::unique(bp.begin(), bp.end()), bp.end());
    p.segmented = true;
    p.bp_offset = static_cast<std::uint32_t>(breakpoints_.size());
    p.bp_count = static_cast<std::uint32_t>(bp.size());
    p.coef_offset = static_cast<std::uint32_t>(coefs_.size());
    breakpoints_.insert(breakpoints_.end(), bp.begin(), bp.end());
    // Segment 0 is x < bp[0]; segment s >= 1 is [bp[s-1], bp[s]).
    for (std::size_t seg = 0; seg <= bp.size(); ++seg) {
      for (const auto& k : outlines) {
        double y0 = 0.0, slope = 0.0;
        if (seg == 0) {
          y0 = k.front().y;
        } else {
          const double x0 = bp[seg - 1];
          std::size_t j = 0;  // last knot with x <= x0
          while (j + 1 < k.size() && k[j + 1].x <= x0) ++j;
          if (k[j].x > x0 || j + 1 == k.size()) {
            y0 = k[j].x > x0 ? k.front().y : k.back().y;
          } else {
            slope = (k[j + 1].y - k[j].y) / (k[j + 1].x - k[j].x);
            y0 = k[j].y + slope * (x0 - k[j].x);
          }
        }
        coefs_.push_back(y0);
        coefs_.push_back(slope);
      }
    }
    // Then row bp_count + 1 + k: exactly on knot k, {membership, 0}.
    for (double x : bp)
      for (const Term& t : v.terms) coefs_.push_back(t.membership(x)), coefs_.push_back(0.0);
  }
}

void Engine::build_output_tables() {
  sample_x_.clear();
  samples_.clear();
  knots_.clear();
  max_resolution_ = max_points_ = max_pieces_ = max_sub_ = max_contrib_ = 0;
  for (std::size_t o = 0; o < outputs_.size(); ++o) {
    const OutputVariable& v = outputs_[o];
    OutputPlan& p = plans_[o];
    const std::size_t contributions = p.merge ? v.terms.size() : p.act_capacity;
    max_contrib_ = std::max(max_contrib_, contributions);
    if (v.defuzzifier == Defuzzifier::weighted_average) continue;
    const int n = v.resolution;
    max_resolution_ = std::max<std::size_t>(max_resolution_, static_cast<std::size_t>(n));
    const double dx = (v.maximum - v.minimum) / n;
    p.sample_offset = static_cast<std::uint32_t>(sample_x_.size());
    p.table_offset = static_cast<std::uint32_t>(samples_.size());
    for (int i = 0; i < n; ++i) sample_x_.push_back(v.minimum + (i + 0.5) * dx);  // fuzzylite's x
    p.support_first.assign(v.terms.size(), 1);
    p.support_last.assign(v.terms.size(), 0);
    p.knot_begin.clear();
    p.knot_end.clear();
    std::size_t points = 2;
    std::vector<std::size_t> knots_of(v.terms.size());
    for (std::size_t t = 0; t < v.terms.size(); ++t) {
      bool any = false;
      for (int i = 0; i < n; ++i) {
        const double y = v.terms[t].membership(sample_x_[p.sample_offset + static_cast<std::size_t>(i)]);
        samples_.push_back(y);
        if (y != 0.0) {
          if (!any) p.support_first[t] = static_cast<std::uint32_t>(i);
          p.support_last[t] = static_cast<std::uint32_t>(i);
          any = true;
        }
      }
      const std::vector<Knot> k = v.terms[t].outline();
      p.knot_begin.push_back(static_cast<std::uint32_t>(knots_.size()));
      knots_.insert(knots_.end(), k.begin(), k.end());
      p.knot_end.push_back(static_cast<std::uint32_t>(knots_.size()));
      knots_of[t] = k.size();
    }
    // Exact mode bounds: every knot plus one clip crossing per segment, per
    // contribution; then per elementary interval the pairwise crossings.
    if (p.merge) {
      for (std::size_t t = 0; t < v.terms.size(); ++t) points += 2 * knots_of[t];
    } else {
      for (const Conclusion& c : conclusions_)
        if (c.variable == o) points += 2 * knots_of[c.term];
    }
    const std::size_t sub = 3 + (v.aggregation == SNorm::maximum ? contributions * (contributions - 1) / 2 : 1);
    p.max_points = static_cast<std::uint32_t>(points);
    p.max_sub = static_cast<std::uint32_t>(sub);
    p.max_pieces = static_cast<std::uint32_t>((points - 1) * (sub - 1));
    max_points_ = std::max<std::size_t>(max_points_, points);
    max_sub_ = std::max<std::size_t>(max_sub_, sub);
    max_pieces_ = std::max<std::size_t>(max_pieces_, p.max_pieces);
  }
}

Status Engine::set_resolution(int resolution) {
  if (resolution < 1 || resolution > 1000000) return Status::error("resolution must be in [1, 1000000]");
  for (auto& v : outputs_) v.resolution = resolution;
  build_input_tables();
  build_output_tables();
  id_ = g_next_id.fetch_add(1, std::memory_order_relaxed);
  return Status::ok();
}

Workspace Engine::make_workspace() const {
  Workspace ws;
  ws.engine_id_ = id_;
  ws.mu_.assign(mu_count_, 0.0);
  ws.stack_.assign(stack_depth_, 0.0);
  ws.strength_.assign(rules_.size(), 0.0);
  ws.degree_.assign(degree_count_, 0.0);
  ws.act_degree_.assign(act_count_total_, 0.0);
  ws.act_term_.assign(act_count_total_, 0);
  ws.act_count_.assign(outputs_.size(), 0);
  ws.y_.assign(max_resolution_, 0.0);
  ws.points_.assign(max_points_, 0.0);
  ws.pieces_.assign(4 * max_pieces_, 0.0);
  ws.line_.assign(2 * max_contrib_ + 2, 0.0);
  ws.sub_.assign(max_sub_, 0.0);
  ws.contrib_term_.assign(max_contrib_, 0);
  ws.contrib_degree_.assign(max_contrib_, 0.0);
  ws.cursor_.assign(2 * max_contrib_, 0);
  return ws;
}

std::vector<std::pair<int, double>> Engine::activations(const Workspace& ws, std::size_t o) const {
  std::vector<std::pair<int, double>> a;
  if (o >= plans_.size() || ws.engine_id_ != id_) return a;
  const OutputPlan& p = plans_[o];
  if (p.weighted) {
    // COGS sums in the rule loop keep no list: the fired rules' strengths are it.
    for (std::size_t r = 0; r < rules_.size(); ++r) {
      const double s = ws.strength_[r];
      if (!(s >= kFiringThreshold)) continue;
      for (std::uint32_t c = rules_[r].concl_begin; c < rules_[r].concl_end; ++c)
        if (conclusions_[c].variable == o) a.emplace_back(conclusions_[c].term, s);
    }
  } else if (p.merge) {
    for (std::size_t t = 0; t < outputs_[o].terms.size(); ++t)
      if (ws.degree_[p.degree_offset + t] > 0.0) a.emplace_back(static_cast<int>(t), ws.degree_[p.degree_offset + t]);
  } else {
    for (std::uint32_t k = 0; k < ws.act_count_[o]; ++k)
      a.emplace_back(ws.act_term_[p.act_offset + k], ws.act_degree_[p.act_offset + k]);
  }
  return a;
}

}  // namespace rapport::fuzzy
