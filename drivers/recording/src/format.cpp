#include "format.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

namespace rapport::drivers::format {

using nlohmann::json;

std::string errno_text(int err) { return std::strerror(err); }

std::string frame_file(const char* subdir, std::size_t index) {
  char name[48];
  std::snprintf(name, sizeof name, "%s/%06zu.png", subdir, index);
  return name;
}

namespace {

// JSON has no NaN: nlohmann writes it as null, and null reads back as NaN.
json num(float v) { return std::isfinite(v) ? json(v) : json(nullptr); }

bool get_float(const json& j, float& out) {
  if (j.is_null()) {
    out = std::numeric_limits<float>::quiet_NaN();
    return true;
  }
  if (!j.is_number()) return false;
  out = static_cast<float>(j.get<double>());
  return true;
}

bool get_int(const json& j, int& out) {
  if (!j.is_number_integer()) return false;
  const auto v = j.get<std::int64_t>();
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max()) return false;
  out = static_cast<int>(v);
  return true;
}

bool parse_arm(const json& j, hal::ArmState& out) {
  if (!j.is_string()) return false;
  for (auto s : {hal::ArmState::Down, hal::ArmState::Raised, hal::ArmState::Extended, hal::ArmState::Waving}) {
    if (j.get_ref<const std::string&>() == hal::to_string(s)) {
      out = s;
      return true;
    }
  }
  return false;
}

bool parse_motion(const json& j, hal::HeadMotion& out) {
  if (!j.is_string()) return false;
  for (auto m : {hal::HeadMotion::None, hal::HeadMotion::Nod, hal::HeadMotion::Shake}) {
    if (j.get_ref<const std::string&>() == hal::to_string(m)) {
      out = m;
      return true;
    }
  }
  return false;
}

Status bad(const char* field) { return Status::error(std::string("bad or missing field '") + field + "'"); }

}  // namespace

json person_to_json(const hal::PersonTruth& p) {
  return json{
      {"id", p.id},
      {"in_view", p.in_view},
      {"head_px", {num(p.head_px.x), num(p.head_px.y)}},
      {"face_rect", {p.face_rect.x, p.face_rect.y, p.face_rect.width, p.face_rect.height}},
      {"head_m", {num(p.head_m[0]), num(p.head_m[1]), num(p.head_m[2])}},
      {"distance_m", num(p.distance_m)},
      {"yaw_deg", num(p.yaw_deg)},
      {"pitch_deg", num(p.pitch_deg)},
      {"smile", p.smile},
      {"left_arm", hal::to_string(p.left_arm)},
      {"right_arm", hal::to_string(p.right_arm)},
      {"motion", hal::to_string(p.motion)},
      {"visible_fraction", num(p.visible_fraction)},
  };
}

Status person_from_json(const json& j, hal::PersonTruth& p) {
  if (!j.is_object()) return Status::error("person is not a JSON object");
  auto field = [&](const char* k) -> const json* {
    auto it = j.find(k);
    return it == j.end() ? nullptr : &*it;
  };
  const json* f = nullptr;
  if (!(f = field("id")) || !get_int(*f, p.id)) return bad("id");
  if (!(f = field("in_view")) || !f->is_boolean()) return bad("in_view");
  p.in_view = f->get<bool>();
  if (!(f = field("head_px")) || !f->is_array() || f->size() != 2 || !get_float((*f)[0], p.head_px.x) ||
      !get_float((*f)[1], p.head_px.y))
    return bad("head_px");
  if (!(f = field("face_rect")) || !f->is_array() || f->size() != 4 || !get_int((*f)[0], p.face_rect.x) ||
      !get_int((*f)[1], p.face_rect.y) || !get_int((*f)[2], p.face_rect.width) || !get_int((*f)[3], p.face_rect.height))
    return bad("face_rect");
  if (!(f = field("head_m")) || !f->is_array() || f->size() != 3 || !get_float((*f)[0], p.head_m[0]) ||
      !get_float((*f)[1], p.head_m[1]) || !get_float((*f)[2], p.head_m[2]))
    return bad("head_m");
  if (!(f = field("distance_m")) || !get_float(*f, p.distance_m)) return bad("distance_m");
  if (!(f = field("yaw_deg")) || !get_float(*f, p.yaw_deg)) return bad("yaw_deg");
  if (!(f = field("pitch_deg")) || !get_float(*f, p.pitch_deg)) return bad("pitch_deg");
  if (!(f = field("smile")) || !f->is_boolean()) return bad("smile");
  p.smile = f->get<bool>();
  if (!(f = field("left_arm")) || !parse_arm(*f, p.left_arm)) return bad("left_arm");
  if (!(f = field("right_arm")) || !parse_arm(*f, p.right_arm)) return bad("right_arm");
  if (!(f = field("motion")) || !parse_motion(*f, p.motion)) return bad("motion");
  if (!(f = field("visible_fraction")) || !get_float(*f, p.visible_fraction)) return bad("visible_fraction");
  return Status::ok();
}

