// rapport-eval: scores rapport's perception on synthetic scenarios against
// their ground truth.
//   rapport-eval detect SCENARIO... [--json] [--frames N] [--seed S]
//                [--config rapportd.toml] [--fuzzy-dir DIR] [--explain]
//   rapport-eval track SCENARIO... [--tracker flpf|pf|nummiaro|camshift|csrt|kcf]
//                [--seeds N] [--json] [--frames N] [--seed S] [--config] [--fuzzy-dir] [--trace K]
//   rapport-eval cues SCENARIO... [--json] [--frames N] [--seed S] [--config]
//                [--method cnn|pca_svm] [--model DIR]
//   rapport-eval faces --task pose|smile --set genki|cmu|smiles DIR... [--method pca_svm|cnn]
//                [--model DIR] [--json] [--dump DIR]
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cues_eval.hpp"
#include "detect_eval.hpp"
#include "faces_eval.hpp"
#include "rapport/daemon/config.hpp"
#include "track_eval.hpp"

namespace {

using namespace rapport;

// The perception settings: a rapportd.toml's [detection], [body] and
// [tracking], or the daemon's built-in defaults (with its compiled-in rule
// bases); --fuzzy-dir overrides the rule bases.
Result<daemon::Config> config_from(const std::string& config, const std::string& fuzzy_dir) {
  auto c = config.empty() ? daemon::parse_config("", "<built-in>") : daemon::load_config(config);
  if (!c) return c;
  if (!fuzzy_dir.empty()) c.value().detection.fuzzy_dir = fuzzy_dir;
  return c;
}

Result<daemon::DetectionSettings> settings_from(const std::string& config, const std::string& fuzzy_dir) {
  auto c = config_from(config, fuzzy_dir);
  if (!c) return Result<daemon::DetectionSettings>::error(c.message());
  return c.value().detection;
}

// opt: the command line's tracker, seeds, frames, scene seed and trace.
int run_track(const std::vector<std::string>& scenarios, const std::string& config, const std::string& fuzzy_dir,
              eval::TrackOptions opt, bool json) {
  auto c = config_from(config, fuzzy_dir);
  if (!c) {
    std::fprintf(stderr, "rapport-eval: %s\n", c.message().c_str());
    return 1;
  }
  opt.detection = c.value().detection;
  opt.tracking = c.value().tracking;
  const std::string& tracker = opt.tracker;
  nlohmann::ordered_json out = nlohmann::ordered_json::object();
  out["tracker"] = tracker;
  out["scenarios"] = nlohmann::ordered_json::array();
  eval::TrackRun overall;
  if (!json) eval::print_track_header(tracker);
  for (const std::string& path : scenarios) {
    auto r = eval::evaluate_track(path, opt);
    if (!r) {
      std::fprintf(stderr, "rapport-eval: %s\n", r.message().c_str());
      return 1;
    }
    const std::string name = std::filesystem::path(path).stem().string();
    if (json) {
      nlohmann::ordered_json e = nlohmann::ordered_json::object();
      e["name"] = name;
      e["file"] = path;
      e.update(eval::to_json(r.value()));
      out["scenarios"].push_back(std::move(e));
    } else {
      eval::print_track_row(name, r.value());
      std::fflush(stdout);
    }
    overall.add(r.value());
  }
  if (json) {
    out["overall"] = eval::to_json(overall);
    std::printf("%s\n", out.dump(1).c_str());
  } else {
    eval::print_track_row("overall", overall);
  }
  return 0;
}

int run_detect(const std::vector<std::string>& scenarios, const std::string& config, const std::string& fuzzy_dir,
               int frames, long long seed, bool json, bool explain) {
  auto settings = settings_from(config, fuzzy_dir);
  if (!settings) {
    std::fprintf(stderr, "rapport-eval: %s\n", settings.message().c_str());
    return 1;
  }
  eval::DetectOptions opt;
  opt.settings = settings.value();
  opt.max_frames = frames;
  opt.explain = explain;
  if (seed >= 0) opt.seed = static_cast<std::uint64_t>(seed);
  nlohmann::ordered_json out = nlohmann::ordered_json::object();
  out["scenarios"] = nlohmann::ordered_json::array();
  eval::DetectCounts overall;
  if (!json) eval::print_header();
  for (const std::string& path : scenarios) {
    auto r = eval::evaluate_detect(path, opt);
    if (!r) {
      std::fprintf(stderr, "rapport-eval: %s\n", r.message().c_str());
      return 1;
    }
    const std::string name = std::filesystem::path(path).stem().string();
    if (json) {
      auto j = eval::to_json(r.value());
      nlohmann::ordered_json e = nlohmann::ordered_json::object();
      e["name"] = name;
      e["file"] = path;
      e.update(j);
      out["scenarios"].push_back(std::move(e));
    } else {
      eval::print_table(name, r.value());
    }
    overall.add(r.value());
  }
  if (json) {
    out["overall"] = eval::to_json(overall);
    std::printf("%s\n", out.dump(1).c_str());
  } else {
    eval::print_table("overall", overall);
  }
  return 0;
}

int run_cues(const std::vector<std::string>& scenarios, const eval::CuesOptions& opt, bool json) {
  nlohmann::ordered_json out = nlohmann::ordered_json::object();
  out["face_method"] = opt.config.cues.face_method;
  out["scenarios"] = nlohmann::ordered_json::array();
  // The figure is over the scenarios with GENKI faces; procedural
  // faces are cartoons no model was trained on, shown but not summed.
  eval::CuesCounts overall;
  overall.genki_faces = true;
  if (!json) eval::print_cues_header();
  for (const std::string& path : scenarios) {
    auto r = eval::evaluate_cues(path, opt);
    if (!r) {
      std::fprintf(stderr, "rapport-eval: %s\n", r.message().c_str());
      return 1;
    }
    const std::string name = std::filesystem::path(path).stem().string();
    if (json) {
      nlohmann::ordered_json e = nlohmann::ordered_json::object();
      e["name"] = name;
      e["file"] = path;
      e.update(eval::to_json(r.value()));
      out["scenarios"].push_back(std::move(e));
    } else {
      eval::print_cues_row(name, r.value());
      std::fflush(stdout);
    }
    if (r.value().genki_faces) overall.add(r.value());
  }
  if (json) {
    out["overall_genki"] = eval::to_json(overall);
    std::printf("%s\n", out.dump(1).c_str());
  } else {
    eval::print_cues_row("overall (genki)", overall);
  }
  return 0;
}

int run_faces(const eval::FacesOptions& opt, bool json) {
  auto r = eval::evaluate_faces(opt);
  if (!r) {
    std::fprintf(stderr, "rapport-eval: %s\n", r.message().c_str());
    return 1;
  }
  if (json) {
    auto j = r.value().to_json();
    if (!r.value().model_note.empty()) j["note"] = r.value().model_note;
    std::printf("%s\n", j.dump(1).c_str());
  } else {
    eval::print_faces(opt, r.value());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"rapport-eval: score rapport's perception on synthetic scenarios"};
  app.require_subcommand(1);
  std::vector<std::string> scenarios;
  std::string config, fuzzy_dir;
  int frames = 0;
  long long seed = -1;
  bool json = false, explain = false;
  CLI::App* detect = app.add_subcommand("detect", "people detection: precision, recall, poster rejection, cost");
  detect->add_option("scenarios", scenarios, "scenario TOML files")->required()->check(CLI::ExistingFile);
  detect->add_option("--config", config, "take [detection] and [body] from this rapportd.toml")
      ->check(CLI::ExistingFile);
  detect->add_option("--fuzzy-dir", fuzzy_dir, "folder of FST1.fcl and FST2.fcl")->check(CLI::ExistingDirectory);
  detect->add_option("--frames", frames, "frames per scenario (default: its length)")->check(CLI::NonNegativeNumber);
  detect->add_option("--seed", seed, "override each scenario's seed")->check(CLI::NonNegativeNumber);
  detect->add_flag("--json", json, "one JSON object instead of the table");
  detect->add_flag("--explain", explain, "print each true face the stage rejected, with FST1/FST2's inputs (stderr)");
  std::string tracker = "flpf";
  int seeds = 30;
  CLI::App* track = app.add_subcommand("track", "people tracking: head and size RMSE, ID switches, lost frames, cost");
  track->add_option("scenarios", scenarios, "scenario TOML files")->required()->check(CLI::ExistingFile);
  track
      ->add_option("--tracker", tracker,
                   "ours: flpf, pf (the probabilistic tracker); or a baseline: nummiaro, camshift, csrt, kcf")
      ->check(CLI::IsMember({"flpf", "pf", "nummiaro", "camshift", "csrt", "kcf"}));
  track->add_option("--seeds", seeds, "tracker seeds per scenario (stochastic trackers; default 30)")
      ->check(CLI::PositiveNumber);
  track->add_option("--config", config, "take [detection], [body] and [tracking] from this rapportd.toml")
      ->check(CLI::ExistingFile);
  track->add_option("--fuzzy-dir", fuzzy_dir, "folder of the FCL rule bases")->check(CLI::ExistingDirectory);
  track->add_option("--frames", frames, "frames per scenario (default: its length)")->check(CLI::NonNegativeNumber);
  track->add_option("--seed", seed, "override each scenario's seed (sensor noise)")->check(CLI::NonNegativeNumber);
  track->add_flag("--json", json, "one JSON object instead of the table");
  int trace = -1;
  track->add_option("--trace", trace, "print, per frame, the faces, the truth and seed K's tracks on stderr")
      ->check(CLI::NonNegativeNumber);
  std::string task = "smile", set = "genki", models_dir;
  std::vector<std::string> face_dirs;
  CLI::App* faces = app.add_subcommand("faces", "head pose or smile on labelled face sets: accuracy, confusion, MAE");
  faces->add_option("--task", task, "pose or smile")->check(CLI::IsMember({"pose", "smile"}));
  faces->add_option("--set", set, "layout: genki, cmu or smiles")->check(CLI::IsMember({"genki", "cmu", "smiles"}));
  faces->add_option("dirs", face_dirs, "face set directories")->required()->check(CLI::ExistingDirectory);
  faces
      ->add_option("--model", models_dir,
                   "models directory holding face-cnn/, pose/ and smile/ (default: the built-in models)")
      ->check(CLI::ExistingDirectory);
  faces->add_flag("--json", json, "one JSON object instead of the table");
  std::string dump_dir, method = "cnn";
  faces->add_option("--method", method, "cnn (the face-cue network, the daemon's default) or pca_svm (the thesis')")
      ->check(CLI::IsMember({"pca_svm", "cnn"}));
  faces->add_option("--dump", dump_dir, "write every face crop to this directory (PNG)")->check(CLI::ExistingDirectory);
  std::string cue_method, cue_models;
  CLI::App* cues = app.add_subcommand("cues",
                                      "the face cue in the pipeline: pose class, yaw, pitch, smile vs the truth");
  cues->add_option("scenarios", scenarios, "scenario TOML files")->required()->check(CLI::ExistingFile);
  cues->add_option("--config", config, "take [detection], [body], [tracking] and [cues] from this rapportd.toml")
      ->check(CLI::ExistingFile);
  cues->add_option("--frames", frames, "frames per scenario (default: its length)")->check(CLI::NonNegativeNumber);
  cues->add_option("--seed", seed, "override each scenario's seed (sensor noise)")->check(CLI::NonNegativeNumber);
  cues->add_option("--method", cue_method, "override [cues] face_method: cnn or pca_svm")
      ->check(CLI::IsMember({"cnn", "pca_svm"}));
  cues->add_option("--model", cue_models, "override [cues] models_dir")->check(CLI::ExistingDirectory);
  cues->add_flag("--json", json, "one JSON object instead of the table");
  cues->add_flag("--explain", explain,
                 "print each frame whose top person by HR is not the oracle's, with both sides' inputs (stderr)");
  CLI11_PARSE(app, argc, argv);
  if (*cues) {
    auto c = config_from(config, fuzzy_dir);
    if (!c) {
      std::fprintf(stderr, "rapport-eval: %s\n", c.message().c_str());
      return 1;
    }
    eval::CuesOptions opt;
    opt.config = c.value();
    if (!cue_method.empty()) opt.config.cues.face_method = cue_method;
    if (!cue_models.empty()) opt.config.cues.models_dir = cue_models;
    opt.max_frames = frames;
    opt.explain = explain;
    if (seed >= 0) opt.seed = static_cast<std::uint64_t>(seed);
    return run_cues(scenarios, opt, json);
  }
  if (*faces) {
    eval::FacesOptions opt;
    rapport::perception::learning::parse_face_task(task, opt.task);
    rapport::tools::parse_face_set(set, opt.set);
    opt.dirs = face_dirs;
    opt.models_dir = models_dir;
    opt.dump_dir = dump_dir;
    rapport::perception::learning::parse_face_method(method, opt.method);
    return run_faces(opt, json);
  }
  if (*detect) return run_detect(scenarios, config, fuzzy_dir, frames, seed, json, explain);
  if (*track) {
    eval::TrackOptions opt;
    opt.tracker = tracker;
    opt.seeds = seeds;
    opt.max_frames = frames;
    if (seed >= 0) opt.scene_seed = static_cast<std::uint64_t>(seed);
    opt.trace_seed = trace;
    return run_track(scenarios, config, fuzzy_dir, opt, json);
  }
  return 2;
}
