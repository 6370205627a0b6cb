#include "rapport/drivers/camera/synthetic/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <toml++/toml.h>

#include "rapport/hal/text_file.hpp"

namespace rapport::drivers::synthetic {

hal::StereoCalibration CameraSpec::calibration() const {
  return hal::StereoCalibration::ideal({width, height}, focal(), baseline_m);
}

int Scenario::frame_count() const noexcept {
  if (frames > 0) return frames;
  return std::max(1, static_cast<int>(std::lround(duration_s * fps)));
}

double Scenario::time_of(std::uint64_t index) const noexcept {
  const auto n = static_cast<std::uint64_t>(frame_count());
  if (loop) index %= n;  // wrap on the integer index: no drift after days
  return static_cast<double>(index) / fps;
}

double sample(const std::vector<Key<double>>& keys, double t, double fallback) noexcept {
  if (keys.empty()) return fallback;
  if (t <= keys.front().t) return keys.front().v;
  if (t >= keys.back().t) return keys.back().v;
  const auto it = std::upper_bound(keys.begin(), keys.end(), t, [](double x, const Key<double>& k) { return x < k.t; });
  const Key<double>& b = *it;
  const Key<double>& a = *(it - 1);
  const double w = b.t > a.t ? (t - a.t) / (b.t - a.t) : 1.0;
  return a.v + (b.v - a.v) * w;
}

double sample_rate(const std::vector<Key<double>>& keys, double t) noexcept {
  if (keys.size() < 2 || t < keys.front().t || t >= keys.back().t) return 0.0;
  const auto it = std::upper_bound(keys.begin(), keys.end(), t, [](double x, const Key<double>& k) { return x < k.t; });
  const Key<double>& b = *it;
  const Key<double>& a = *(it - 1);
  return (b.v - a.v) / (b.t - a.t);  // key times strictly increase: b.t > a.t
}

cv::Point2d sample(const std::vector<Key<cv::Point2d>>& keys, double t, cv::Point2d fallback) noexcept {
  if (keys.empty()) return fallback;
  if (t <= keys.front().t) return keys.front().v;
  if (t >= keys.back().t) return keys.back().v;
  const auto it = std::upper_bound(keys.begin(), keys.end(), t,
                                   [](double x, const Key<cv::Point2d>& k) { return x < k.t; });
  const Key<cv::Point2d>& b = *it;
  const Key<cv::Point2d>& a = *(it - 1);
  const double w = b.t > a.t ? (t - a.t) / (b.t - a.t) : 1.0;
  return a.v + (b.v - a.v) * w;
}

namespace {

// Reads typed values out of toml++ tables, keeping the first error as
// "<file>: <key path>: <reason>".
struct Parser {
  std::string file, base_dir, error;

