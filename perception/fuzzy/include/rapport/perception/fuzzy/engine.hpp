// Mamdani / weighted-average fuzzy inference engine, named like fuzzylite.
//
// Hot path: build (or load from FCL) an Engine once, give each thread its own
// Workspace (make_workspace()), then call the const, noexcept evaluate():
// it allocates nothing, takes no lock and does no I/O.
#pragma once

#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "rapport/hal/status.hpp"
#include "rapport/perception/fuzzy/term.hpp"

namespace rapport::fuzzy {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
inline constexpr double kInf = std::numeric_limits<double>::infinity();
// A rule whose activation (weight x antecedent) is below this does not fire;
// fuzzylite's Op::isGt(degree, 0) with its 1e-6 tolerance.
inline constexpr double kFiringThreshold = 1e-6;

enum class TNorm : std::uint8_t { minimum, product };                         // AND, ACT
enum class SNorm : std::uint8_t { maximum, probabilistic_sum, bounded_sum };  // OR, ACCU
enum class Defuzzifier : std::uint8_t {
  centroid,             // COG
  bisector,             // COA
  mean_of_maximum,      // MM: mean of the first plateau of maxima (as fuzzylite)
  smallest_of_maximum,  // LM
  largest_of_maximum,   // RM
  weighted_average,     // COGS: sum(w z) / sum(w) over fired rules, singleton z
};
// How integral defuzzifiers (all but weighted_average) integrate.
enum class Integration : std::uint8_t {
  sampled,  // midpoint samples at the output's resolution, exactly as fuzzylite 6.0
  exact,    // analytic over the breakpoints of the clipped piecewise-linear set
};

const char* to_string(TNorm) noexcept;
const char* to_string(SNorm) noexcept;
const char* to_string(Defuzzifier) noexcept;

struct InputVariable {
  std::string name;
  double minimum = -kInf;  // inputs outside [minimum, maximum] are clamped
  double maximum = kInf;
  std::vector<Term> terms;
  int term_index(std::string_view term) const noexcept;  // -1 if absent
};

struct OutputVariable {
  std::string name;
  double minimum = -kInf;
  double maximum = kInf;
  std::vector<Term> terms;
  Defuzzifier defuzzifier = Defuzzifier::centroid;
  SNorm aggregation = SNorm::maximum;
  double default_value = kNaN;  // the output when no rule fires (FCL DEFAULT)
  int resolution = 100;         // samples for Integration::sampled
  int term_index(std::string_view term) const noexcept;
};

// One step of a rule antecedent in postfix order: `is` pushes a membership
// (1 - membership if negated), `and_`/`or_` pop two and push their norm.
struct RuleOp {
  enum class Kind : std::uint8_t { is, and_, or_ };
  Kind kind = Kind::is;
  bool negated = false;
  std::uint16_t variable = 0;  // input index
  std::uint16_t term = 0;
};

struct Conclusion {
  std::uint16_t variable = 0;  // output index
  std::uint16_t term = 0;
};

struct Rule {
  std::string label;  // the FCL rule number
  std::string text;   // canonical text, for explain()
  std::vector<RuleOp> antecedent;
  std::vector<Conclusion> consequent;
  double weight = 1.0;
};

struct RuleBlock {
  std::string name;
  TNorm conjunction = TNorm::minimum;
  SNorm disjunction = SNorm::maximum;
  TNorm implication = TNorm::minimum;
  std::vector<Rule> rules;
};

enum class EvalStatus : std::uint8_t {
  ok,
  clamped,        // evaluated; at least one input was outside its range and clamped
  rejected_nan,   // an input was NaN: nothing evaluated, every output set to NaN
  bad_arguments,  // wrong span sizes or a workspace made by another engine
};

class Engine;

// Per-thread scratch memory for evaluate(); also the caller-readable warning
// counters (the engine itself never logs).
class Workspace {
 public:
  std::uint64_t evaluations = 0;
  std::uint64_t clamped_inputs = 0;  // total inputs clamped into range
  std::uint64_t rejected = 0;        // evaluations refused for NaN input
  bool last_clamped = false;

  // Activation of each rule (weight x antecedent) in the last evaluation,
  // rule blocks in order.
  std::span<const double> rule_strengths() const noexcept { return strength_; }

