// RecordingReader: validates a recording at open(), decodes frames on demand.
#include <sys/stat.h>

#include <algorithm>
#include <filesystem>
#include <limits>
#include <string_view>

#include "format.hpp"
#include "png_decode.hpp"
#include "rapport/drivers/recording.hpp"

namespace rapport::drivers {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string size_text(cv::Size s) { return std::to_string(s.width) + "x" + std::to_string(s.height); }

bool is_file(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

// A file name from an index must stay inside the recording.
bool safe_relative(const std::string& name) {
  if (name.empty() || name.front() == '/') return false;
  for (const auto& part : fs::path(name))
    if (part == "..") return false;
  return true;
}

struct Line {
  std::size_t number;  // 1-based
  json value;
};

// Splits a JSON-lines file and parses every line. A final line without its
// newline is what a crash mid-write leaves; it is dropped (tolerate_partial)
// only for recordings the writer never closed.
Result<std::vector<Line>> parse_jsonl(const std::string& path, bool tolerate_partial) {
  using R = Result<std::vector<Line>>;
  std::vector<unsigned char> bytes;
  if (auto s = format::read_file(path, bytes); !s) return R::error(s.message());
  const std::string_view text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  std::vector<Line> lines;
  std::size_t pos = 0, number = 0;
  while (pos < text.size()) {
    ++number;
    const std::size_t nl = text.find('\n', pos);
    const bool partial = nl == std::string_view::npos;
    const std::string_view body = text.substr(pos, partial ? std::string_view::npos : nl - pos);
    pos = partial ? text.size() : nl + 1;
    if (partial && tolerate_partial) break;
    json j = json::parse(body, nullptr, /*allow_exceptions=*/false);
    if (j.is_discarded() || !j.is_object())
      return R::error(path + ":" + std::to_string(number) + ": malformed JSON line");
    lines.push_back({number, std::move(j)});
  }
  return lines;
}

const json* member(const json& j, const char* key) {
  auto it = j.find(key);
  return it == j.end() ? nullptr : &*it;
}

}  // namespace

struct RecordingReader::Impl {
  std::string dir;
  hal::StereoCalibration calib;
  bool complete = false;
  bool has_truth = false;
  double fps = 15.0;
  std::vector<RecordedFrame> frames;
  std::vector<RecordedTruth> truths;

  // Reused by read(): file bytes and decoded images. Decoding goes into these,
  // never into the caller's frame, so a bad file cannot reallocate or release
  // the caller's buffers, nor leave stale pixels in them.
  std::vector<unsigned char> bytes;
  cv::Mat left, right, depth_mm;

  std::string path(const std::string& rel) const { return dir + "/" + rel; }

  Status parse_manifest(std::size_t& frame_count, cv::Size& size) {
    const std::string p = path(format::kManifest);
    if (!is_file(p)) return Status::error("'" + p + "' is missing (not a rapport recording?)");
    if (auto s = format::read_file(p, bytes); !s) return s;
    const json m = json::parse(bytes.begin(), bytes.end(), nullptr, false);
    if (m.is_discarded() || !m.is_object()) return Status::error(p + ": malformed JSON");
    const json* f = member(m, "format");
    if (!f || !f->is_string() || f->get<std::string>() != kRecordingFormatName)
      return Status::error(p + ": 'format' is not \"" + kRecordingFormatName + "\"");
    f = member(m, "version");
    if (!f || !f->is_number_integer()) return Status::error(p + ": missing integer 'version'");
    if (f->get<std::int64_t>() != kRecordingFormatVersion)
      return Status::error(p + ": format version " + std::to_string(f->get<std::int64_t>()) +
                           " is not supported (this reader reads version " + std::to_string(kRecordingFormatVersion) +
                           ")");
    const json* w = member(m, "image_width");
    const json* h = member(m, "image_height");
    if (!w || !h || !w->is_number_unsigned() || !h->is_number_unsigned())
      return Status::error(p + ": missing 'image_width'/'image_height'");
    size = {static_cast<int>(w->get<std::uint32_t>()), static_cast<int>(h->get<std::uint32_t>())};
    f = member(m, "frame_count");
    if (!f || !f->is_number_unsigned()) return Status::error(p + ": missing 'frame_count'");
    frame_count = f->get<std::size_t>();
    f = member(m, "complete");
    if (!f || !f->is_boolean()) return Status::error(p + ": missing boolean 'complete'");
    complete = f->get<bool>();
    return Status::ok();
  }

