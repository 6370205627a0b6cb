#include "rapport/hal/frame_source.hpp"

namespace rapport::hal {

const char* to_string(SourceState s) noexcept {
  switch (s) {
    case SourceState::Closed: return "closed";
    case SourceState::Open: return "open";
    case SourceState::Running: return "running";
    case SourceState::Stopped: return "stopped";
    case SourceState::EndOfStream: return "end-of-stream";
    case SourceState::Failed: return "failed";
  }
  return "?";
}

}  // namespace rapport::hal