void depth_to_mm(const cv::Mat& depth_m, cv::Mat& mm) {
  mm.create(depth_m.size(), CV_16UC1);
  for (int y = 0; y < depth_m.rows; ++y) {
    const float* src = depth_m.ptr<float>(y);
    auto* dst = mm.ptr<std::uint16_t>(y);
    for (int x = 0; x < depth_m.cols; ++x) {
      const float d = src[x];
      if (!std::isfinite(d) || !(d > 0.f)) {
        dst[x] = 0;
        continue;
      }
      const double v = std::round(static_cast<double>(d) * 1000.0);
      // A positive depth under 0.5 mm must not turn into "unknown".
      dst[x] = static_cast<std::uint16_t>(v < 1.0 ? 1.0 : (v > kMaxDepthMm ? kMaxDepthMm : v));
    }
  }
}

void mm_to_depth(const cv::Mat& mm, cv::Mat& depth_m) {
  depth_m.create(mm.size(), CV_32FC1);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int y = 0; y < mm.rows; ++y) {
    const auto* src = mm.ptr<std::uint16_t>(y);
    float* dst = depth_m.ptr<float>(y);
    for (int x = 0; x < mm.cols; ++x) dst[x] = src[x] == 0 ? nan : static_cast<float>(src[x]) * 1e-3f;
  }
}

Status write_file(const std::string& path, const void* data, std::size_t size) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return Status::error("cannot create '" + path + "': " + errno_text(errno));
  const auto* p = static_cast<const char*>(data);
  std::size_t left = size;
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      return Status::error("cannot write '" + path + "': " + errno_text(err));
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  // close() is where NFS and some full-disk errors surface.
  if (::close(fd) != 0) return Status::error("cannot write '" + path + "': " + errno_text(errno));
  return Status::ok();
}

Status append_fd(int fd, const std::string& data, const std::string& path) {
  const char* p = data.data();
  std::size_t left = data.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      return Status::error("cannot append to '" + path + "': " + errno_text(errno));
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  return Status::ok();
}

Status read_file(const std::string& path, std::vector<unsigned char>& buf) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return Status::error("cannot open '" + path + "': " + errno_text(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    return Status::error("'" + path + "' is not a regular file");
  }
  buf.resize(static_cast<std::size_t>(st.st_size));
  std::size_t got = 0;
  while (got < buf.size()) {
    const ssize_t n = ::read(fd, buf.data() + got, buf.size() - got);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      return Status::error("cannot read '" + path + "': " + errno_text(err));
    }
    if (n == 0) break;
    got += static_cast<std::size_t>(n);
  }
  ::close(fd);
  if (got != buf.size()) return Status::error("'" + path + "' shrank while being read");
  return Status::ok();
}

Status replace_file(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  if (auto s = write_file(tmp, text.data(), text.size()); !s) return s;
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    return Status::error("cannot rename '" + tmp + "' to '" + path + "': " + errno_text(errno));
  return Status::ok();
}

}  // namespace rapport::drivers::format
