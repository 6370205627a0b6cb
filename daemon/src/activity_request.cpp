#include "activity_request.hpp"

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
    if (log)
      log(format("activity '%s' started at sequence %llu", std::string(a.name()).c_str(),
                 static_cast<unsigned long long>(sequence)));
    return activity_json(a);
  }
  if (j["stop"] != true) return error_json("?ACTIVITY: \"stop\" must be true");
  if (Status s = a.stop(sequence, wall_ns); !s) return error_json("?ACTIVITY: " + s.message());
  if (log) log_summary(a, log);
  return activity_json(a);
}

}  // namespace rapport::daemon
