// RecordingWriter: see FORMAT.md. Per frame the order is images, depth, the
// truth line, then the frames.jsonl line: the frames line is the commit
// point, so an index entry never refers to a file that was not written.
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <ctime>
#include <filesystem>
#include <system_error>

#include <opencv2/imgcodecs.hpp>

#include "format.hpp"
#include "rapport/drivers/recording.hpp"
#include "rapport/hal/opencv_error.hpp"

namespace rapport::drivers {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string utc_now_iso8601() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string size_text(cv::Size s) { return std::to_string(s.width) + "x" + std::to_string(s.height); }

}  // namespace

struct RecordingWriter::Impl {
  std::string dir;
  hal::StereoCalibration calib;
  RecordingOptions opts;
  std::string created;
  std::string frames_path, truth_path;
  int frames_fd = -1;
  int truth_fd = -1;
  std::size_t count = 0;
  bool any_depth = false;
  bool has_truth = false;
  bool depth_dir_made = false;
  bool have_last = false;
  std::uint64_t last_sequence = 0;
  std::int64_t last_mono = 0;
  bool closed = false;
  Status failure;  // sticky: the first I/O error

  // Reused across frames.
  std::vector<unsigned char> png;
  std::vector<int> png_params{cv::IMWRITE_PNG_COMPRESSION, 1};
  cv::Mat depth_mm;
  std::string line;

  ~Impl() {
    if (frames_fd >= 0) ::close(frames_fd);
    if (truth_fd >= 0) ::close(truth_fd);
  }

  std::string path(const std::string& rel) const { return dir + "/" + rel; }

  Status write_manifest(bool complete) const {
    const json m{
        {"format", kRecordingFormatName},
        {"version", kRecordingFormatVersion},
        {"created", created},
        {"image_width", calib.image_size.width},
        {"image_height", calib.image_size.height},
        {"frame_count", count},
        {"complete", complete},
        {"truth", has_truth},
        {"depth", any_depth},
    };
    return format::replace_file(path(format::kManifest), m.dump(2) + "\n");
  }

  Status write_png(const cv::Mat& img, const std::string& rel) {
    const std::string p = path(rel);
    try {
      if (!cv::imencode(".png", img, png, png_params)) return Status::error("cannot encode '" + p + "' as PNG");
    } catch (const cv::Exception& e) {
      return Status::error("cannot encode '" + p + "' as PNG: " + hal::opencv_error(e));
    }
    return format::write_file(p, png.data(), png.size());
  }

  Status open_truth() {
    truth_path = path(format::kTruth);
    truth_fd = ::open(truth_path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_APPEND | O_CLOEXEC, 0644);
    if (truth_fd < 0) return Status::error("cannot create '" + truth_path + "': " + format::errno_text(errno));
    has_truth = true;
    // One line per frame: frames before the first with truth get valid=false.
    std::string backfill;
    for (std::size_t k = 0; k < count; ++k)
      backfill += json{{"index", k}, {"valid", false}, {"people", json::array()}}.dump() + "\n";
    return format::append_fd(truth_fd, backfill, truth_path);
  }

  Status check(const hal::StereoFrame& f) const {
    const cv::Size sz = calib.image_size;
    if (f.left.size() != sz || f.left.type() != CV_8UC3)
      return Status::error("left image is " + size_text(f.left.size()) + " type " + std::to_string(f.left.type()) +
                           ", recording '" + dir + "' expects " + size_text(sz) + " CV_8UC3");
    if (f.right.size() != sz || f.right.type() != CV_8UC3)
      return Status::error("right image is " + size_text(f.right.size()) + " type " + std::to_string(f.right.type()) +
                           ", recording '" + dir + "' expects " + size_text(sz) + " CV_8UC3");
    if (have_last && f.sequence <= last_sequence)
      return Status::error("frame sequence " + std::to_string(f.sequence) + " does not follow " +
                           std::to_string(last_sequence));
    if (have_last && f.capture.mono_ns < last_mono)
      return Status::error("frame mono_ns goes backwards (" + std::to_string(f.capture.mono_ns) + " < " +
                           std::to_string(last_mono) + ")");
    if (f.truth.valid && (f.truth.count < 0 || f.truth.count > hal::kMaxTruthPeople))
      return Status::error("truth count " + std::to_string(f.truth.count) + " out of range");
    if (wants_depth(f) && (f.truth.depth_m.size() != sz || f.truth.depth_m.type() != CV_32FC1))
      return Status::error("truth depth is " + size_text(f.truth.depth_m.size()) + ", expected " + size_text(sz) +
                           " CV_32FC1");
    return Status::ok();
  }

  bool wants_depth(const hal::StereoFrame& f) const {
    return opts.write_depth && f.truth.valid && !f.truth.depth_m.empty();
  }

