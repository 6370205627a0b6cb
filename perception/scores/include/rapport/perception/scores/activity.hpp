// An activity (thesis Sec. 5.2, Eq. 5.8-5.9): from its start to its stop,
// every person's human response summed into their global human response
// GHR(P) = sum_t HR(P)_t, with its mean GHR(P)/N, standard deviation,
// maximum and minimum, N the frames the person was reported in.
//
// Fixed-size: add() neither allocates nor locks, so whoever sees every
// frame's people can keep one (rapportd's status thread does).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string_view>

#include "rapport/hal/person.hpp"
#include "rapport/hal/status.hpp"

namespace rapport::perception::scores {

// People one activity can count; later newcomers are counted in overflow().
inline constexpr int kMaxActivityPeople = 32;
inline constexpr std::size_t kMaxActivityName = 32;

struct HrStats {
  std::int32_t id = 0;
  std::int64_t frames = 0;  // N
  double ghr = 0;           // sum of HR, Eq. 5.8
  double sum_sq = 0;
  double max = 0, min = 0;

  double mean() const noexcept { return frames > 0 ? ghr / static_cast<double>(frames) : 0.0; }  // Eq. 5.9
  double sd() const noexcept;                                                                    // population
};

class Activity {
 public:
  // A name is 1..kMaxActivityName printable ASCII characters. Starting
  // forgets the last activity's summary. Errors: already running, bad name.
  Status start(std::string_view name, std::uint64_t sequence, std::int64_t wall_ns);
  void add(const hal::People& people) noexcept;  // one frame, while running
  // Errors: nothing running.
  Status stop(std::uint64_t sequence, std::int64_t wall_ns);

  bool running() const noexcept { return running_; }
  bool started() const noexcept { return name_len_ > 0; }  // running, or stopped with a summary
  std::string_view name() const noexcept { return {name_.data(), name_len_}; }
  std::int64_t frames() const noexcept { return frames_; }
  std::uint64_t start_sequence() const noexcept { return start_seq_; }
  std::uint64_t stop_sequence() const noexcept { return stop_seq_; }
  std::int64_t start_wall_ns() const noexcept { return start_ns_; }
  std::int64_t stop_wall_ns() const noexcept { return stop_ns_; }
  std::span<const HrStats> people() const noexcept { return {people_.data(), static_cast<std::size_t>(count_)}; }
  std::int64_t overflow() const noexcept { return overflow_; }  // person-frames not counted

 private:
  bool running_ = false;
  std::array<char, kMaxActivityName> name_{};
  std::size_t name_len_ = 0;
  std::uint64_t start_seq_ = 0, stop_seq_ = 0;
  std::int64_t start_ns_ = 0, stop_ns_ = 0;
  std::int64_t frames_ = 0, overflow_ = 0;
  std::array<HrStats, kMaxActivityPeople> people_{};
  int count_ = 0;
};

}  // namespace rapport::perception::scores
