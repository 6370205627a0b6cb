// ?EXPLAIN={"id":N}; on the status socket (daemon/PROTOCOL.md): why a
// person's scores are what they are in the last processed frame. Every
// fuzzy system's inputs, its fired rules with their strengths and its
// outputs, recomputed on request from the cues the person was published
// with, so the pipeline's per-frame path never explains anything.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "rapport/daemon/snapshot.hpp"
#include "rapport/hal/status.hpp"
#include "rapport/perception/fuzzy/engine.hpp"
#include "rapport/perception/scores/score_systems.hpp"

namespace rapport::daemon {

class Explainer {
 public:
  // The rule bases of `fuzzy_dir` ("" for the built-in ones), as the cues load them.
  Status init(const std::string& fuzzy_dir);
  // The EXPLAIN reply for the request's JSON, or an ERROR.
  nlohmann::ordered_json serve(std::string_view args, const StatusSnapshot& s) const;
  // EXPLAIN for `p` of frame `sequence`.
  nlohmann::ordered_json explain(const hal::Person& p, std::uint64_t sequence) const;

 private:
  perception::scores::ScoreSystems systems_;
  std::optional<fuzzy::Engine> head_motion_;
};

}  // namespace rapport::daemon
