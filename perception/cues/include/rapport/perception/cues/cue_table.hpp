// The cues rapport runs, in the order it runs them: a score comes after the
// cues it reads. Entries live in cue_table.cpp.
#pragma once

#include <span>

#include "rapport/perception/cues/cue.hpp"

namespace rapport::perception::cues {

std::span<const CueEntry> cue_table() noexcept;

}  // namespace rapport::perception::cues