  bool fail(const std::string& key, const std::string& why) {
    if (error.empty()) error = file + ": " + key + ": " + why;
    return false;
  }
  static std::string join(const std::string& where, std::string_view key) {
    return where.empty() ? std::string(key) : where + "." + std::string(key);
  }
  bool known(const toml::table& t, const std::string& where, std::initializer_list<std::string_view> allowed) {
    for (const auto& [k, v] : t) {
      if (std::find(allowed.begin(), allowed.end(), k.str()) == allowed.end())
        return fail(join(where, k.str()), "unknown key");
    }
    return true;
  }
  bool num(const toml::node& n, const std::string& key, double& out, double lo, double hi) {
    if (!n.is_number()) return fail(key, std::string("expected a number, got ") + type_name(n));
    const double v = n.value<double>().value_or(0.0);
    if (!(v >= lo && v <= hi)) {
      std::ostringstream os;
      os << "value " << v << " outside [" << lo << ", " << hi << "]";
      return fail(key, os.str());
    }
    out = v;
    return true;
  }
  bool num(const toml::table& t, const std::string& where, std::string_view k, double& out, double lo, double hi) {
    const toml::node* n = t.get(k);
    return !n || num(*n, join(where, k), out, lo, hi);
  }
  bool integer(const toml::table& t, const std::string& where, std::string_view k, int& out, int lo, int hi) {
    const toml::node* n = t.get(k);
    if (!n) return true;
    if (!n->is_integer()) return fail(join(where, k), std::string("expected an integer, got ") + type_name(*n));
    const auto v = n->value<std::int64_t>().value_or(0);
    if (v < lo || v > hi)
      return fail(join(where, k),
                  "value " + std::to_string(v) + " outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    out = static_cast<int>(v);
    return true;
  }
  bool boolean(const toml::node& n, const std::string& key, bool& out) {
    if (!n.is_boolean()) return fail(key, std::string("expected true or false, got ") + type_name(n));
    out = n.value<bool>().value_or(false);
    return true;
  }
  bool boolean(const toml::table& t, const std::string& where, std::string_view k, bool& out) {
    const toml::node* n = t.get(k);
    return !n || boolean(*n, join(where, k), out);
  }
  bool string(const toml::node& n, const std::string& key, std::string& out) {
    if (!n.is_string()) return fail(key, std::string("expected a string, got ") + type_name(n));
    out = n.value<std::string>().value_or("");
    return true;
  }
  bool string(const toml::table& t, const std::string& where, std::string_view k, std::string& out) {
    const toml::node* n = t.get(k);
    return !n || string(*n, join(where, k), out);
  }
  // A fixed-length numeric array.
  bool numbers(const toml::table& t, const std::string& where, std::string_view k, double* out, std::size_t count,
               double lo, double hi) {
    const toml::node* n = t.get(k);
    if (!n) return true;
    const std::string key = join(where, k);
    const toml::array* a = n->as_array();
    if (!a || a->size() != count) return fail(key, "expected an array of " + std::to_string(count) + " numbers");
    for (std::size_t i = 0; i < count; ++i)
      if (!num((*a)[i], key + "[" + std::to_string(i) + "]", out[i], lo, hi)) return false;
    return true;
  }
  bool color(const toml::table& t, const std::string& where, std::string_view k, cv::Vec3f& bgr) {
    double rgb[3] = {static_cast<double>(bgr[2]), static_cast<double>(bgr[1]), static_cast<double>(bgr[0])};
    if (!numbers(t, where, k, rgb, 3, 0, 255)) return false;
    bgr = cv::Vec3f(static_cast<float>(rgb[2]), static_cast<float>(rgb[1]), static_cast<float>(rgb[0]));
    return true;
  }
  // A schedule: [[t, value], ...] with strictly increasing t; `conv` reads one value.
  template <typename T, typename Conv>
  bool keys(const toml::table& t, const std::string& where, std::string_view k, std::vector<Key<T>>& out,
            std::size_t width, Conv conv) {
    const toml::node* n = t.get(k);
    if (!n) return true;
    const std::string key = join(where, k);
    const toml::array* a = n->as_array();
    if (!a) return fail(key, "expected an array of [time, value] keys");
    out.clear();
    for (std::size_t i = 0; i < a->size(); ++i) {
      const std::string ki = key + "[" + std::to_string(i) + "]";
      const toml::array* e = (*a)[i].as_array();
      if (!e || e->size() != width)
        return fail(ki, "expected [time, " +
                            std::string(width == 3   ? "x, z"
                                        : width == 7 ? "x, y, z, yaw, pitch, roll"
                                                     : "value") +
                            "]");
      Key<T> kv;
      if (!num((*e)[0], ki + "[0]", kv.t, 0, 1e9)) return false;
      if (!out.empty() && !(kv.t > out.back().t)) return fail(ki, "key times must increase");
      if (!conv(*e, ki, kv.v)) return false;
      out.push_back(kv);
    }
    return true;
  }
  std::string resolve(const std::string& p) const {
    if (p.empty() || std::filesystem::path(p).is_absolute()) return p;
    return (std::filesystem::path(base_dir) / p).lexically_normal().string();
  }
  static const char* type_name(const toml::node& n) {
    switch (n.type()) {
      case toml::node_type::string: return "a string";
      case toml::node_type::integer: return "an integer";
      case toml::node_type::floating_point: return "a float";
      case toml::node_type::boolean: return "a boolean";
      case toml::node_type::array: return "an array";
      case toml::node_type::table: return "a table";
      default: return "a date/time";
    }
  }
};

template <typename E, std::size_t N>
bool parse_enum(Parser& p, const toml::node& n, const std::string& key, E& out,
                const std::pair<std::string_view, E> (&names)[N]) {
  std::string s;
  if (!p.string(n, key, s)) return false;
  for (const auto& [name, value] : names) {
    if (s == name) {
      out = value;
      return true;
    }
  }
  std::string list;
  for (const auto& [name, value] : names) list += (list.empty() ? "" : ", ") + std::string(name);
  return p.fail(key, "unknown value '" + s + "' (expected one of: " + list + ")");
}

constexpr std::pair<std::string_view, hal::ArmState> kArms[] = {{"down", hal::ArmState::Down},
                                                                {"raised", hal::ArmState::Raised},
                                                                {"extended", hal::ArmState::Extended},
                                                                {"waving", hal::ArmState::Waving}};
constexpr std::pair<std::string_view, hal::HeadMotion> kMotions[] = {
    {"none", hal::HeadMotion::None}, {"nod", hal::HeadMotion::Nod}, {"shake", hal::HeadMotion::Shake}};
constexpr std::pair<std::string_view, Wall> kWalls[] = {
    {"back", Wall::Back}, {"left", Wall::Left}, {"right", Wall::Right}};
constexpr std::pair<std::string_view, PosterKind> kPosters[] = {
    {"skin", PosterKind::Skin}, {"face", PosterKind::Face}, {"pattern", PosterKind::Pattern}};
constexpr std::pair<std::string_view, FaceSource> kFaceSources[] = {{"procedural", FaceSource::Procedural},
                                                                    {"genki", FaceSource::Genki}};

const toml::table* subtable(Parser& p, const toml::table& root, std::string_view k, bool& ok) {
  const toml::node* n = root.get(k);
  if (!n) return nullptr;
  if (!n->is_table()) ok = p.fail(std::string(k), "expected a table");
  return n->as_table();
}

bool parse_person(Parser& p, const toml::table& t, const std::string& w, PersonSpec& ps) {
  if (!p.known(t, w,
               {"id", "head_height_m", "skin_tone", "hair_color", "shirt_color", "trousers_color", "path", "trajectory",
                "yaw", "pitch", "motion", "smile", "left_arm", "right_arm"}))
    return false;
  if (!p.integer(t, w, "id", ps.id, 0, 1 << 30) || !p.num(t, w, "head_height_m", ps.head_height_m, 0.8, 2.2) ||
      !p.integer(t, w, "skin_tone", ps.skin_tone, 0, 5) || !p.color(t, w, "hair_color", ps.hair_bgr) ||
      !p.color(t, w, "shirt_color", ps.shirt_bgr) || !p.color(t, w, "trousers_color", ps.trousers_bgr))
    return false;
  auto number = [&p](const toml::array& e, const std::string& k, double& v) {
    return p.num(e[1], k + "[1]", v, -1e6, 1e6);
  };
  auto point = [&p](const toml::array& e, const std::string& k, cv::Point2d& v) {
    return p.num(e[1], k + "[1]", v.x, -100, 100) && p.num(e[2], k + "[2]", v.y, -100, 100);
  };
  auto arm = [&p](const toml::array& e, const std::string& k, hal::ArmState& v) {
    return parse_enum(p, e[1], k + "[1]", v, kArms);
  };
  auto motion = [&p](const toml::array& e, const std::string& k, hal::HeadMotion& v) {
    return parse_enum(p, e[1], k + "[1]", v, kMotions);
  };
  auto flag = [&p](const toml::array& e, const std::string& k, bool& v) { return p.boolean(e[1], k + "[1]", v); };
  if (!p.keys(t, w, "path", ps.path, 3, point) || !p.keys(t, w, "yaw", ps.yaw_deg, 2, number) ||
      !p.keys(t, w, "pitch", ps.pitch_deg, 2, number) || !p.keys(t, w, "motion", ps.motion, 2, motion) ||
      !p.keys(t, w, "smile", ps.smile, 2, flag) || !p.keys(t, w, "left_arm", ps.left_arm, 2, arm) ||
      !p.keys(t, w, "right_arm", ps.right_arm, 2, arm))
    return false;
  if (const toml::node* n = t.get("trajectory")) {
    const std::string tw = w + ".trajectory";
    const toml::table* tt = n->as_table();
    if (!tt) return p.fail(tw, "expected a table");
    if (!ps.path.empty()) return p.fail(tw, "give either path or trajectory, not both");
    if (!p.known(*tt, tw, {"file", "id", "origin", "scale", "rotate_deg", "time_offset_s", "frame_rate"})) return false;
    TrajectorySpec ts;
    double origin[2] = {ts.origin_x, ts.origin_z};
    if (!tt->get("file")) return p.fail(tw + ".file", "missing");
    if (!tt->get("id")) return p.fail(tw + ".id", "missing");
    if (!p.string(*tt, tw, "file", ts.file) || !p.integer(*tt, tw, "id", ts.pedestrian, 0, 1 << 30) ||
        !p.numbers(*tt, tw, "origin", origin, 2, -100, 100) || !p.num(*tt, tw, "scale", ts.scale, 0.01, 100) ||
        !p.num(*tt, tw, "rotate_deg", ts.rotate_deg, -360, 360) ||
        !p.num(*tt, tw, "time_offset_s", ts.time_offset_s, -1e6, 1e6) ||
        !p.num(*tt, tw, "frame_rate", ts.frame_rate, 0.1, 1000))
      return false;
    ts.origin_x = origin[0];
    ts.origin_z = origin[1];
    ts.file = p.resolve(ts.file);
    auto path = load_trajectory(ts);
    if (!path) return p.fail(tw, path.message());
    ps.path = std::move(path.value());
    ps.trajectory = ts;
  }
  if (ps.path.empty()) return p.fail(w, "a person needs a path or a trajectory");
  return true;
}

}  // namespace

Result<std::vector<Key<cv::Point2d>>> load_trajectory(const TrajectorySpec& spec) {
  using R = Result<std::vector<Key<cv::Point2d>>>;
  std::ifstream in(spec.file);
  if (!in) return R::error("cannot open trajectory file '" + spec.file + "'");
  struct Row {
    double frame, x, y;
  };
  std::vector<Row> rows;
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    std::istringstream ss(line);
    double v[8];
    int k = 0;
    while (k < 8 && ss >> v[k]) ++k;
    if (k == 0) continue;
    if (k < 8) return R::error(spec.file + ":" + std::to_string(lineno) + ": expected 8 columns");
    if (static_cast<int>(std::lround(v[1])) == spec.pedestrian) rows.push_back({v[0], v[2], v[4]});
  }
  if (rows.size() < 2)
    return R::error(spec.file + ": pedestrian " + std::to_string(spec.pedestrian) + " has fewer than 2 samples");
  std::sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) { return a.frame < b.frame; });
  double mx = 0, my = 0;
  for (const Row& r : rows) {
    mx += r.x;
    my += r.y;
  }
  mx /= static_cast<double>(rows.size());
  my /= static_cast<double>(rows.size());
  const double c = std::cos(spec.rotate_deg * M_PI / 180), s = std::sin(spec.rotate_deg * M_PI / 180);
  std::vector<Key<cv::Point2d>> out;
  for (const Row& r : rows) {
    const double dx = r.x - mx, dy = r.y - my;
    const double t = (r.frame - rows.front().frame) / spec.frame_rate + spec.time_offset_s;
    if (!out.empty() && !(t > out.back().t)) continue;  // duplicate frames
    out.push_back({t,
                   {spec.origin_x + spec.scale * (c * dx - s * dy), spec.origin_z + spec.scale * (s * dx + c * dy)}});
  }
  return out;
}

