#include "rapport/perception/cues/cue_table.hpp"

#include <array>

#include "rapport/perception/arms/arms_cue.hpp"
#include "rapport/perception/engagement/engagement_cue.hpp"
#include "rapport/perception/face/face_cue.hpp"
#include "rapport/perception/head_motion/head_motion.hpp"
#include "rapport/perception/scores/score_cues.hpp"

namespace rapport::perception::cues {

namespace {

// One line per cue: {"name", &make_cue<CueClass>}, a score after the cues
// it reads. The gestures (arms, head motion) go after interest, on which
// they may be gated (cues::gestures_gated), and before human_response,
// which reads the arms.
constexpr std::array<CueEntry, 6> kCues{{
    {"face", &make_cue<face::FaceCue>},
    {"interest", &make_cue<scores::InterestCue>},
    {"head_motion", &make_cue<head_motion::HeadMotionCue>},
    {"engagement", &make_cue<engagement::EngagementCue>},
    {"arms", &make_cue<arms::ArmsCue>},
    {"human_response", &make_cue<scores::HumanResponseCue>},
}};

}  // namespace

std::span<const CueEntry> cue_table() noexcept { return kCues; }

}  // namespace rapport::perception::cues
