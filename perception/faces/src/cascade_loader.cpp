// Loader for OpenCV's new-format cascade XML/YAML (what opencv_traincascade
// writes and Debian's opencv-data ships). Start-up only: allocates freely.
#include <algorithm>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include <opencv2/core.hpp>

#include "cascade.hpp"
#include "rapport/hal/opencv_error.hpp"

namespace rapport::perception::faces {
namespace {

// OpenCV lowers every stage threshold by this before comparing, so a window
// scoring exactly the trained threshold passes; parity needs the same.
constexpr float kStageThresholdEps = 1e-5f;

Status fail(const std::string& path, const std::string& what) {
  return Status::error("face cascade '" + path + "': " + what);
}

Status read_features(const cv::FileNode& fn, const std::string& path, Cascade& c) {
  if (fn.empty() || !fn.isSeq() || fn.size() == 0) return fail(path, "no <features> sequence");
  const cv::Rect window(0, 0, c.window.width, c.window.height);
  c.features.reserve(fn.size());
  int index = 0;
  for (auto it = fn.begin(); it != fn.end(); ++it, ++index) {
    const cv::FileNode f = *it;
    const std::string where = "feature " + std::to_string(index) + ": ";
    if (!f["tilted"].empty() && static_cast<int>(f["tilted"]) != 0)
      return fail(path, where + "tilted (45 degree) Haar features are not supported; use an upright cascade "
                                "such as haarcascade_frontalface_default.xml, _alt or _alt2");
    const cv::FileNode rects = f["rects"];
    if (rects.empty() || !rects.isSeq() || rects.size() < 1 || rects.size() > 3)
      return fail(path, where + "expected 1 to 3 rects");
    HaarFeature hf;
    for (auto r = rects.begin(); r != rects.end(); ++r) {
      const cv::FileNode v = *r;
      if (!v.isSeq() || v.size() != 5) return fail(path, where + "a rect needs 'x y width height weight'");
      cv::Rect rc(static_cast<int>(v[0]), static_cast<int>(v[1]), static_cast<int>(v[2]), static_cast<int>(v[3]));
      // Out-of-window rects would read outside the integral image.
      if (rc.width <= 0 || rc.height <= 0 || (rc & window) != rc)
        return fail(path, where + "rect outside the " + std::to_string(c.window.width) + "x" +
                              std::to_string(c.window.height) + " window");
      hf.rect[hf.nrects] = rc;
      hf.weight[hf.nrects] = static_cast<float>(v[4]);
      ++hf.nrects;
    }
    c.features.push_back(hf);
  }
  return {};
}

Status read_stages(const cv::FileNode& fn, const std::string& path, Cascade& c) {
  if (fn.empty() || !fn.isSeq() || fn.size() == 0) return fail(path, "no <stages> sequence");
  const int nfeatures = static_cast<int>(c.features.size());
  int si = 0;
  for (auto it = fn.begin(); it != fn.end(); ++it, ++si) {
    const cv::FileNode s = *it;
    const std::string where = "stage " + std::to_string(si) + ": ";
    const cv::FileNode weak = s["weakClassifiers"];
    const cv::FileNode thr = s["stageThreshold"];
    if (thr.empty() || !(thr.isReal() || thr.isInt())) return fail(path, where + "missing stageThreshold");
    if (weak.empty() || !weak.isSeq() || weak.size() == 0) return fail(path, where + "no weakClassifiers");
    Stage st;
    st.threshold = static_cast<float>(s["stageThreshold"]) - kStageThresholdEps;
    st.first_weak = static_cast<int>(c.weaks.size());
    st.nweak = static_cast<int>(weak.size());
    int wi = 0;
    for (auto w = weak.begin(); w != weak.end(); ++w, ++wi) {
      const std::string wwhere = where + "weak " + std::to_string(wi) + ": ";
      const cv::FileNode in = (*w)["internalNodes"];
      const cv::FileNode lv = (*w)["leafValues"];
      if (in.empty() || !in.isSeq() || in.size() == 0 || in.size() % 4 != 0)
        return fail(path, wwhere + "internalNodes must be 'left right feature threshold' quadruples "
                                   "(categorical splits are not supported)");
      const int nnodes = static_cast<int>(in.size() / 4);
      if (lv.empty() || !lv.isSeq() || static_cast<int>(lv.size()) != nnodes + 1)
        return fail(path, wwhere + "leafValues must hold one more value than there are nodes");
      Weak wk;
      wk.first_node = static_cast<int>(c.nodes.size());
      wk.nnodes = nnodes;
      wk.first_leaf = static_cast<int>(c.leaves.size());
      for (int k = 0; k < nnodes; ++k) {
        TreeNode nd;
        nd.left = static_cast<int>(in[4 * k]);
        nd.right = static_cast<int>(in[4 * k + 1]);
        nd.feature = static_cast<int>(in[4 * k + 2]);
        nd.threshold = static_cast<float>(in[4 * k + 3]);
        if (nd.feature < 0 || nd.feature >= nfeatures) return fail(path, wwhere + "feature index out of range");
        // Children must point forwards (or at a leaf) so evaluation always ends.
        for (int child : {nd.left, nd.right}) {
          if (child > 0 ? (child <= k || child >= nnodes) : (-child > nnodes))
            return fail(path, wwhere + "node child index out of range");
        }
        c.nodes.push_back(nd);
      }
      for (auto l = lv.begin(); l != lv.end(); ++l) c.leaves.push_back(static_cast<float>(*l));
      c.max_nodes_per_tree = std::max(c.max_nodes_per_tree, nnodes);
      c.weaks.push_back(wk);
    }
    c.stages.push_back(st);
  }
  return {};
}

Status parse(const cv::FileNode& root, const std::string& path, Cascade& c) {
  if (root.empty() || !root.isMap()) return fail(path, "empty or not a cascade file");
  if (root["stageType"].empty()) {
    if (!root["size"].empty() && !root["stages"].empty())
      return fail(path, "old-format (opencv-haar-classifier) cascade; use a new-format <cascade> file");
    return fail(path, "no <cascade> with a stageType");
  }
  const std::string stage_type = static_cast<std::string>(root["stageType"]);
  const std::string feature_type = static_cast<std::string>(root["featureType"]);
  if (stage_type != "BOOST") return fail(path, "stageType '" + stage_type + "' (only BOOST is supported)");
  if (feature_type != "HAAR") return fail(path, "featureType '" + feature_type + "' (only HAAR is supported)");
  c.window = {static_cast<int>(root["width"]), static_cast<int>(root["height"])};
  if (c.window.width < 3 || c.window.height < 3 || c.window.width > 256 || c.window.height > 256)
    return fail(path, "bad window size");
  const cv::FileNode fp = root["featureParams"];
  if (!fp.empty() && !fp["maxCatCount"].empty() && static_cast<int>(fp["maxCatCount"]) != 0)
    return fail(path, "categorical features (maxCatCount > 0) are not supported");
  if (Status s = read_features(root["features"], path, c); !s) return s;
  return read_stages(root["stages"], path, c);
}

}  // namespace

Status load_cascade(const std::string& path, Cascade& out) {
  Cascade c;
  c.path = path;
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return fail(path, "is a directory, not a cascade file");
  try {
    cv::FileStorage fs;
    if (!fs.open(path, cv::FileStorage::READ) || !fs.isOpened()) return fail(path, "cannot open or parse");
    if (Status s = parse(fs.getFirstTopLevelNode(), path, c); !s) return s;
  } catch (const cv::Exception& e) {
    return fail(path, std::string("malformed: ") + hal::opencv_error(e));
  }
  out = std::move(c);
  return {};
}

}  // namespace rapport::perception::faces