  Status write_frame(const hal::StereoFrame& f) {
    const std::string left = format::frame_file("left", count);
    const std::string right = format::frame_file("right", count);
    if (auto s = write_png(f.left, left); !s) return s;
    if (auto s = write_png(f.right, right); !s) return s;

    json depth_field = nullptr;
    if (wants_depth(f)) {
      if (!depth_dir_made) {
        std::error_code ec;
        fs::create_directories(path("depth"), ec);
        if (ec) return Status::error("cannot create '" + path("depth") + "': " + ec.message());
        depth_dir_made = true;
      }
      const std::string depth = format::frame_file("depth", count);
      format::depth_to_mm(f.truth.depth_m, depth_mm);
      if (auto s = write_png(depth_mm, depth); !s) return s;
      depth_field = depth;
      any_depth = true;
    }

    if (opts.write_truth && f.truth.valid && truth_fd < 0) {
      if (auto s = open_truth(); !s) return s;
    }
    if (truth_fd >= 0) {
      json people = json::array();
      if (f.truth.valid) {
        for (int k = 0; k < f.truth.count; ++k)
          people.push_back(format::person_to_json(f.truth.people[static_cast<std::size_t>(k)]));
      }
      line = json{{"index", count}, {"valid", f.truth.valid}, {"people", std::move(people)}}.dump();
      line += '\n';
      if (auto s = format::append_fd(truth_fd, line, truth_path); !s) return s;
    }

    line = json{{"index", count},
                {"sequence", f.sequence},
                {"mono_ns", f.capture.mono_ns},
                {"wall_ns", f.capture.wall_ns},
                {"source_id", f.source_id},
                {"left", left},
                {"right", right},
                {"depth", depth_field}}
               .dump();
    line += '\n';
    return format::append_fd(frames_fd, line, frames_path);
  }
};

RecordingWriter::RecordingWriter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RecordingWriter::RecordingWriter(RecordingWriter&&) noexcept = default;
RecordingWriter& RecordingWriter::operator=(RecordingWriter&& other) noexcept {
  if (this != &other) {
    if (impl_ && !impl_->closed) (void)close();
    impl_ = std::move(other.impl_);
  }
  return *this;
}
RecordingWriter::~RecordingWriter() {
  if (impl_ && !impl_->closed) (void)close();
}

Result<RecordingWriter> RecordingWriter::create(const std::string& dir, const hal::StereoCalibration& calib,
                                                const RecordingOptions& opts) {
  using R = Result<RecordingWriter>;
  if (dir.empty()) return R::error("recording directory is empty");
  if (auto s = calib.validate(); !s) return R::error("recording '" + dir + "': calibration: " + s.message());

  auto impl = std::make_unique<Impl>();
  impl->dir = dir;
  impl->calib = calib;
  impl->opts = opts;
  impl->created = utc_now_iso8601();

  std::error_code ec;
  for (const char* sub : {"left", "right"}) {
    fs::create_directories(impl->path(sub), ec);
    if (ec) return R::error("cannot create '" + impl->path(sub) + "': " + ec.message());
  }
  for (const char* name : {format::kManifest, format::kFrames, format::kTruth}) {
    if (fs::exists(impl->path(name), ec))
      return R::error("'" + dir + "' already holds a recording (" + name + " exists)");
  }
  if (auto s = calib.write_yaml(impl->path(format::kCalibration)); !s) return s;

  impl->frames_path = impl->path(format::kFrames);
  impl->frames_fd = ::open(impl->frames_path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_APPEND | O_CLOEXEC, 0644);
  if (impl->frames_fd < 0) return R::error("cannot create '" + impl->frames_path + "': " + format::errno_text(errno));
  if (auto s = impl->write_manifest(false); !s) return s;
  return RecordingWriter(std::move(impl));
}

Status RecordingWriter::write(const hal::StereoFrame& frame) {
  if (!impl_) return Status::error("recording writer was moved from");
  if (impl_->closed) return Status::error("recording '" + impl_->dir + "' is closed");
  if (!impl_->failure) return impl_->failure;
  if (auto s = impl_->check(frame); !s) return s;
  if (auto s = impl_->write_frame(frame); !s) {
    impl_->failure = Status::error("recording '" + impl_->dir + "' frame " + std::to_string(impl_->count) + ": " +
                                   s.message());
    return impl_->failure;
  }
  impl_->have_last = true;
  impl_->last_sequence = frame.sequence;
  impl_->last_mono = frame.capture.mono_ns;
  ++impl_->count;
  return Status::ok();
}

Status RecordingWriter::close() {
  if (!impl_ || impl_->closed) return Status::ok();
  Impl& w = *impl_;
  w.closed = true;
  Status result;
  auto finish = [&result](int& fd, const std::string& p) {
    if (fd < 0) return;
    int err = 0;
    if (::fsync(fd) != 0 && errno != EINVAL) err = errno;
    if (::close(fd) != 0 && err == 0) err = errno;
    fd = -1;
    if (err != 0 && result) result = Status::error("cannot write '" + p + "': " + format::errno_text(err));
  };
  finish(w.frames_fd, w.frames_path);
  finish(w.truth_fd, w.truth_path);
  const bool complete = w.failure.is_ok() && result.is_ok();
  if (auto s = w.write_manifest(complete); !s && result) result = s;
  if (!w.failure) return Status::error(w.failure.message() + " (recording left incomplete)");
  return result;
}

std::size_t RecordingWriter::frames_written() const noexcept { return impl_ ? impl_->count : 0; }

const std::string& RecordingWriter::dir() const noexcept {
  static const std::string empty;
  return impl_ ? impl_->dir : empty;
}

}  // namespace rapport::drivers