  Status parse_frames() {
    const std::string p = path(format::kFrames);
    auto lines = parse_jsonl(p, !complete);
    if (!lines) return lines.status();
    frames.reserve(lines->size());
    for (const Line& l : lines.value()) {
      const std::string where = p + ":" + std::to_string(l.number) + ": ";
      const json& j = l.value;
      const json* f = member(j, "index");
      if (!f || !f->is_number_unsigned() || f->get<std::size_t>() != frames.size())
        return Status::error(where + "'index' must be " + std::to_string(frames.size()));
      RecordedFrame r;
      if (!(f = member(j, "sequence")) || !f->is_number_unsigned())
        return Status::error(where + "bad or missing 'sequence'");
      r.sequence = f->get<std::uint64_t>();
      if (!(f = member(j, "mono_ns")) || !f->is_number_integer())
        return Status::error(where + "bad or missing 'mono_ns'");
      r.capture.mono_ns = f->get<std::int64_t>();
      if (!(f = member(j, "wall_ns")) || !f->is_number_integer())
        return Status::error(where + "bad or missing 'wall_ns'");
      r.capture.wall_ns = f->get<std::int64_t>();
      if (!(f = member(j, "source_id")) || !f->is_number_unsigned() ||
          f->get<std::uint64_t>() > std::numeric_limits<std::uint32_t>::max())
        return Status::error(where + "bad or missing 'source_id'");
      r.source_id = f->get<std::uint32_t>();
      for (auto [key, out] :
           {std::pair{"left", &r.left_path}, std::pair{"right", &r.right_path}, std::pair{"depth", &r.depth_path}}) {
        f = member(j, key);
        const bool optional = std::string_view(key) == "depth";
        if (optional && (!f || f->is_null())) continue;
        if (!f || !f->is_string() || !safe_relative(f->get<std::string>()))
          return Status::error(where + "bad or missing '" + key + "' file name");
        *out = path(f->get<std::string>());
        if (!is_file(*out)) return Status::error(where + key + " file '" + *out + "' is missing");
      }
      if (!frames.empty()) {
        const RecordedFrame& prev = frames.back();
        if (r.sequence <= prev.sequence)
          return Status::error(where + "'sequence' " + std::to_string(r.sequence) + " does not follow " +
                               std::to_string(prev.sequence));
        if (r.capture.mono_ns < prev.capture.mono_ns) return Status::error(where + "'mono_ns' goes backwards");
      }
      frames.push_back(std::move(r));
    }
    return Status::ok();
  }

  Status parse_truth() {
    const std::string p = path(format::kTruth);
    has_truth = is_file(p);
    truths.assign(frames.size(), RecordedTruth{});
    if (!has_truth) return Status::ok();
    auto lines = parse_jsonl(p, !complete);
    if (!lines) return lines.status();
    // The writer appends the truth line before the frame line, so an
    // unclosed recording may hold one truth line more than it has frames (or,
    // after a failed write, fewer: those frames then have no truth).
    if (complete && lines.value().size() != frames.size())
      return Status::error(p + ": " + std::to_string(lines.value().size()) + " lines for " +
                           std::to_string(frames.size()) + " frames");
    const std::size_t n = std::min(frames.size(), lines.value().size());
    for (std::size_t i = 0; i < n; ++i) {
      const Line& l = lines.value()[i];
      const std::string where = p + ":" + std::to_string(l.number) + ": ";
      const json* f = member(l.value, "index");
      if (!f || !f->is_number_unsigned() || f->get<std::size_t>() != i)
        return Status::error(where + "'index' must be " + std::to_string(i));
      RecordedTruth& t = truths[i];
      if (!(f = member(l.value, "valid")) || !f->is_boolean()) return Status::error(where + "bad or missing 'valid'");
      t.valid = f->get<bool>();
      if (!(f = member(l.value, "people")) || !f->is_array()) return Status::error(where + "bad or missing 'people'");
      if (f->size() > static_cast<std::size_t>(hal::kMaxTruthPeople))
        return Status::error(where + std::to_string(f->size()) + " people, at most " +
                             std::to_string(hal::kMaxTruthPeople) + " supported");
      t.count = static_cast<int>(f->size());
      for (std::size_t k = 0; k < f->size(); ++k) {
        if (auto s = format::person_from_json((*f)[k], t.people[k]); !s)
          return Status::error(where + "person " + std::to_string(k) + ": " + s.message());
      }
    }
    return Status::ok();
  }

