// rapport-train: fits the face cues' classifiers (thesis Sec. 4.1.1 and
// 5.1.1: PCA + SVM) on a labelled face set and writes a model directory.
//   rapport-train pose|smile --set genki DIR --out DIR [--components K]
//       [--C 1,4,16] [--gamma 0.5,1,2] [--folds 5] [--seed 1]
//       [--crop 40x48] [--normalisation equalise] [--scale 1] [--no-angles]
//       [--class-point C:gamma]... [--angle-point C:gamma]...
//   rapport-train crops DIR --out DIR [--crop WxH] [--scale-x X] [--scale-y Y]
//       [--shift-y S] [--context 1.5]: crops.npy, context.npy, labels.npy for
//       the CNN trainer (tools/rapport-train/cnn)
// gamma is given in multiples of 1/K. Re-running with the same arguments
// writes the same model.
#include <cstdio>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "face_sets.hpp"
#include "train.hpp"

namespace {

using namespace rapport;
namespace lrn = rapport::perception::learning;

std::string joined(int argc, char** argv) {
  std::string s = "rapport-train";
  for (int i = 1; i < argc; ++i) s += std::string(" ") + argv[i];
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"rapport-train: fits the head-pose or smile classifier (PCA + SVM) and writes a model directory"};
  std::string task, set = "genki", data, out, crop = "40x48", norm = "equalise";
  tools::TrainOptions opt;
  float scale = 1.f;
  bool no_angles = false, no_whiten = false;
  app.add_option("task", task, "pose or smile; or crops, the faces as the daemon cuts them, for the CNN trainer")
      ->required()
      ->check(CLI::IsMember({"pose", "smile", "crops"}));
  float scale_x = 0.f, scale_y = 0.f, shift_y = 0.f, context = 1.5f;
  app.add_option("--scale-x", scale_x, "crops: the region's width in face widths (default --scale)");
  app.add_option("--scale-y", scale_y, "crops: its height in face heights (default --scale)");
  app.add_option("--shift-y", shift_y, "crops: its centre below the face's, in face heights");
  app.add_option("--context", context, "crops: context.npy covers this many times the region");
  app.add_option("--set", set, "face set layout (training needs face crops: genki or smiles)")
      ->check(CLI::IsMember({"genki", "smiles"}));
  app.add_option("data", data, "the face set's directory")->required();
  app.add_option("--out", out, "model directory to write")->required();
  app.add_option("--components", opt.components, "PCA components (default: pose 50, smile 100)");
  app.add_option("--C", opt.c, "grid of C values")->delimiter(',');
  app.add_option("--gamma", opt.gamma_scale, "grid of gamma values, in multiples of 1/components")->delimiter(',');
  std::vector<std::string> class_points, angle_points;
  app.add_option("--class-point", class_points, "C:gamma, instead of the grid for the classifier (repeatable)");
  app.add_option("--angle-point", angle_points, "C:gamma, instead of the grid for the pose regressions (repeatable)");
  app.add_option("--folds", opt.folds, "cross-validation folds")->check(CLI::Range(2, 20));
  app.add_option("--seed", opt.seed, "seed of the folds and of libsvm's probability fits");
  app.add_option("--crop", crop, "crop size WxH");
  app.add_option("--normalisation", norm, "none, equalise or standardise");
  app.add_option("--scale", scale, "the crop covers the face rectangle scaled by this (both axes)");
  app.add_option("--epsilon", opt.svr_epsilon_deg, "pose: the angle regressions' epsilon, degrees");
  app.add_flag("--no-angles", no_angles, "pose: the class only, no yaw/pitch regressions");
  app.add_flag("--no-whiten", no_whiten, "do not whiten the PCA features");
  CLI11_PARSE(app, argc, argv);

  const bool crops = task == "crops";
  if (!crops) lrn::parse_face_task(task, opt.task);
  if (std::sscanf(crop.c_str(), "%dx%d", &opt.crop.width, &opt.crop.height) != 2) {
    std::fprintf(stderr, "rapport-train: --crop: WxH expected, got '%s'\n", crop.c_str());
    return 2;
  }
  if (!lrn::parse_normalisation(norm, opt.crop.normalisation)) {
    std::fprintf(stderr, "rapport-train: --normalisation: none, equalise or standardise\n");
    return 2;
  }
  for (int which = 0; which < 2; ++which)
    for (const std::string& p : which == 0 ? class_points : angle_points) {
      double c = 0, g = 0;
      if (std::sscanf(p.c_str(), "%lf:%lf", &c, &g) != 2 || !(c > 0) || !(g > 0)) {
        std::fprintf(stderr, "rapport-train: a point is C:gamma with both positive, got '%s'\n", p.c_str());
        return 2;
      }
      (which == 0 ? opt.class_points : opt.angle_points).emplace_back(c, g);
    }
  opt.crop.scale_x = scale_x > 0.f ? scale_x : scale;
  opt.crop.scale_y = scale_y > 0.f ? scale_y : scale;
  opt.crop.shift_y = shift_y;
  opt.angles = !no_angles;
  opt.whiten = !no_whiten;
  opt.data = set + ":" + data;
  opt.command = joined(argc, argv);
  opt.progress = [](const std::string& s) { std::fprintf(stderr, "rapport-train: %s\n", s.c_str()); };
  tools::FaceSetKind kind{};
  tools::parse_face_set(set, kind);
  auto samples = tools::read_face_set(kind, data, {});
  if (!samples) {
    std::fprintf(stderr, "rapport-train: %s\n", samples.message().c_str());
    return 1;
  }
  std::fprintf(stderr, "rapport-train: %zu faces from %s\n", samples.value().size(), data.c_str());
  if (crops) {
    if (Status s = tools::export_crops(samples.value(), opt.crop, context, out); !s) {
      std::fprintf(stderr, "rapport-train: %s\n", s.message().c_str());
      return 1;
    }
    std::printf("wrote %s/crops.npy, context.npy, labels.npy\n", out.c_str());
    return 0;
  }
  tools::TrainReport report;
  auto model = tools::train_face_model(samples.value(), opt, report);
  if (!model) {
    std::fprintf(stderr, "rapport-train: %s\n", model.message().c_str());
    return 1;
  }
  std::printf("%d faces repeat another; each group stays in one fold\n", report.duplicates);
  std::printf("%-8s %-10s %-9s %-9s %-9s\n", "C", "gamma", "accuracy", "yaw_mae", "pitch_mae");
  for (const tools::GridPoint& g : report.grid)
    std::printf("%-8g %-10.5g %-9.4f %-9.3f %-9.3f\n", g.c, g.gamma, g.accuracy, g.yaw_mae, g.pitch_mae);
  const lrn::FaceManifest& m = model.value().manifest();
  std::printf("chosen: C %g gamma %.5g, %d-fold accuracy %.4f", m.c, m.gamma, m.folds, m.cv_accuracy);
  if (m.cv_yaw_mae_deg >= 0)
    std::printf(", yaw MAE %.3f deg, pitch MAE %.3f deg", m.cv_yaw_mae_deg, m.cv_pitch_mae_deg);
  std::printf("\n");
  if (Status s = model.value().save(out); !s) {
    std::fprintf(stderr, "rapport-train: %s\n", s.message().c_str());
    return 1;
  }
  std::printf("wrote %s\n", out.c_str());
  return 0;
}