Result<Scenario> parse_scenario(std::string_view text, const std::string& source_name, const std::string& base_dir) {
  Parser p{source_name, base_dir, {}};
  toml::table root;
  try {
    root = toml::parse(text, source_name);
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << source_name << ":" << e.source().begin.line << ":" << e.source().begin.column << ": " << e.description();
    return Result<Scenario>::error(os.str());
  }
  Scenario sc;
  sc.source = source_name;
  bool ok = p.known(root, "",
                    {"scenario", "camera", "room", "lighting", "faces", "furniture", "poster", "board", "person",
                     "activity"});
  if (const toml::table* t = subtable(p, root, "scenario", ok); ok && t) {
    double seed = static_cast<double>(sc.seed);
    ok = p.known(*t, "scenario", {"name", "fps", "duration_s", "frames", "loop", "seed"}) &&
         p.string(*t, "scenario", "name", sc.name) && p.num(*t, "scenario", "fps", sc.fps, 0.1, 1000) &&
         p.num(*t, "scenario", "duration_s", sc.duration_s, 0.01, 1e7) &&
         p.integer(*t, "scenario", "frames", sc.frames, 0, 1 << 30) && p.boolean(*t, "scenario", "loop", sc.loop);
    if (ok && t->get("seed")) {
      ok = t->get("seed")->is_integer() ? p.num(*t, "scenario", "seed", seed, 0, 9e15)
                                        : p.fail("scenario.seed", "expected an integer");
      sc.seed = static_cast<std::uint64_t>(seed);
    }
  }
  if (const toml::table* t = subtable(p, root, "camera", ok); ok && t) {
    CameraSpec& c = sc.camera;
    // Within +-90 degrees every ray still meets a wall, the floor or the
    // ceiling: the room has no wall behind the camera.
    auto pan = [&p](const toml::array& e, const std::string& k, double& v) {
      return p.num(e[1], k + "[1]", v, -90, 90);
    };
    ok = p.known(*t, "camera", {"width", "height", "focal_px", "baseline_m", "height_m", "noise_sigma", "pan"}) &&
         p.integer(*t, "camera", "width", c.width, 16, 4096) && p.integer(*t, "camera", "height", c.height, 16, 4096) &&
         p.num(*t, "camera", "focal_px", c.focal_px, 1, 1e5) &&
         p.num(*t, "camera", "baseline_m", c.baseline_m, 0.001, 10) &&
         p.num(*t, "camera", "height_m", c.height_m, 0.05, 10) &&
         p.num(*t, "camera", "noise_sigma", c.noise_sigma, 0, 50) && p.keys(*t, "camera", "pan", c.pan_deg, 2, pan);
  }
  if (const toml::table* t = subtable(p, root, "room", ok); ok && t) {
    RoomSpec& r = sc.room;
    ok = p.known(*t, "room",
                 {"width_m", "depth_m", "height_m", "wall_color", "floor_color", "ceiling_color",
                  "texture_contrast"}) &&
         p.num(*t, "room", "width_m", r.width_m, 0.5, 100) && p.num(*t, "room", "depth_m", r.depth_m, 0.5, 100) &&
         p.num(*t, "room", "height_m", r.height_m, 0.5, 20) && p.color(*t, "room", "wall_color", r.wall_bgr) &&
         p.color(*t, "room", "floor_color", r.floor_bgr) && p.color(*t, "room", "ceiling_color", r.ceiling_bgr) &&
         p.num(*t, "room", "texture_contrast", r.texture_contrast, 0, 2);
    if (ok && sc.camera.height_m >= r.height_m) ok = p.fail("camera.height_m", "camera must be below the ceiling");
  }
  if (const toml::table* t = subtable(p, root, "lighting", ok); ok && t) {
    auto gain = [&p](const toml::array& e, const std::string& k, double& v) {
      return p.num(e[1], k + "[1]", v, 0, 10);
    };
    ok = p.known(*t, "lighting", {"ambient", "diffuse", "gain"}) &&
         p.num(*t, "lighting", "ambient", sc.lighting.ambient, 0, 2) &&
         p.num(*t, "lighting", "diffuse", sc.lighting.diffuse, 0, 2) &&
         p.keys(*t, "lighting", "gain", sc.lighting.gain, 2, gain);
  }
  if (const toml::table* t = subtable(p, root, "faces", ok); ok && t) {
    ok = p.known(*t, "faces", {"source", "dir"}) && p.string(*t, "faces", "dir", sc.faces.dir);
    if (ok && t->get("source")) ok = parse_enum(p, *t->get("source"), "faces.source", sc.faces.source, kFaceSources);
    sc.faces.dir = p.resolve(sc.faces.dir);
    if (ok && sc.faces.source == FaceSource::Genki && !std::filesystem::exists(sc.faces.dir + "/labels.csv"))
      ok = p.fail("faces.dir", "no labels.csv in '" + sc.faces.dir + "'");
  }
  auto tables = [&](std::string_view k, auto&& each) {
    const toml::node* n = root.get(k);
    if (!ok || !n) return;
    const toml::array* a = n->as_array();
    if (!a || !a->is_array_of_tables()) {
      ok = p.fail(std::string(k), "expected an array of tables ([[" + std::string(k) + "]])");
      return;
    }
    for (std::size_t i = 0; ok && i < a->size(); ++i)
      ok = each(*(*a)[i].as_table(), std::string(k) + "[" + std::to_string(i) + "]");
  };
  tables("furniture", [&](const toml::table& t, const std::string& w) {
    BoxSpec b;
    double c[2] = {b.x, b.z}, s[3] = {b.width, b.height, b.depth};
    const bool r = p.known(t, w, {"center", "size", "bottom", "color"}) && p.numbers(t, w, "center", c, 2, -100, 100) &&
                   p.numbers(t, w, "size", s, 3, 0.01, 100) && p.num(t, w, "bottom", b.bottom, 0, 10) &&
                   p.color(t, w, "color", b.bgr);
    b.x = c[0];
    b.z = c[1];
    b.width = s[0];
    b.height = s[1];
    b.depth = s[2];
    sc.furniture.push_back(b);
    return r;
  });
  tables("poster", [&](const toml::table& t, const std::string& w) {
    PosterSpec po;
    double c[2] = {po.u, po.y}, s[2] = {po.width, po.height};
    bool r = p.known(t, w, {"wall", "center", "size", "kind", "skin_tone", "smile", "face_source", "color"}) &&
             p.numbers(t, w, "center", c, 2, -100, 100) && p.numbers(t, w, "size", s, 2, 0.01, 100) &&
             p.integer(t, w, "skin_tone", po.skin_tone, 0, 5) && p.boolean(t, w, "smile", po.smile) &&
             p.color(t, w, "color", po.bgr);
    if (r && t.get("wall")) r = parse_enum(p, *t.get("wall"), w + ".wall", po.wall, kWalls);
    if (r && t.get("kind")) r = parse_enum(p, *t.get("kind"), w + ".kind", po.kind, kPosters);
    if (r && t.get("face_source")) {
      FaceSource fs{};
      r = parse_enum(p, *t.get("face_source"), w + ".face_source", fs, kFaceSources);
      po.face_source = fs;
      if (r && fs == FaceSource::Genki && !std::filesystem::exists(sc.faces.dir + "/labels.csv"))
        r = p.fail(w + ".face_source", "genki faces need [faces] dir with labels.csv (have '" + sc.faces.dir + "')");
    }
    po.u = c[0];
    po.y = c[1];
    po.width = s[0];
    po.height = s[1];
    sc.posters.push_back(po);
    return r;
  });
  tables("board", [&](const toml::table& t, const std::string& w) {
    BoardSpec bd;
    double squares[2] = {static_cast<double>(bd.cols), static_cast<double>(bd.rows)};
    auto pose = [&p](const toml::array& e, const std::string& k, BoardPose& v) {
      double x[6] = {};
      for (std::size_t i = 0; i < 6; ++i) {
        const double lim = i < 3 ? 100 : 180;
        if (!p.num(e[i + 1], k + "[" + std::to_string(i + 1) + "]", x[i], -lim, lim)) return false;
      }
      v = {{x[0], x[1], x[2]}, x[3], x[4], x[5]};
      return true;
    };
    bool r = p.known(t, w, {"squares", "square_m", "pose"}) && p.numbers(t, w, "squares", squares, 2, 3, 40) &&
             p.num(t, w, "square_m", bd.square_m, 0.005, 0.5) && p.keys(t, w, "pose", bd.pose, 7, pose);
    if (r && (squares[0] != std::floor(squares[0]) || squares[1] != std::floor(squares[1])))
      r = p.fail(w + ".squares", "expected whole numbers of squares");
    if (r && bd.pose.empty()) r = p.fail(w + ".pose", "a board needs at least one [t, x, y, z, yaw, pitch, roll] key");
    bd.cols = static_cast<int>(squares[0]);
    bd.rows = static_cast<int>(squares[1]);
    sc.boards.push_back(bd);
    return r;
  });
  if (ok && sc.furniture.size() > 64) ok = p.fail("furniture", "at most 64 boxes");
  if (ok && sc.boards.size() > 4) ok = p.fail("board", "at most 4 boards");
  if (ok && sc.posters.size() > 32) ok = p.fail("poster", "at most 32 posters");
  std::set<int> ids;
  tables("person", [&](const toml::table& t, const std::string& w) {
    PersonSpec ps;
    ps.id = static_cast<int>(sc.people.size()) + 1;
    if (!parse_person(p, t, w, ps)) return false;
    if (!ids.insert(ps.id).second) return p.fail(w + ".id", "duplicate id " + std::to_string(ps.id));
    if (sc.people.size() >= static_cast<std::size_t>(hal::kMaxTruthPeople))
      return p.fail(w, "at most " + std::to_string(hal::kMaxTruthPeople) + " people");
    sc.people.push_back(std::move(ps));
    return true;
  });
  tables("activity", [&](const toml::table& t, const std::string& w) {
    ActivitySpec a;
    a.start_s = a.stop_s = -1;
    if (!p.known(t, w, {"name", "start_s", "stop_s"}) || !p.string(t, w, "name", a.name) ||
        !p.num(t, w, "start_s", a.start_s, 0, 1e6) || !p.num(t, w, "stop_s", a.stop_s, 0, 1e6))
      return false;
    if (a.name.empty()) return p.fail(w + ".name", "an activity needs a name");
    if (a.start_s < 0 || a.stop_s < 0) return p.fail(w, "an activity needs start_s and stop_s");
    if (a.stop_s <= a.start_s) return p.fail(w + ".stop_s", "must be after start_s");
    sc.activities.push_back(std::move(a));
    return true;
  });
  if (!ok) return Result<Scenario>::error(p.error);
  return sc;
}

Result<Scenario> load_scenario(const std::string& path) {
  auto text = hal::read_text_file(path);
  if (!text) return text.status();
  const std::string dir = std::filesystem::absolute(path).parent_path().string();
  return parse_scenario(text.value(), path, dir);
}

Result<Scenario> default_scenario() {
  return parse_scenario(default_scenario_toml(), "<default scenario>", std::filesystem::current_path().string());
}

}  // namespace rapport::drivers::synthetic