  // Decodes `file` into `scratch`; checks size and type before anything
  // reaches the caller's frame.
  Status decode(const std::string& file, int type, cv::Mat& scratch) {
    if (auto s = format::read_file(file, bytes); !s) return s;
    return decode_png(bytes.data(), bytes.size(), file, calib.image_size, type, scratch);
  }
};

RecordingReader::RecordingReader(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RecordingReader::RecordingReader(RecordingReader&&) noexcept = default;
RecordingReader& RecordingReader::operator=(RecordingReader&&) noexcept = default;
RecordingReader::~RecordingReader() = default;

Result<RecordingReader> RecordingReader::open(const std::string& dir) {
  using R = Result<RecordingReader>;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return R::error("recording directory '" + dir + "' does not exist");
  auto impl = std::make_unique<Impl>();
  impl->dir = dir;

  std::size_t frame_count = 0;
  cv::Size size;
  if (auto s = impl->parse_manifest(frame_count, size); !s) return s;
  auto calib = hal::StereoCalibration::read_yaml(impl->path(format::kCalibration));
  if (!calib) return R::error(calib.message());
  impl->calib = std::move(calib.value());
  if (impl->calib.image_size != size)
    return R::error(impl->path(format::kCalibration) + ": image size " + size_text(impl->calib.image_size) +
                    " does not match the manifest's " + size_text(size));
  if (auto s = impl->parse_frames(); !s) return s;
  if (impl->complete && impl->frames.size() != frame_count)
    return R::error(impl->path(format::kFrames) + ": " + std::to_string(impl->frames.size()) +
                    " frames, the manifest says " + std::to_string(frame_count));
  if (auto s = impl->parse_truth(); !s) return s;

  const auto& fr = impl->frames;
  if (fr.size() >= 2 && fr.back().capture.mono_ns > fr.front().capture.mono_ns)
    impl->fps = static_cast<double>(fr.size() - 1) * 1e9 /
                static_cast<double>(fr.back().capture.mono_ns - fr.front().capture.mono_ns);
  impl->bytes.reserve(static_cast<std::size_t>(size.area()) * 3 + 4096);
  return RecordingReader(std::move(impl));
}

const std::string& RecordingReader::dir() const noexcept { return impl_->dir; }
const hal::StereoCalibration& RecordingReader::calibration() const noexcept { return impl_->calib; }
cv::Size RecordingReader::frame_size() const noexcept { return impl_->calib.image_size; }
std::size_t RecordingReader::frame_count() const noexcept { return impl_->frames.size(); }
bool RecordingReader::complete() const noexcept { return impl_->complete; }
bool RecordingReader::has_truth() const noexcept { return impl_->has_truth; }
double RecordingReader::recorded_fps() const noexcept { return impl_->fps; }
const RecordedFrame& RecordingReader::frame(std::size_t i) const noexcept { return impl_->frames[i]; }
const RecordedTruth& RecordingReader::truth(std::size_t i) const noexcept { return impl_->truths[i]; }

Status RecordingReader::read(std::size_t i, hal::StereoFrame& out) {
  Impl& r = *impl_;
  if (i >= r.frames.size())
    return Status::error("frame " + std::to_string(i) + " is past the end of '" + r.dir + "' (" +
                         std::to_string(r.frames.size()) + " frames)");
  const RecordedFrame& f = r.frames[i];
  if (auto s = r.decode(f.left_path, CV_8UC3, r.left); !s) return s;
  if (auto s = r.decode(f.right_path, CV_8UC3, r.right); !s) return s;
  if (!f.depth_path.empty()) {
    if (auto s = r.decode(f.depth_path, CV_16UC1, r.depth_mm); !s) return s;
  }
  // Everything decoded: only now touch the caller's frame (create() is a
  // no-op when it is already allocated for this size).
  r.left.copyTo(out.left);
  r.right.copyTo(out.right);
  out.sequence = f.sequence;
  out.capture = f.capture;
  out.source_id = f.source_id;
  const RecordedTruth& t = r.truths[i];
  out.truth.valid = t.valid;
  out.truth.count = t.count;
  out.truth.people = t.people;
  if (!f.depth_path.empty()) format::mm_to_depth(r.depth_mm, out.truth.depth_m);
  else if (!out.truth.depth_m.empty())
    out.truth.depth_m.setTo(cv::Scalar::all(std::numeric_limits<double>::quiet_NaN()));
  return Status::ok();
}

}  // namespace rapport::drivers
