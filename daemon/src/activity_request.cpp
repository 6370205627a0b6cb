#include "activity_request.hpp"

#include <algorithm>
#include <array>
#include <cstdarg>
#include <cstdio>

#include "rapport/daemon/status_json.hpp"

namespace rapport::daemon {

namespace {

std::string format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
std::string format(const char* fmt, ...) {
  char buf[256];
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  return buf;
}

void log_summary(const perception::scores::Activity& a, const std::function<void(const std::string&)>& log) {
  const std::string name(a.name());
  log(format("activity '%s' ended: %lld frames (sequence %llu to %llu), %zu people", name.c_str(),
             static_cast<long long>(a.frames()), static_cast<unsigned long long>(a.start_sequence()),
             static_cast<unsigned long long>(a.stop_sequence()), a.people().size()));
  for (const perception::scores::HrStats& s : a.people())
    log(format("activity '%s': person %d: %lld frames, GHR %.3f, mean %.3f, sd %.3f, max %.3f, min %.3f", name.c_str(),
               s.id, static_cast<long long>(s.frames), s.ghr, s.mean(), s.sd(), s.max, s.min));
}

void log_started(const perception::scores::Activity& a, std::uint64_t sequence, const char* by,
                 const std::function<void(const std::string&)>& log) {
  if (log)
    log(format("activity '%s' started at sequence %llu%s", std::string(a.name()).c_str(),
               static_cast<unsigned long long>(sequence), by));
}

}  // namespace

nlohmann::ordered_json serve_activity(perception::scores::Activity& a, std::string_view args, std::uint64_t sequence,
                                      std::int64_t wall_ns, const std::function<void(const std::string&)>& log) {
  if (args.empty()) return activity_json(a);
  const auto j = nlohmann::json::parse(args, nullptr, false);
  const bool start = j.is_object() && j.contains("start"), stop = j.is_object() && j.contains("stop");
  if (!j.is_object() || start == stop) return error_json(R"(?ACTIVITY expects {"start":"NAME"} or {"stop":true})");
  if (start) {
    if (!j["start"].is_string()) return error_json("?ACTIVITY: \"start\" must be the activity's name, a string");
    if (Status s = a.start(j["start"].get<std::string>(), sequence, wall_ns); !s)
      return error_json("?ACTIVITY: " + s.message());
    log_started(a, sequence, "", log);
    return activity_json(a);
  }
  if (j["stop"] != true) return error_json("?ACTIVITY: \"stop\" must be true");
  if (Status s = a.stop(sequence, wall_ns); !s) return error_json("?ACTIVITY: " + s.message());
  if (log) log_summary(a, log);
  return activity_json(a);
}

hal::RequestResult serve_link_activity(perception::scores::Activity& a, std::uint16_t& number,
                                       const hal::ActivityRequest& r, std::uint64_t sequence, std::int64_t wall_ns,
                                       const std::function<void(const std::string&)>& log) {
  using Kind = hal::ActivityRequest::Kind;
  if (r.kind == Kind::Stop) {
    if (!a.stop(sequence, wall_ns)) return hal::RequestResult::Refused;
    if (log) {
      log("activity stopped by the robot controller");
      log_summary(a, log);
    }
    return hal::RequestResult::Done;
  }
  const std::size_t n = std::min<std::size_t>(r.name_len, hal::kMaxRequestName);
  std::string name(r.name, n);
  if (name.empty() && r.number != hal::kActivityByName) name = "activity-" + std::to_string(r.number);
  if (Status s = a.start(name, sequence, wall_ns); !s) {
    if (log) log("robot controller's activity start refused: " + s.message());
    return hal::RequestResult::Refused;
  }
  number = r.number;
  log_started(a, sequence, " by the robot controller", log);
  return hal::RequestResult::Done;
}

hal::ActivitySummary summarise(const perception::scores::Activity& a, std::uint16_t number) noexcept {
  hal::ActivitySummary out;
  out.number = number;
  out.duration_s = static_cast<double>(a.stop_wall_ns() - a.start_wall_ns()) * 1e-9;
  const auto people = a.people();
  out.people_total = static_cast<int>(people.size());
  // The most frames first; ties by id, so the order does not depend on
  // when each person was first seen.
  std::array<const perception::scores::HrStats*, perception::scores::kMaxActivityPeople> order{};
  std::size_t k = 0;
  for (const auto& p : people) order[k++] = &p;
  std::sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(k), [](const auto* x, const auto* y) {
    return x->frames != y->frames ? x->frames > y->frames : x->id < y->id;
  });
  out.count = static_cast<int>(std::min<std::size_t>(k, hal::kMaxSummaryPeople));
  for (int i = 0; i < out.count; ++i) {
    const perception::scores::HrStats& s = *order[static_cast<std::size_t>(i)];
    out.person[i] = {s.id, s.frames, s.ghr, s.mean(), s.sd(), s.max, s.min};
  }
  return out;
}

}  // namespace rapport::daemon
