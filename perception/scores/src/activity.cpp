#include "rapport/perception/scores/activity.hpp"

#include <algorithm>
#include <cmath>

namespace rapport::perception::scores {

double HrStats::sd() const noexcept {
  if (frames <= 0) return 0.0;
  const double m = mean();
  return std::sqrt(std::max(0.0, sum_sq / static_cast<double>(frames) - m * m));
}

Status Activity::start(std::string_view name, std::uint64_t sequence, std::int64_t wall_ns) {
  if (running_) return Status::error("activity '" + std::string(this->name()) + "' is running; stop it first");
  if (name.empty() || name.size() > kMaxActivityName)
    return Status::error("an activity name has 1 to " + std::to_string(kMaxActivityName) + " characters");
  for (char ch : name)
    if (ch < 0x20 || ch > 0x7E) return Status::error("an activity name is printable ASCII");
  *this = Activity{};
  std::copy(name.begin(), name.end(), name_.begin());
  name_len_ = name.size();
  running_ = true;
  start_seq_ = sequence;
  start_ns_ = wall_ns;
  return Status::ok();
}

void Activity::add(const hal::People& people) noexcept {
  if (!running_) return;
  ++frames_;
  for (const hal::Person& p : people.view()) {
    // HR is finite and in [0, 1] by the cue's contract; a NaN would poison
    // every sum after it, so it counts as 0 (as the protocol publishes it).
    const double hr = std::isfinite(p.human_response) ? static_cast<double>(p.human_response) : 0.0;
    HrStats* s = nullptr;
    for (int i = 0; i < count_; ++i)
      if (people_[static_cast<std::size_t>(i)].id == p.id) s = &people_[static_cast<std::size_t>(i)];
    if (!s) {
      if (count_ == kMaxActivityPeople) {
        ++overflow_;
        continue;
      }
      s = &people_[static_cast<std::size_t>(count_++)];
      s->id = p.id;
      s->max = s->min = hr;
    }
    ++s->frames;
    s->ghr += hr;
    s->sum_sq += hr * hr;
    s->max = std::max(s->max, hr);
    s->min = std::min(s->min, hr);
  }
}

Status Activity::stop(std::uint64_t sequence, std::int64_t wall_ns) {
  if (!running_) return Status::error("no activity is running");
  running_ = false;
  stop_seq_ = sequence;
  stop_ns_ = wall_ns;
  return Status::ok();
}

}  // namespace rapport::perception::scores