 private:
  friend class Engine;
  std::uint64_t engine_id_ = 0;
  std::vector<double> mu_, stack_, strength_, degree_, act_degree_, y_, points_, pieces_, line_, sub_;
  std::vector<std::uint16_t> act_term_;
  std::vector<std::uint32_t> contrib_term_, cursor_;
  std::vector<double> contrib_degree_;
  std::vector<std::uint32_t> act_count_;
};

class Engine {
 public:
  // Validates and compiles; rejects the whole engine on any inconsistency.
  static Result<Engine> create(std::string name, std::vector<InputVariable> inputs, std::vector<OutputVariable> outputs,
                               std::vector<RuleBlock> blocks, Integration integration = Integration::sampled);

  Workspace make_workspace() const;

  // inputs in input-variable order, outputs in output-variable order.
  EvalStatus evaluate(std::span<const double> inputs, std::span<double> outputs, Workspace& ws) const noexcept;

  // Reconfiguration (allocates; not for the hot path). Workspaces made before
  // a resolution change are refused (bad_arguments) until remade.
  void set_integration(Integration integration) noexcept { integration_ = integration; }
  Status set_resolution(int resolution);  // every output

  Integration integration() const noexcept { return integration_; }
  const std::string& name() const noexcept { return name_; }
  const std::vector<InputVariable>& inputs() const noexcept { return inputs_; }
  const std::vector<OutputVariable>& outputs() const noexcept { return outputs_; }
  const std::vector<RuleBlock>& rule_blocks() const noexcept { return blocks_; }
  std::size_t rule_count() const noexcept { return rules_.size(); }
  int input_index(std::string_view name) const noexcept;   // -1 if absent
  int output_index(std::string_view name) const noexcept;  // -1 if absent

  // The activations of output `o` in the last evaluation in `ws` as
  // (term, degree) pairs (merged per term when that is exact). For explain().
  std::vector<std::pair<int, double>> activations(const Workspace& ws, std::size_t o) const;

 private:
  struct CompiledOp {
    RuleOp::Kind kind;
    std::uint32_t mu;      // index into the workspace membership array
    double offset, scale;  // value = offset + scale * mu: NOT is 1 - mu
  };
  // Nearly every rule is one proposition or a pure AND / pure OR: those are
  // a flat fold (the single proposition kept inline in the rule, no
  // indirection); anything else runs the postfix program.
  enum class Form : std::uint8_t { single, conjunction_min, conjunction_prod, disjunction, postfix };
  struct CompiledRule {
    std::uint32_t op_begin, op_end, concl_begin, concl_end;
    double weight;
    CompiledOp first;  // Form::single: the proposition
    TNorm conjunction;
    SNorm disjunction;
    Form form;
  };
  // Piecewise-linear inputs: the union of all their terms' knots splits the
  // axis into segments on which every membership is offset + slope * dx, so
  // fuzzifying is one search plus one multiply-add per term. On a knot itself
  // (closed/open ends of jumps) the memberships are a precomputed row.
  struct InputPlan {
    double minimum, maximum;
    std::uint32_t mu_begin = 0, term_count = 0;
    bool segmented = false;
    std::uint32_t bp_offset = 0, bp_count = 0;  // breakpoints_
    // coefs_: (bp_count + 1) segment rows of terms x {offset, slope}, then
    // bp_count knot rows of terms x {membership, 0}
    std::uint32_t coef_offset = 0;
  };
  struct OutputPlan {
    std::uint32_t degree_offset = 0;  // per-term degrees (merge mode)
    std::uint32_t act_offset = 0;     // per-rule activations (list mode)
    std::uint32_t act_capacity = 0;
    bool merge = true;      // max aggregation: one degree per term is exact
    bool weighted = false;  // COGS
    TNorm implication = TNorm::minimum;
    // Sampled mode: x_i = min + (i + 0.5) dx and each term sampled there.
    std::uint32_t sample_offset = 0;                         // into sample_x_
    std::uint32_t table_offset = 0;                          // into samples_ (terms x resolution)
    std::vector<std::uint32_t> support_first, support_last;  // nonzero samples per term
    // Exact mode: each term's outline clipped to the range.
    std::vector<std::uint32_t> knot_begin, knot_end;
    std::uint32_t max_points = 0, max_pieces = 0, max_sub = 0;
  };

