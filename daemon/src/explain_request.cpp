#include "explain_request.hpp"

#include <array>
#include <cmath>

#include "rapport/daemon/status_json.hpp"
#include "rapport/perception/fuzzy/explain.hpp"
#include "rapport/perception/fuzzy/fcl.hpp"
#include "rapport/perception/head_motion/head_motion.hpp"

namespace rapport::daemon {

namespace {

using ojson = nlohmann::ordered_json;
namespace scores = perception::scores;
namespace head_motion = perception::head_motion;

ojson value(double v) { return std::isfinite(v) ? ojson(std::round(v * 1000.0) / 1000.0) : ojson(nullptr); }

// One system's explanation: its inputs by name, the rules that fired, its outputs.
ojson system_json(std::string_view name, const fuzzy::Engine& e, const Result<fuzzy::Explanation>& x) {
  ojson j = ojson::object();
  j["name"] = std::string(name);
  if (!x) {
    j["error"] = x.message();
    return j;
  }
  const fuzzy::Explanation& ex = x.value();
  ojson in = ojson::object();
  for (std::size_t k = 0; k < e.inputs().size() && k < ex.inputs.size(); ++k)
    in[e.inputs()[k].name] = value(ex.inputs[k]);
  j["inputs"] = std::move(in);
  ojson rules = ojson::array();
  for (const fuzzy::RuleExplanation& r : ex.rules)
    if (r.fired) rules.push_back({{"rule", r.label}, {"text", r.text}, {"strength", value(r.strength)}});
  j["fired"] = std::move(rules);
  ojson out = ojson::object();
  for (const fuzzy::OutputExplanation& o : ex.outputs) out[o.name] = value(o.value);
  j["outputs"] = std::move(out);
  return j;
}

}  // namespace

Status Explainer::init(const std::string& fuzzy_dir) {
  if (Status s = systems_.init(fuzzy_dir); !s) return s;
  auto hm = fuzzy::load_rule_base(fuzzy_dir, head_motion::kRuleBase);
  if (!hm) return Status::error(hm.message());
  head_motion_.emplace(std::move(hm.value()));
  return Status::ok();
}

ojson Explainer::explain(const hal::Person& p, std::uint64_t sequence) const {
  ojson j = ojson::object();
  j[protocol::key::kClass] = protocol::cls::kExplain;
  j[protocol::key::kSequence] = sequence;
  j["id"] = p.id;
  const auto d = [](float v) { return static_cast<double>(v); };
  double raised = 0, extended = 0, moving_raised = 0, moving_extended = 0;
  for (const hal::ArmReport& a : p.arms) {
    raised += d(a.raised);
    extended += d(a.extended);
    moving_raised += d(a.moving_raised);
    moving_extended += d(a.moving_extended);
  }
  // In kScoreRuleBases' order, each with the arguments its cue gave it.
  const std::array<std::array<double, 3>, scores::kScoreRuleBases.size()> args{{
      {d(p.attention), d(p.distance_m), d(p.angle_deg)},
      {d(p.average_frontal_face), d(p.arms_information), d(p.occluded_fraction)},
      {d(p.average_frontal_face), d(p.average_smile), 0.0},
      {d(p.distance_m), 0.0, 0.0},
      {raised, extended, 0.0},
      {moving_raised, moving_extended, 0.0},
  }};
  ojson systems = ojson::array();
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string_view name = scores::kScoreRuleBases[i];
    auto x = systems_.explain(i, args[i]);
    fuzzy::Engine const* e = systems_.engine(i);
    if (e) systems.push_back(system_json(name, *e, x));
  }
  if (p.head_motion != hal::kNotAnalysed && head_motion_) {
    const double hm[1] = {d(p.head_motion_hm)};
    systems.push_back(system_json(head_motion::kRuleBase, *head_motion_, fuzzy::explain(*head_motion_, hm)));
  }
  j["systems"] = std::move(systems);
  // How the published values follow from the outputs (README "Scores").
  j["interest"] = value(d(p.interest));
  j["human_response"] = value(d(p.human_response));
  j["human_response_rule"] =
      "mu_close(D) * OutFLFS2 + mu_far(D) * OutFLFS1 (SLFS' WeightClose, WeightFar), 0 beyond d_max";
  j["attention_demand"] = value(d(p.attention_demand));
  j["attention_demand_rule"] = "max(RAP, RAM), smoothed by [cues] arms_delta";
  return j;
}

ojson Explainer::serve(std::string_view args, const StatusSnapshot& s) const {
  const auto j = nlohmann::json::parse(args, nullptr, false);
  if (!j.is_object() || !j.contains("id") || !j["id"].is_number_integer())
    return error_json(R"(?EXPLAIN expects {"id":N}, N a person's id from ?PEOPLE)");
  const auto id = j["id"].get<long long>();
  for (const hal::Person& p : s.people.view())
    if (p.id == id) return explain(p, s.sequence);
  return error_json("?EXPLAIN: no person " + std::to_string(id) + " in the last frame (sequence " +
                    std::to_string(s.sequence) + ")");
}

}  // namespace rapport::daemon
