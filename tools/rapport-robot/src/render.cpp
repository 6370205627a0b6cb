#include "render.hpp"

#include <cmath>
#include <cstdio>

#include "rapport/hal/person.hpp"
#include "rapport/hal/robot_link.hpp"

namespace rapport::robot {

namespace {

using ojson = nlohmann::ordered_json;

ojson unit(std::uint8_t v) {
  const float x = link::unit_from_wire(v);
  return std::isnan(x) ? ojson(nullptr) : ojson(std::round(static_cast<double>(x) * 1000.0) / 1000.0);
}
ojson fine_unit(std::uint16_t v) {
  const double x = link::fine_unit_from_wire(v);
  return std::isnan(x) ? ojson(nullptr) : ojson(std::round(x * 1e6) / 1e6);
}
const char* engagement(std::uint8_t v) {
  return v <= static_cast<std::uint8_t>(hal::Engagement::Disengaging) ? hal::to_string(static_cast<hal::Engagement>(v))
                                                                      : nullptr;
}
const char* head_motion(std::uint8_t v) {
  return v <= static_cast<std::uint8_t>(hal::HeadGesture::Nodding)
             ? hal::to_string(static_cast<hal::HeadGesture>(static_cast<std::int8_t>(v)))
             : nullptr;
}
ojson name_or_null(const char* s) { return s ? ojson(s) : ojson(nullptr); }
const char* state_name(link::LinkDaemonState s) {
  switch (s) {
    case link::LinkDaemonState::Starting: return "starting";
    case link::LinkDaemonState::Running: return "running";
    case link::LinkDaemonState::Stalled: return "stalled";
    case link::LinkDaemonState::Stopping: return "stopping";
  }
  return "?";
}
double ghr_of(const link::SummaryPerson& p) {
  const double mean = link::fine_unit_from_wire(p.mean);
  return mean * p.samples;  // NaN when unknown
}
std::string fmt_unit(std::uint8_t v) {
  const float x = link::unit_from_wire(v);
  char b[16];
  if (std::isnan(x)) std::snprintf(b, sizeof b, "  -  ");
  else std::snprintf(b, sizeof b, "%.3f", static_cast<double>(x));
  return b;
}

}  // namespace

const char* request_name(link::Command c) noexcept {
  switch (c) {
    case link::Command::Ping: return "PING";
    case link::Command::ActivityStart: return "ACTIVITY_START";
    case link::Command::ActivityStop: return "ACTIVITY_STOP";
    case link::Command::Motion: return "MOTION";
    default: return "?";
  }
}

ojson to_json(const Message& m) {
  ojson j;
  switch (m.command) {
    case link::Command::Scores: {
      const link::Scores& s = m.scores;
      j = {{"class", "SCORES"}, {"sequence", s.sequence}, {"capture_ms", s.capture_ms}};
      ojson people = ojson::array();
      for (int i = 0; i < s.count; ++i) {
        const link::ScoresPerson& p = s.person[i];
        people.push_back({{"id", p.id},
                          {"interest", unit(p.interest)},
                          {"human_response", unit(p.human_response)},
                          {"attention_demand", unit(p.attention_demand)},
                          {"engagement", name_or_null(engagement(p.engagement))},
                          {"head_motion", name_or_null(head_motion(p.head_motion))},
                          {"distance_m",
                           p.distance_mm == link::kUnknownDistance ? ojson(nullptr) : ojson(p.distance_mm / 1000.0)},
                          {"angle_deg", p.angle == link::kUnknownAngle
                                            ? ojson(nullptr)
                                            : ojson(p.angle * static_cast<double>(link::kAngleStepDeg))}});
      }
      j["people"] = std::move(people);
      break;
    }
    case link::Command::Heartbeat: {
      const link::Heartbeat& h = m.heartbeat;
      j = {{"class", "HEARTBEAT"},
           {"state", state_name(h.state)},
           {"last_sequence", h.last_sequence},
           {"dropped", h.dropped},
           {"rx_errors", h.rx_errors}};
      break;
    }
    case link::Command::ActivitySummary: {
      const link::ActivitySummary& a = m.summary;
      j = {{"class", "ACTIVITY_SUMMARY"},
           {"activity", a.activity == link::kActivityByName ? ojson(nullptr) : ojson(a.activity)},
           {"duration_s", a.duration_ds / 10.0},
           {"total", a.total}};
      ojson people = ojson::array();
      for (int i = 0; i < a.count; ++i) {
        const link::SummaryPerson& p = a.person[i];
        const double ghr = ghr_of(p);
        people.push_back({{"id", p.id},
                          {"samples", p.samples},
                          {"ghr", std::isnan(ghr) ? ojson(nullptr) : ojson(std::round(ghr * 1000.0) / 1000.0)},
                          {"mean", fine_unit(p.mean)},
                          {"sd", unit(p.sd)},
                          {"max", unit(p.max)},
                          {"min", unit(p.min)}});
      }
      j["people"] = std::move(people);
      break;
    }
    case link::Command::Ack:
      j = {{"class", "ACK"},
           {"request", request_name(m.ack.command)},
           {"tag", m.ack.tag},
           {"result", hal::to_string(link::to_result(m.ack.result))}};
      break;
    default: j = {{"class", "UNKNOWN"}, {"id", static_cast<int>(m.command)}}; break;
  }
  if (m.incomplete) j["incomplete"] = true;
  return j;
}

std::string to_text(const Message& m) {
  char b[160];
  std::string out;
  switch (m.command) {
    case link::Command::Scores: {
      const link::Scores& s = m.scores;
      std::snprintf(b, sizeof b, "SCORES     seq %5u  %d %s%s", s.sequence, s.count, s.count == 1 ? "person" : "people",
                    m.incomplete ? " (incomplete)" : "");
      out = b;
      for (int i = 0; i < s.count; ++i) {
        const link::ScoresPerson& p = s.person[i];
        const char* e = engagement(p.engagement);
        const char* h = head_motion(p.head_motion);
        char dist[16] = "   -  ", angle[16] = "   -  ";
        if (p.distance_mm != link::kUnknownDistance)
          std::snprintf(dist, sizeof dist, "%5.2f m", p.distance_mm / 1000.0);
        if (p.angle != link::kUnknownAngle)
          std::snprintf(angle, sizeof angle, "%+6.1f deg", p.angle * static_cast<double>(link::kAngleStepDeg));
        std::snprintf(b, sizeof b, "\n  #%-3u interest %s  HR %s  AD %s  %-11s %-8s %s %s", p.id,
                      fmt_unit(p.interest).c_str(), fmt_unit(p.human_response).c_str(),
                      fmt_unit(p.attention_demand).c_str(), e ? e : "-", h ? h : "-", dist, angle);
        out += b;
      }
      return out;
    }
    case link::Command::Heartbeat: {
      const link::Heartbeat& h = m.heartbeat;
      std::snprintf(b, sizeof b, "HEARTBEAT  %-8s last seq %u, %u SCORES not sent, %u input rejected",
                    state_name(h.state), h.last_sequence, h.dropped, h.rx_errors);
      return b;
    }
    case link::Command::ActivitySummary: {
      const link::ActivitySummary& a = m.summary;
      char number[16] = "by name";
      if (a.activity != link::kActivityByName) std::snprintf(number, sizeof number, "%u", a.activity);
      std::snprintf(b, sizeof b, "SUMMARY    activity %s, %.1f s, %u of %u people%s", number, a.duration_ds / 10.0,
                    a.count, a.total, m.incomplete ? " (incomplete)" : "");
      out = b;
      for (int i = 0; i < a.count; ++i) {
        const link::SummaryPerson& p = a.person[i];
        std::snprintf(b, sizeof b, "\n  #%-3u %5u frames  GHR %8.3f  mean %.4f  sd %s  max %s  min %s", p.id, p.samples,
                      ghr_of(p), link::fine_unit_from_wire(p.mean), fmt_unit(p.sd).c_str(), fmt_unit(p.max).c_str(),
                      fmt_unit(p.min).c_str());
        out += b;
      }
      return out;
    }
    case link::Command::Ack:
      std::snprintf(b, sizeof b, "ACK        %s tag %u: %s", request_name(m.ack.command), m.ack.tag,
                    hal::to_string(link::to_result(m.ack.result)));
      return b;
    default: std::snprintf(b, sizeof b, "UNKNOWN    id 0x%02X", static_cast<unsigned>(m.command)); return b;
  }
}

}  // namespace rapport::robot
