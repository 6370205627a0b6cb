#include "rapport/perception/cues/cue_table.hpp"

#include <array>

#include "rapport/perception/face/face_cue.hpp"

namespace rapport::perception::cues {

namespace {

// One line per cue: {"name", &make_cue<CueClass>}. The score issue adds
// arms, head motion, interest and HR after these.
constexpr std::array<CueEntry, 1> kCues{{
    {"face", &make_cue<face::FaceCue>},
}};

}  // namespace

std::span<const CueEntry> cue_table() noexcept { return kCues; }

}  // namespace rapport::perception::cues
