#include "board_views.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace rapport::calibrate {

std::vector<cv::Point3f> Board::object_points() const {
  std::vector<cv::Point3f> p;
  p.reserve(static_cast<std::size_t>(inner.area()));
  for (int r = 0; r < inner.height; ++r)
    for (int c = 0; c < inner.width; ++c)
      p.emplace_back(static_cast<float>(c * square_m), static_cast<float>(r * square_m), 0.f);
  return p;
}

ViewShape shape_of(const std::vector<cv::Point2f>& corners, cv::Size inner, cv::Size image) {
  const auto at = [&](int r, int c) {
    return corners[static_cast<std::size_t>(r) * static_cast<std::size_t>(inner.width) + static_cast<std::size_t>(c)];
  };
  const cv::Point2f tl = at(0, 0), tr = at(0, inner.width - 1), br = at(inner.height - 1, inner.width - 1),
                    bl = at(inner.height - 1, 0);
  ViewShape s;
  cv::Point2f mean(0, 0);
  for (const cv::Point2f& p : corners) mean += p;
  mean *= 1.f / static_cast<float>(corners.size());
  s.x = std::clamp(static_cast<double>(mean.x) / image.width, 0.0, 1.0);
  s.y = std::clamp(static_cast<double>(mean.y) / image.height, 0.0, 1.0);
  const std::vector<cv::Point2f> quad{tl, tr, br, bl};
  s.size = std::sqrt(std::abs(cv::contourArea(quad)) / image.area());
  const cv::Point2f a = tr - tl, b = bl - tl;
  const double angle = std::acos(std::clamp(static_cast<double>(a.dot(b)) / (cv::norm(a) * cv::norm(b)), -1.0, 1.0));
  s.skew = std::min(1.0, 2 * std::abs(std::numbers::pi / 2 - angle));
  return s;
}

ViewCollector::ViewCollector(Board board, cv::Size image, double min_distance)
    : board_(board), image_(image), min_distance_(min_distance) {}

bool ViewCollector::find(const cv::Mat& image, std::vector<cv::Point2f>& corners) {
  if (image.channels() == 3) cv::cvtColor(image, grey_, cv::COLOR_BGR2GRAY);
  else grey_ = image;
  corners.clear();
  if (!cv::findChessboardCorners(grey_, board_.inner, corners,
                                 cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE))
    return false;
  // The refinement window stays inside one square: at most 40% of the
  // closest two neighbouring corners' distance each side.
  double spacing = 1e9;
  for (int r = 0; r < board_.inner.height; ++r) {
    for (int c = 0; c + 1 < board_.inner.width; ++c) {
      const auto i = static_cast<std::size_t>(r) * static_cast<std::size_t>(board_.inner.width) +
                     static_cast<std::size_t>(c);
      spacing = std::min(spacing, cv::norm(corners[i + 1] - corners[i]));
    }
  }
  const int half = std::clamp(static_cast<int>(0.4 * spacing), 2, 8);
  cv::cornerSubPix(grey_, corners, cv::Size(half, half), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 50, 0.001));
  return true;
}

ViewCollector::Outcome ViewCollector::offer(const cv::Mat& left, const cv::Mat& right, std::uint64_t sequence) {
  const Outcome o = judge(left, right, sequence);
  ++counts_[static_cast<int>(o)];
  return o;
}

ViewCollector::Outcome ViewCollector::judge(const cv::Mat& left, const cv::Mat& right, std::uint64_t sequence) {
  View v;
  v.sequence = sequence;
  if (!find(right, v.right)) return Outcome::NoBoard;
  if (!find(left, v.left)) return Outcome::OneEye;
  v.shape = shape_of(v.right, board_.inner, image_);
  for (const View& k : views_) {
    const double d = std::abs(k.shape.x - v.shape.x) + std::abs(k.shape.y - v.shape.y) +
                     std::abs(k.shape.size - v.shape.size) + std::abs(k.shape.skew - v.shape.skew);
    if (d < min_distance_) return Outcome::Similar;
  }
  views_.push_back(std::move(v));
  return Outcome::Added;
}

namespace {

Coverage coverage_of(const std::vector<View>& views) {
  Coverage c;
  if (views.empty()) return c;
  ViewShape lo = views.front().shape, hi = lo;
  for (const View& v : views) {
    lo.x = std::min(lo.x, v.shape.x);
    hi.x = std::max(hi.x, v.shape.x);
    lo.y = std::min(lo.y, v.shape.y);
    hi.y = std::max(hi.y, v.shape.y);
    lo.size = std::min(lo.size, v.shape.size);
    hi.size = std::max(hi.size, v.shape.size);
    lo.skew = std::min(lo.skew, v.shape.skew);
    hi.skew = std::max(hi.skew, v.shape.skew);
  }
  return {hi.x - lo.x, hi.y - lo.y, hi.size - lo.size, hi.skew - lo.skew};
}

std::string range_text(double v) {
  char t[16];
  std::snprintf(t, sizeof t, "%.2f", v);
  return t;
}

}  // namespace

Coverage ViewCollector::coverage() const noexcept { return coverage_of(views_); }

Status check_views(const std::vector<View>& views, const Requirements& need) {
  if (static_cast<int>(views.size()) < need.min_views)
    return Status::error("the board was seen in " + std::to_string(views.size()) + " distinct views, at least " +
                         std::to_string(need.min_views) +
                         " are needed: show it in more places across the view, nearer and farther, and tilted");
  const Coverage c = coverage_of(views);
  struct Check {
    const char* name;
    double have, need;
    const char* hint;
  };
  const Check checks[] = {
      {"x", c.x, need.min_range.x, "move the board from the left of the view to the right"},
      {"y", c.y, need.min_range.y, "move the board from the top of the view to the bottom"},
      {"size", c.size, need.min_range.size, "hold the board nearer to the camera and farther from it"},
      {"skew", c.skew, need.min_range.skew, "tilt the board up, down and to the sides, not only square to the camera"},
  };
  std::string poor;
  for (const Check& k : checks) {
    if (k.have >= k.need) continue;
    poor += std::string(poor.empty() ? "" : "; ") + k.name + " spans " + range_text(k.have) + " (needs " +
            range_text(k.need) + "): " + k.hint;
  }
  if (!poor.empty()) return Status::error("coverage too poor: " + poor);
  return Status::ok();
}

std::string progress_line(const ViewCollector& c, const Requirements& need) {
  const Coverage have = c.coverage();
  const auto bar = [](double v, double target) {
    constexpr int kWidth = 10;
    const int n = std::clamp(static_cast<int>(std::lround(kWidth * v / target)), 0, kWidth);
    return "[" + std::string(static_cast<std::size_t>(n), '#') +
           std::string(static_cast<std::size_t>(kWidth - n), '-') + "]";
  };
  return "views " + std::to_string(c.views().size()) + "/" + std::to_string(need.min_views) + "  x " +
         bar(have.x, need.min_range.x) + " y " + bar(have.y, need.min_range.y) + " size " +
         bar(have.size, need.min_range.size) + " skew " + bar(have.skew, need.min_range.skew);
}

}  // namespace rapport::calibrate