  Engine() = default;
  Status compile();
  void build_input_tables();
  void build_output_tables();
  void fuzzify_terms(const InputPlan& ip, double x, double* m) const noexcept;
  void compound_strengths(const double* mu, Workspace& ws) const noexcept;
  void conclude_integral(std::span<double> out, Workspace& ws) const noexcept;
  static EvalStatus reject_nan(std::span<double> out, Workspace& ws) noexcept;
  double defuzzify(std::size_t o, Workspace& ws) const noexcept;
  double defuzzify_sampled(std::size_t o, const OutputPlan& plan, Workspace& ws) const noexcept;
  double defuzzify_exact(std::size_t o, const OutputPlan& plan, Workspace& ws) const noexcept;

  std::string name_;
  std::vector<InputVariable> inputs_;
  std::vector<OutputVariable> outputs_;
  std::vector<RuleBlock> blocks_;
  Integration integration_ = Integration::sampled;
  std::uint64_t id_ = 0;

  std::vector<std::uint32_t> mu_offset_;  // per input
  std::vector<InputPlan> input_plans_;
  std::vector<double> breakpoints_, coefs_;
  std::vector<Term> flat_terms_;  // input terms, in mu order
  std::vector<CompiledOp> ops_;
  std::vector<CompiledRule> rules_;
  std::vector<Conclusion> conclusions_;
  // The rule loop runs in two passes, each a tight loop with no per-item
  // dispatch: strengths (one-proposition rules, by far the most, apart from
  // the rest), then the conclusions grouped by how their output aggregates,
  // each group in rule order so every sum is formed in the same order.
  struct SingleRule {
    std::uint32_t rule, mu;
    double offset, scale, weight;
  };
  struct PlainRule {  // one proposition, no NOT, weight 1: the strength is the membership
    std::uint32_t rule, mu;
  };
  struct WeightedSink {  // COGS: summed in registers, per output, in rule order
    std::uint32_t rule;
    std::uint32_t mu;  // plain rules: the membership that is its strength, stored here; else kNoMu
    double z;
  };
  static constexpr std::uint32_t kNoMu = 0xffffffffu;
  // Max aggregation: one degree per output term, the max over the rules
  // concluding on it (order-free, so grouped by term and reduced in
  // registers: no store-to-load chain through the degree or the count).
  struct MergeGroup {
    std::uint32_t slot, output, rule_begin, rule_end;  // merge_rules_
  };
  struct ListSink {  // other aggregations: the activations in rule order
    std::uint32_t rule, slot, output;
    std::uint16_t term;
  };
  std::vector<SingleRule> single_rules_;
  std::vector<PlainRule> plain_rules_;
  std::vector<std::uint32_t> other_rules_;
  std::vector<WeightedSink> weighted_sinks_;  // grouped by output
  std::vector<MergeGroup> merge_groups_;
  std::vector<std::uint32_t> merge_rules_;
  // Over kSparseRules rules, few fire per evaluation: there every rule is
  // computed in one pass that branches on firing and concludes fired rules
  // on integral outputs at once (indexed by conclusion).
  static constexpr std::size_t kSparseRules = 32;
  bool sparse_firing_ = false;
  struct InlineSink {
    std::uint32_t output, slot;  // degree index (merge) or act_offset (list)
    std::uint16_t term;
    std::uint8_t kind;  // 0 COGS (summed later), 1 merge, 2 list
  };
  std::vector<InlineSink> inline_sinks_;
  void clear_integral(Workspace& ws) const noexcept;
  std::vector<ListSink> list_sinks_;
  struct WeightedOutput {
    std::uint32_t output, sink_begin, sink_end;
    double default_value;
  };
  std::vector<WeightedOutput> weighted_outputs_;
  bool compound_ = false;  // any rule that is not a plain single proposition
  std::size_t input_count_ = 0, output_count_ = 0;
  std::vector<std::uint32_t> integral_outputs_;  // every other output
  bool any_merge_ = false;
  std::vector<OutputPlan> plans_;
  std::vector<double> sample_x_, samples_;  // sampled mode tables
  std::vector<Knot> knots_;                 // exact mode outlines
  std::size_t mu_count_ = 0, stack_depth_ = 0, degree_count_ = 0, act_count_total_ = 0;
  std::size_t max_resolution_ = 0, max_points_ = 0, max_pieces_ = 0, max_sub_ = 0, max_contrib_ = 0;
};

}  // namespace rapport::fuzzy
