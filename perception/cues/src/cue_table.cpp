#include "rapport/perception/cues/cue_table.hpp"

#include <array>

namespace rapport::perception::cues {

namespace {

// One line per cue: {"name", &make_cue<CueClass>}. The cue and score issues
// add head pose, smile, arms, head motion, interest and HR here.
constexpr std::array<CueEntry, 0> kCues{};

}  // namespace

std::span<const CueEntry> cue_table() noexcept { return kCues; }

}  // namespace rapport::perception::cues
