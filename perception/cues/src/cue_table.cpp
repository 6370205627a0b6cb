#include "rapport/perception/cues/cue_table.hpp"

#include <array>

#include "rapport/perception/head_pose/head_pose_cue.hpp"
#include "rapport/perception/smile/smile_cue.hpp"

namespace rapport::perception::cues {

namespace {

// One line per cue: {"name", &make_cue<CueClass>}. The score issue adds
// arms, head motion, interest and HR after these.
constexpr std::array<CueEntry, 2> kCues{{
    {"head_pose", &make_cue<head_pose::HeadPoseCue>},
    {"smile", &make_cue<smile::SmileCue>},
}};

}  // namespace

std::span<const CueEntry> cue_table() noexcept { return kCues; }

}  // namespace rapport::perception::cues
