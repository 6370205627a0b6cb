#include "render.hpp"

#include <cstdarg>
#include <cstdio>

namespace rapportctl {
namespace {

using ojson = nlohmann::ordered_json;

std::string fmt(const char* f, ...) __attribute__((format(printf, 1, 2)));
std::string fmt(const char* f, ...) {
  char buf[512];
  va_list ap;
  va_start(ap, f);
  const int n = std::vsnprintf(buf, sizeof buf, f, ap);
  va_end(ap);
  return n < 0 ? std::string()
               : std::string(buf,
                             static_cast<std::size_t>(n) < sizeof buf ? static_cast<std::size_t>(n) : sizeof buf - 1);
}

const ojson& field(const ojson& j, const char* key) {
  static const ojson kNull;
  if (!j.is_object()) return kNull;
  const auto it = j.find(key);
  return it == j.end() ? kNull : *it;
}
double num(const ojson& j, const char* key) {
  const ojson& v = field(j, key);
  return v.is_number() ? v.get<double>() : 0.0;
}
unsigned long long count(const ojson& j, const char* key) {
  const ojson& v = field(j, key);
  return v.is_number_unsigned() || v.is_number_integer() ? v.get<unsigned long long>() : 0ULL;
}
std::string str(const ojson& j, const char* key) {
  const ojson& v = field(j, key);
  return v.is_string() ? v.get<std::string>() : "?";
}
double at(const ojson& arr, std::size_t i) {
  return arr.is_array() && i < arr.size() && arr[i].is_number() ? arr[i].get<double>() : 0.0;
}

std::string uptime_text(double s) {
  const auto t = static_cast<long long>(s);
  if (t >= 3600) return fmt("%lldh%02lldm%02llds", t / 3600, t / 60 % 60, t % 60);
  if (t >= 60) return fmt("%lldm%02llds", t / 60, t % 60);
  return fmt("%.1fs", s);
}

std::string source_text(const ojson& st) {
  const ojson& src = field(st, "source");
  std::string s = str(src, "kind") + " (" + str(src, "state") + ")";
  if (field(src, "error").is_string()) s += ": " + str(src, "error");
  return s;
}

// The detection's foreground in words (STATUS.detection, DETECTIONS).
const char* foreground_text(const ojson& det) {
  const std::string fg = str(det, "foreground");
  if (fg == "background") return "ready";
  if (fg == "near_field") return "near field (robot moving)";
  return "learning background";
}

std::string stage_triple(const ojson& s) { return fmt("%.3f/%.3f/%.3f", num(s, "p50"), num(s, "p99"), num(s, "max")); }

}  // namespace

std::string render_status(const ojson& st) {
  std::string o;
  const ojson& fr = field(st, "frames");
  const ojson& fm = field(st, "frame_ms");
  const ojson& cl = field(st, "clients");
  o += fmt("rapportd up %s, source %s\n", uptime_text(num(st, "uptime_s")).c_str(), source_text(st).c_str());
  o += fmt("frames     captured %llu  processed %llu  dropped %llu  skipped %llu\n", count(fr, "captured"),
           count(fr, "processed"), count(fr, "dropped"), count(fr, "skipped"));
  o += fmt("rate       %.2f fps  budget %.3f ms  deadline misses %llu", num(st, "fps"), num(st, "budget_ms"),
           count(st, "deadline_misses"));
  // Only when it says something: a pipeline that stopped.
  if (const ojson& age = field(st, "last_frame_age_s"); age.is_number() && age.get<double>() >= 1.0)
    o += fmt("  last frame %.1f s ago", age.get<double>());
  o += "\n";
  o += fmt("frame ms   p50 %.3f  p99 %.3f  max %.3f\n", num(fm, "p50"), num(fm, "p99"), num(fm, "max"));
  o += fmt("%-10s %9s %9s %9s %9s\n", "stage ms", "p50", "p99", "max", "overruns");
  const ojson& stages = field(st, "stages");
  if (stages.is_object()) {
    for (const auto& [name, s] : stages.items())
      o += fmt("  %-8s %9.3f %9.3f %9.3f %9llu\n", name.c_str(), num(s, "p50"), num(s, "p99"), num(s, "max"),
               count(s, "overruns"));
  }
  o += fmt("alloc/frame %.3f  tracker budget cuts %llu\n", num(st, "allocations_per_frame"),
           count(st, "tracker_budget_cuts"));
  o += fmt("people %llu  clients %llu connected (max %llu), %llu updates dropped, %llu refused, %llu silent closed\n",
           count(st, "people"), count(cl, "connected"), count(cl, "max"), count(cl, "dropped_updates"),
           count(cl, "refused"), count(cl, "evicted") + count(cl, "idle_closed"));
  const ojson& det = field(st, "detection");
  if (det.is_object()) {
    const ojson& t = field(det, "totals");
    if (field(det, "enabled") != ojson(true)) {
      o += "detection  off\n";
    } else {
      o += fmt("detection  %s  last frame %llu faces, %llu accepted  totals: %llu faces, %llu accepted, "
               "%llu failed FST1, %llu failed FST2\n",
               foreground_text(det), count(det, "faces"), count(det, "accepted"), count(t, "faces"),
               count(t, "accepted"), count(t, "fst1"), count(t, "fst2"));
    }
  }
  const ojson& link = field(st, "link");
  if (link.is_object()) {
    if (str(link, "kind") == "none" || str(link, "kind").empty()) {
      o += "link       none\n";
    } else {
      o += fmt("link       %s %s  offered %llu  published %llu  dropped %llu  errors %llu  reconnects %llu\n",
               str(link, "kind").c_str(), str(link, "state").c_str(), count(link, "offered"), count(link, "published"),
               count(link, "dropped"), count(link, "errors"), count(link, "reconnects"));
    }
  }
  return o;
}

std::string render_detections(const ojson& d) {
  std::string o = fmt("sequence %llu  background %s  stereo density %.2f  foreground %.2f\n", count(d, "sequence"),
                      foreground_text(d), num(d, "stereo_density"), num(d, "foreground_fraction"));
  const ojson& t = field(d, "timings_ms");
  o += fmt("ms: stereo %.2f  background %.2f  faces %.2f  tests %.2f\n", num(t, "stereo"), num(t, "background"),
           num(t, "faces"), num(t, "tests"));
  const ojson& faces = field(d, "faces");
  if (!faces.is_array() || faces.empty()) return o + "no faces\n";
  o += fmt("%-20s %7s %-9s %5s %5s %5s %7s %7s %6s %7s\n", "rect", "depth_m", "outcome", "fg", "stereo", "free",
           "visible", "diff_m", "sd_m", "similar");
  for (const ojson& f : faces) {
    const ojson& r = field(f, "rect");
    const ojson& t1 = field(f, "fst1");
    const ojson& t2 = field(f, "fst2");
    o += fmt("%-20s %7.2f %-9s", fmt("%.0f,%.0f %.0fx%.0f", at(r, 0), at(r, 1), at(r, 2), at(r, 3)).c_str(),
             num(f, "depth_m"), str(f, "outcome").c_str());
    if (t1.is_object())
      o += fmt(" %5.2f %5.2f %5.2f %7.2f", num(t1, "foreground"), num(t1, "stereo"), num(t1, "non_occluded"),
               num(t1, "visible_person"));
    if (t2.is_object())
      o += fmt(" %7.2f %6.2f %7.2f", num(t2, "average_difference_m"), num(t2, "standard_deviation_m"),
               num(t2, "similar_depth"));
    o += "\n";
  }
  return o;
}

// An arm as its state's initial (d, r, e, m), "?" for a field missing.
char arm_letter(const ojson& arms, const char* side) {
  const ojson& s = field(field(arms, side), "state");
  return s.is_string() && !s.get<std::string>().empty() ? s.get<std::string>()[0] : '?';
}

std::string render_people(const ojson& people) {
  if (!people.is_array() || people.empty()) return "no people\n";
  std::string o = fmt("%4s %7s %7s %20s %11s %5s %5s %6s %4s %6s %6s %5s %5s %5s %4s %5s %5s %7s %5s %8s %11s %5s\n",
                      "id", "dist_m", "angle", "position_m (x,y,z)", "head_px", "conf", "occl", "age", "pose", "yaw",
                      "pitch", "smile", "AFF", "AS", "arms", "AD", "AI", "head", "att", "interest", "engagement", "HR");
  for (const ojson& p : people) {
    const ojson& pos = field(p, "position_m");
    const ojson& head = field(p, "head_px");
    const ojson& pose_field = field(p, "head_pose");
    const std::string pose = pose_field.is_string() ? pose_field.get<std::string>() : "";
    const ojson& arms = field(p, "arms");
    // null until the head-motion cue has compared two faces
    const ojson& motion = field(p, "head_motion");
    const std::string gesture = motion.is_object() ? str(motion, "gesture") : "-";
    o += fmt(
        "%4lld %7.2f %7.1f %20s %11s %5.2f %5.2f %6llu %4s %6.1f %6.1f %5.2f %5.2f %5.2f %4s %5.2f %5.2f %7s %5.2f %8.2f "
        "%11s %5.2f\n",
        static_cast<long long>(num(p, "id")), num(p, "distance_m"), num(p, "angle_deg"),
        fmt("%.2f,%.2f,%.2f", at(pos, 0), at(pos, 1), at(pos, 2)).c_str(),
        fmt("%.0f,%.0f", at(head, 0), at(head, 1)).c_str(), num(p, "confidence"), num(p, "occluded_fraction"),
        count(p, "age_frames"), pose.empty() ? "-" : pose.c_str(), num(p, "yaw_deg"), num(p, "pitch_deg"),
        num(p, "smile"), num(p, "average_frontal_face"), num(p, "average_smile"),
        fmt("%c/%c", arm_letter(arms, "left"), arm_letter(arms, "right")).c_str(), num(p, "attention_demand"),
        num(p, "arms_information"), gesture.c_str(), num(p, "attention"), num(p, "interest"),
        str(p, "engagement").c_str(), num(p, "human_response"));
  }
  return o;
}

std::string render_explain(const ojson& e) {
  std::string o = fmt("person %lld, frame %llu: interest %.3f, human response %.3f, attention demand %.3f\n",
                      static_cast<long long>(num(e, "id")), count(e, "sequence"), num(e, "interest"),
                      num(e, "human_response"), num(e, "attention_demand"));
  const ojson& systems = field(e, "systems");
  if (!systems.is_array()) return o;
  for (const ojson& s : systems) {
    o += str(s, "name") + ":";
    const ojson& in = field(s, "inputs");
    if (in.is_object())
      for (const auto& [k, v] : in.items()) o += fmt(" %s=%.3f", k.c_str(), v.is_number() ? v.get<double>() : 0.0);
    o += " ->";
    const ojson& out = field(s, "outputs");
    if (out.is_object())
      for (const auto& [k, v] : out.items()) o += fmt(" %s=%.3f", k.c_str(), v.is_number() ? v.get<double>() : 0.0);
    o += "\n";
    const ojson& fired = field(s, "fired");
    if (fired.is_array())
      for (const ojson& r : fired)
        o += fmt("  rule %s (%.3f): %s\n", str(r, "rule").c_str(), num(r, "strength"), str(r, "text").c_str());
  }
  return o;
}

std::string render_motion(const ojson& m) {
  const bool moving = field(m, "moving") == ojson(true);
  const ojson& fg = field(m, "foreground");
  return fmt("robot %s; last frame's foreground: %s\n", moving ? "moving" : "still",
             fg.is_string() ? fg.get<std::string>().c_str() : "?");
}

std::string render_activity(const ojson& a) {
  const ojson& name = field(a, "name");
  if (!name.is_string()) return "no activity yet\n";
  const bool active = field(a, "active").is_boolean() && field(a, "active").get<bool>();
  std::string o = fmt("activity %s: %s, %llu frames from sequence %llu%s\n", name.get<std::string>().c_str(),
                      active ? "running" : "ended", count(a, "frames"), count(a, "start_sequence"),
                      active ? "" : fmt(" to %llu", count(a, "stop_sequence")).c_str());
  if (count(a, "overflow") > 0)
    o += fmt("%llu person-frames not counted (more people than it holds)\n", count(a, "overflow"));
  o += fmt("%4s %7s %8s %6s %6s %6s %6s\n", "id", "frames", "GHR", "mean", "sd", "max", "min");
  const ojson& people = field(a, "people");
  if (people.is_array())
    for (const ojson& p : people)
      o += fmt("%4lld %7llu %8.3f %6.3f %6.3f %6.3f %6.3f\n", static_cast<long long>(num(p, "id")), count(p, "frames"),
               num(p, "ghr"), num(p, "mean"), num(p, "sd"), num(p, "max"), num(p, "min"));
  return o;
}

std::string frame_line(const ojson& f) {
  std::string o = fmt("FRAME %llu %s frame %.3f ms latency %.3f ms people %zu", count(f, "sequence"),
                      str(f, "time").c_str(), num(f, "frame_ms"), num(f, "latency_ms"),
                      field(f, "people").is_array() ? field(f, "people").size() : 0);
  if (field(f, "people").is_array()) {
    for (const ojson& p : field(f, "people"))
      o += fmt(" [#%lld %.2f m %.1f deg interest %.2f HR %.2f]", static_cast<long long>(num(p, "id")),
               num(p, "distance_m"), num(p, "angle_deg"), num(p, "interest"), num(p, "human_response"));
  }
  return o + "\n";
}

std::string status_line(const ojson& st) {
  const ojson& fr = field(st, "frames");
  std::string o = fmt("STATUS processed %llu fps %.2f frame_ms %s misses %llu dropped %llu skipped %llu",
                      count(fr, "processed"), num(st, "fps"), stage_triple(field(st, "frame_ms")).c_str(),
                      count(st, "deadline_misses"), count(fr, "dropped"), count(fr, "skipped"));
  const ojson& stages = field(st, "stages");
  if (stages.is_object())
    for (const auto& [name, s] : stages.items()) o += " " + name + " " + stage_triple(s);
  return o + fmt(" people %llu\n", count(st, "people"));
}

std::string render_watch(const std::string& socket_path, const ojson& status, const ojson& frame,
                         unsigned long long frames_seen) {
  std::string o = "rapportctl watch  " + socket_path + "  (Ctrl-C to quit)\n\n";
  if (status.is_object()) o += render_status(status);
  else o += "waiting for STATUS...\n";
  o += "\n";
  if (frame.is_object()) {
    o += fmt("last frame %llu at %s: %.3f ms, latency %.3f ms (%llu frames seen)\n", count(frame, "sequence"),
             str(frame, "time").c_str(), num(frame, "frame_ms"), num(frame, "latency_ms"), frames_seen);
    o += render_people(field(frame, "people"));
  } else {
    o += "waiting for frames...\n";
  }
  return o;
}

}  // namespace rapportctl
