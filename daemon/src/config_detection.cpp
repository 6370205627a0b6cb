// [detection], [body], [tracking] and [cues] of rapportd.toml.
#include <filesystem>

#include "config_section.hpp"
#include "rapport/perception/learning/face_estimator.hpp"

namespace rapport::daemon::detail {

namespace {

// A path from the file: relative to the file's folder, so a configuration
// and the rule bases beside it move together.
std::string resolve(const std::string& origin, const std::string& path) {
  namespace fs = std::filesystem;
  if (path.empty() || fs::path(path).is_absolute() || origin.empty() || origin.front() == '<') return path;
  return (fs::path(origin).parent_path() / path).lexically_normal().string();
}

}  // namespace

std::string read_detection(const toml::table& root, const std::string& origin, Config& c) {
  DetectionSettings& d = c.detection;
  perception::DetectionConfig& p = d.perception;
  std::string err;
  {
    Section s(root, "detection", origin);
    s.get("enabled", d.enabled);
    std::string dir;
    s.get("fuzzy_dir", dir);
    if (!dir.empty()) d.fuzzy_dir = resolve(origin, dir);
    std::string cascade;
    s.get("cascade", cascade);
    if (!cascade.empty()) p.faces.cascade_path = resolve(origin, cascade);
    const int m = s.get_choice("matcher", {"sad", "bm", "sgbm"});
    if (m >= 0) {
      const perception::StereoConfig::Matcher ms[] = {perception::StereoConfig::Matcher::Sad,
                                                      perception::StereoConfig::Matcher::BlockMatching,
                                                      perception::StereoConfig::Matcher::SemiGlobal};
      p.stereo.matcher = ms[m];
    }
    s.get_in("num_disparities", p.stereo.num_disparities, 16, 256);
    s.get_in("block_size", p.stereo.block_size, 3, 31);
    s.get_in("uniqueness_ratio", p.stereo.uniqueness_ratio, 0, 100);
    s.get_in("texture_threshold", p.stereo.texture_threshold, 0, 10000);
    s.get_in("background_frames", p.background.learn_frames, 1, 10000);
    s.get_in("scale_factor", p.faces.scale_factor, 1.01, 2.0);
    s.get_in("min_neighbours", p.faces.min_neighbours, 0, 100);
    s.get_in("min_distance_m", p.faces.min_distance_m, 0.2, 20.0);
    s.get_in("max_distance_m", p.faces.max_distance_m, 0.2, 20.0);
    s.get("depth_gate", p.faces.depth_gate);
    s.get_in("width_tolerance", p.faces.width_tolerance, 0.0, 0.99);
    s.get_in("max_windows", p.faces.max_windows, 0, 10000000);
    s.get_in("background_face_windows", p.background_face_windows, 0, 10000000);
    s.get("upscale_small_faces", p.faces.upscale_small_faces);
    s.get_in("camera_height_m", p.faces.camera_height_m, 0.0, 10.0);
    s.get_in("face_height_min_m", p.faces.face_height_min_m, 0.0, 5.0);
    s.get_in("face_height_max_m", p.faces.face_height_max_m, 0.0, 5.0);
    s.get_in("alpha1", p.alpha1, 0.0, 1.0);
    s.get_in("alpha2", p.alpha2, 0.0, 1.0);
    s.get_in("dist_new_face_m", p.dist_new_face_m, 0.0, 5.0);
    s.get_in("silhouette_depth_tolerance_m", p.silhouette.depth_tolerance_m, 0.0, 3.0);
    s.get_in("moving_near_m", p.moving_near_m, 0.5, 20.0);
    s.get_in("moving_floor_m", p.moving_floor_m, 0.0, 1.0);
    err = s.finish();
  }
  if (err.empty()) {
    Section s(root, "body", origin);
    s.get_in("head_width_m", p.body.head_width_m, 0.05, 1.0);
    s.get_in("head_height_m", p.body.head_height_m, 0.05, 1.0);
    s.get_in("torso_width_m", p.body.torso_width_m, 0.1, 2.0);
    s.get_in("torso_height_m", p.body.torso_height_m, 0.1, 2.0);
    s.get_in("head_to_torso_m", p.body.head_to_torso_m, 0.1, 2.0);
    err = s.finish();
  }
  if (err.empty() && p.faces.min_distance_m >= p.faces.max_distance_m)
    err = located(root, origin, "[detection] min_distance_m must be below max_distance_m");
  return err;
}

std::string read_tracking(const toml::table& root, const std::string& origin, Config& c) {
  perception::TrackingConfig& t = c.tracking.perception;
  t.flpf.body = c.detection.perception.body;  // one body model for detection and tracking
  Section s(root, "tracking", origin);
  s.get("enabled", c.tracking.enabled);
  const int method = s.get_choice("method", {"flpf", "probabilistic"});
  if (method >= 0)
    t.method = method == 0 ? perception::TrackingConfig::Method::Flpf
                           : perception::TrackingConfig::Method::Probabilistic;
  s.get_in("max_people", t.max_people, 1, perception::TrackingConfig::kMaxTracks);
  s.get_in("lose_after_frames", t.lose_after_frames, 1, 10000);
  s.get_in("support_weight", t.support_weight, 0.0, 1.0);
  s.get_in("particles", t.flpf.particles, 1, perception::FlpfConfig::kMaxParticles);
  t.probabilistic.particles = t.flpf.particles;
  s.get_in("sigma_px", t.flpf.sigma_px, 0.1, 200.0);
  s.get_in("beta_px", t.flpf.beta_px, 0.0, 200.0);
  s.get_in("gamma", t.flpf.gamma, 0.0, 1.0);
  s.get_in("beta_face_widths", t.flpf.beta_face_widths, 0.0, 4.0);
  s.get_in("shortcut_max_dz_m", t.flpf.shortcut_max_dz_m, 0.0, 5.0);
  s.get_in("silhouette_weight", t.flpf.silhouette_weight, 0.0, 1.0);
  s.get_in("depth_gate_m", t.flpf.depth_gate_m, 0.0, 5.0);
  s.get_in("duplicate_m", t.duplicate_m, 0.0, 5.0);
  std::string err = s.finish();
  // Tracks start on detected faces: without detection, tracking is off, and
  // asking for it explicitly is an error rather than a silent no-op.
  const toml::table* tt = root["tracking"].as_table();
  const bool asked = tt && tt->contains("enabled") && c.tracking.enabled;
  if (err.empty() && asked && !c.detection.enabled)
    err = origin + ": [tracking] enabled = true needs [detection] enabled = true (tracks start on detected faces)";
  if (!c.detection.enabled) c.tracking.enabled = false;
  return err;
}

std::string read_cues(const toml::table& root, const std::string& origin, Config& c) {
  Section s(root, "cues", origin);
  std::string dir;
  s.get("models_dir", dir);
  if (!dir.empty()) c.cues.models_dir = resolve(origin, dir);
  perception::learning::FaceMethod method{};
  if (s.get("face_method", c.cues.face_method) && !perception::learning::parse_face_method(c.cues.face_method, method))
    s.fail("face_method", "must be \"cnn\" or \"pca_svm\"");
  // 1 would freeze the first value for ever.
  s.get_in("attention_alpha", c.cues.smoothing.attention_alpha, 0.0, 0.99);
  s.get_in("arms_delta", c.cues.smoothing.arms_delta, 0.0, 0.99);
  s.get_in("head_motion_alpha", c.cues.smoothing.head_motion_alpha, 0.0, 0.99);
  s.get("gate_on_interest", c.cues.gate_on_interest);
  return s.finish();
}

}  // namespace rapport::daemon::detail
