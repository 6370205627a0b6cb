#include "face_sets.hpp"

#include <algorithm>
#include <charconv>
#include <filesystem>
#include <fstream>
#include <map>

#include <opencv2/imgproc.hpp>

#include <opencv2/imgcodecs.hpp>

namespace rapport::tools {

namespace fs = std::filesystem;

namespace {

constexpr double kDegPerRad = 57.29577951308232;

Result<cv::Mat> read_gray(const std::string& path) {
  cv::Mat m = cv::imread(path, cv::IMREAD_GRAYSCALE);
  if (m.empty()) return Result<cv::Mat>::error(path + ": cannot decode the image");
  return m;
}

cv::Rect2f face_in(const cv::Mat& m, const cv::Rect2f& f) {
  const auto w = static_cast<float>(m.cols), h = static_cast<float>(m.rows);
  return {f.x * w, f.y * h, f.width * w, f.height * h};
}

bool parse_double(std::string_view s, double& v) {
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  return r.ec == std::errc{} && r.ptr == s.data() + s.size();
}

Result<std::vector<FaceSample>> read_genki(const std::string& dir, const FaceSetOptions& opt) {
  const std::string labels = dir + "/labels.csv";
  std::ifstream in(labels);
  if (!in) return Result<std::vector<FaceSample>>::error(labels + ": cannot read");
  std::vector<FaceSample> out;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (n == 1 || line.empty()) continue;  // the header
    std::vector<std::string_view> f;
    std::string_view rest = line;
    for (std::size_t c; (c = rest.find(',')) != std::string_view::npos; rest.remove_prefix(c + 1))
      f.push_back(rest.substr(0, c));
    f.push_back(rest);
    double smile = 0, yaw = 0, pitch = 0, roll = 0;
    if (f.size() != 5 || !parse_double(f[1], smile) || !parse_double(f[2], yaw) || !parse_double(f[3], pitch) ||
        !parse_double(f[4], roll) || (smile != 0 && smile != 1))
      return Result<std::vector<FaceSample>>::error(labels + ":" + std::to_string(n) +
                                                    ": expected file,smile(0|1),yaw_rad,pitch_rad,roll_rad");
    FaceSample s;
    s.path = dir + "/images/" + std::string(f[0]);
    auto img = read_gray(s.path);
    if (!img) return img.status();
    s.gray = std::move(img.value());
    s.face = face_in(s.gray, opt.crop_face);
    s.smile = static_cast<int>(smile);
    s.yaw_deg = yaw * kDegPerRad;
    s.pitch_deg = pitch * kDegPerRad;
    out.push_back(std::move(s));
  }
  if (out.empty()) return Result<std::vector<FaceSample>>::error(labels + ": no faces");
  return out;
}

Result<std::vector<FaceSample>> read_cmu(const std::string& dir, const FaceSetOptions&) {
  // Per picture (<user>_<pose>_<expression>_<eyes>) the largest version on
  // disk: the set lacks some full-size images (every happy one), so those
  // come from the half size, scaled up to the full 128x120.
  std::map<std::string, std::pair<int, fs::path>> best;  // picture -> (reduction, file)
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    if (!it->is_regular_file() || it->path().extension() != ".pgm") continue;
    std::string stem = it->path().stem().string();
    int reduction = 1;
    if (stem.size() > 2 && (stem.ends_with("_2") || stem.ends_with("_4"))) {
      reduction = stem.back() - '0';
      stem.resize(stem.size() - 2);
    }
    const std::string key = (it->path().parent_path() / stem).string();
    auto [at, fresh] = best.try_emplace(key, reduction, it->path());
    if (!fresh && reduction < at->second.first) at->second = {reduction, it->path()};
  }
  if (ec) return Result<std::vector<FaceSample>>::error(dir + ": " + ec.message());
  std::vector<FaceSample> out;
  for (const auto& [key, entry] : best) {
    const fs::path& p = entry.second;
    std::vector<std::string> part;
    std::string stem = fs::path(key).filename().string();
    for (std::size_t c; (c = stem.find('_')) != std::string::npos; stem.erase(0, c + 1))
      part.push_back(stem.substr(0, c));
    part.push_back(stem);
    if (part.size() != 4)
      return Result<std::vector<FaceSample>>::error(p.string() + ": not <user>_<pose>_<expression>_<eyes>[_2|_4].pgm");
    const std::string &pose = part[1], &expression = part[2];
    if (pose != "straight" && pose != "left" && pose != "right" && pose != "up")
      return Result<std::vector<FaceSample>>::error(p.string() + ": pose '" + pose +
                                                    "' is not straight, left, right or up");
    FaceSample s;
    s.path = p.string();
    auto img = read_gray(s.path);
    if (!img) return img.status();
    s.gray = std::move(img.value());
    if (entry.first > 1) cv::resize(s.gray, s.gray, {}, entry.first, entry.first, cv::INTER_LINEAR);
    s.subject = part[0];
    s.frontal = pose == "straight" ? 1 : 0;
    s.smile = expression == "happy" ? 1 : 0;
    out.push_back(std::move(s));
  }
  if (out.empty()) return Result<std::vector<FaceSample>>::error(dir + ": no CMU .pgm images");
  return out;
}

Result<std::vector<FaceSample>> read_smiles(const std::string& dir, const FaceSetOptions& opt) {
  std::vector<FaceSample> out;
  for (const auto& [sub, label] : {std::pair{"negatives", 0}, std::pair{"positives", 1}}) {
    const fs::path root = fs::path(dir) / sub;
    std::vector<fs::path> files;
    std::error_code ec;
    for (auto it = fs::recursive_directory_iterator(root, ec); !ec && it != fs::recursive_directory_iterator();
         it.increment(ec))
      if (it->is_regular_file() && it->path().extension() == ".jpg") files.push_back(it->path());
    if (ec) return Result<std::vector<FaceSample>>::error(root.string() + ": " + ec.message());
    std::sort(files.begin(), files.end());
    for (const fs::path& p : files) {
      FaceSample s;
      s.path = p.string();
      auto img = read_gray(s.path);
      if (!img) return img.status();
      s.gray = std::move(img.value());
      s.face = face_in(s.gray, opt.crop_face);
      s.smile = label;
      out.push_back(std::move(s));
    }
  }
  if (out.empty()) return Result<std::vector<FaceSample>>::error(dir + ": no positives/ or negatives/ images");
  return out;
}

}  // namespace

bool parse_face_set(std::string_view s, FaceSetKind& out) noexcept {
  if (s == "genki") out = FaceSetKind::Genki;
  else if (s == "cmu") out = FaceSetKind::Cmu;
  else if (s == "smiles") out = FaceSetKind::Smiles;
  else return false;
  return true;
}

Result<std::vector<FaceSample>> read_face_set(FaceSetKind kind, const std::string& dir, const FaceSetOptions& opt) {
  switch (kind) {
    case FaceSetKind::Genki: return read_genki(dir, opt);
    case FaceSetKind::Cmu: return read_cmu(dir, opt);
    case FaceSetKind::Smiles: return read_smiles(dir, opt);
  }
  return Result<std::vector<FaceSample>>::error("unknown face set");
}

}  // namespace rapport::tools
