#include "rapport/perception/scores/score_systems.hpp"

#include <cmath>
#include <string_view>
#include <vector>

#include "rapport/perception/fuzzy/blend.hpp"
#include "rapport/perception/fuzzy/fcl.hpp"

namespace rapport::perception::scores {

double svm_out(int head_pose) noexcept {
  switch (head_pose) {
    case 0: return 1.0;
    case 1: return 0.5;
    default: return 0.0;
  }
}

namespace {

struct Spec {
  std::array<std::string_view, 3> inputs;  // "" past the last
  std::array<std::string_view, 2> outputs;
};

// The variables each score reads, by the names config/fuzzy gives them; in
// the order of kScoreRuleBases.
constexpr std::array<Spec, kScoreRuleBases.size()> kSpecs{{
    {{"Attention", "Distance", "Angle"}, {"Interest", ""}},
    {{"FrontalFaceFuzzyFar", "ArmsInformationFuzzy", "OcclusionInfoFuzzy"}, {"OutFLFS1", ""}},
    {{"FrontalFaceFuzzyClose", "SmileFuzzy", ""}, {"OutFLFS2", ""}},
    {{"DistancePerson", "", ""}, {"WeightClose", "WeightFar"}},
    {{"RaisedArm", "ExtendedArm", ""}, {"RAP", ""}},
    {{"MovingRaisedArm", "MovingExtendedArm", ""}, {"RAM", ""}},
}};

}  // namespace

Status ScoreSystems::init(const std::string& fuzzy_dir) {
  for (std::size_t i = 0; i < kSystems; ++i) {
    const Spec& spec = kSpecs[i];
    auto e = fuzzy::load_rule_base(fuzzy_dir, kScoreRuleBases[i]);
    if (!e) return Status::error(e.message());
    System& s = systems_[i];
    s.engine.emplace(std::move(e.value()));
    const std::string origin = fuzzy::rule_base_origin(fuzzy_dir, kScoreRuleBases[i]);
    std::size_t n = 0;
    for (std::size_t k = 0; k < spec.inputs.size() && !spec.inputs[k].empty(); ++k, ++n) {
      s.input[k] = s.engine->input_index(spec.inputs[k]);
      if (s.input[k] < 0) return Status::error(origin + ": no input variable " + std::string(spec.inputs[k]));
    }
    if (n != s.engine->inputs().size())
      return Status::error(origin + ": expected " + std::to_string(n) + " input variables, not " +
                           std::to_string(s.engine->inputs().size()));
    for (std::size_t k = 0; k < spec.outputs.size() && !spec.outputs[k].empty(); ++k) {
      s.output[k] = s.engine->output_index(spec.outputs[k]);
      if (s.output[k] < 0) return Status::error(origin + ": no output variable " + std::string(spec.outputs[k]));
    }
    s.ws = s.engine->make_workspace();
  }
  const auto& distance = systems_[kSlfs].engine->inputs()[static_cast<std::size_t>(systems_[kSlfs].input[0])];
  if (!std::isfinite(distance.maximum))
    return Status::error(fuzzy::rule_base_origin(fuzzy_dir, kScoreRuleBases[kSlfs]) +
                         ": DistancePerson needs a RANGE (d_max)");
  d_max_m_ = distance.maximum;
  return Status::ok();
}

const std::array<double, 2>& ScoreSystems::run(System& s, std::array<double, 3> args) noexcept {
  const std::size_t n = s.engine->inputs().size();
  for (std::size_t k = 0; k < n; ++k) s.in[static_cast<std::size_t>(s.input[k])] = args[k];
  std::array<double, 2> all{};  // every file here has at most two outputs
  const std::size_t m = s.engine->outputs().size();
  const auto st = s.engine->evaluate(std::span<const double>(s.in.data(), n), std::span<double>(all.data(), m), s.ws);
  for (std::size_t k = 0; k < s.out.size(); ++k)
    s.out[k] = st == fuzzy::EvalStatus::ok || st == fuzzy::EvalStatus::clamped
                   ? all[static_cast<std::size_t>(s.output[k])]
                   : fuzzy::kNaN;
  return s.out;
}

double ScoreSystems::interest(double attention, double distance_m, double angle_deg) noexcept {
  return run(systems_[kInterest], {attention, distance_m, angle_deg})[0];
}

Response ScoreSystems::human_response(const ResponseInputs& in) noexcept {
  Response r;
  if (!(in.distance_m > 0.0) || in.distance_m > d_max_m_) return r;
  // OcclusionInfoFuzzy is a degree of occlusion (config/fuzzy/README.md).
  r.hrfs1 = run(systems_[kFlfs1], {in.frontal, in.arms, 1.0 - in.non_occluded})[0];
  r.hrfs2 = run(systems_[kFlfs2], {in.frontal, in.smile, 0.0})[0];
  const auto& w = run(systems_[kSlfs], {in.distance_m, 0.0, 0.0});
  r.weight_close = w[0];
  r.weight_far = w[1];
  r.hr = fuzzy::blend(r.weight_close, r.hrfs2, r.weight_far, r.hrfs1);
  return r;
}

Result<fuzzy::Explanation> ScoreSystems::explain(std::size_t system, std::array<double, 3> args) const {
  if (system >= kSystems || !systems_[system].engine) return Result<fuzzy::Explanation>::error("no such rule base");
  const System& s = systems_[system];
  std::vector<double> in(s.engine->inputs().size());
  for (std::size_t k = 0; k < in.size(); ++k) in[static_cast<std::size_t>(s.input[k])] = args[k];
  return fuzzy::explain(*s.engine, in);
}

double ScoreSystems::arms_fuzzy(const ArmCounts& a) noexcept {
  const double rap = run(systems_[kRap], {a.raised, a.extended, 0.0})[0];
  const double ram = run(systems_[kRam], {a.moving_raised, a.moving_extended, 0.0})[0];
  return fuzzy::max_defined(rap, ram);
}

}  // namespace rapport::perception::scores
