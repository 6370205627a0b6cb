// Recording format: a directory of lossless PNGs, JSON-lines indexes and an
// OpenCV FileStorage calibration. The layout is documented in
// drivers/recording/FORMAT.md; this header is the only code that knows it.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "rapport/hal/calibration.hpp"
#include "rapport/hal/status.hpp"
#include "rapport/hal/stereo_frame.hpp"

namespace rapport::drivers {

inline constexpr int kRecordingFormatVersion = 1;
inline constexpr const char* kRecordingFormatName = "rapport-recording";

struct RecordingOptions {
  bool write_depth = true;  // depth/NNNNNN.png for frames whose truth is valid
  bool write_truth = true;  // truth.jsonl once any frame carries valid truth
};

// Writes one recording. Not thread-safe; use it from one thread. write() does
// file I/O and PNG encoding, so it does not belong on the camera thread.
// Any I/O failure is returned as a Status naming the path and makes the
// writer fail permanently (later write() calls return the same error), so a
// recording never silently skips a frame.
class RecordingWriter {
 public:
  // Creates `dir` (and parents) and writes calibration.yml and an initial
  // manifest. Refuses a directory that already holds a recording.
  static Result<RecordingWriter> create(const std::string& dir, const hal::StereoCalibration& calib,
                                        const RecordingOptions& opts = {});

  RecordingWriter(RecordingWriter&&) noexcept;
  RecordingWriter& operator=(RecordingWriter&&) noexcept;
  RecordingWriter(const RecordingWriter&) = delete;
  RecordingWriter& operator=(const RecordingWriter&) = delete;
  ~RecordingWriter();  // close()s if still open; the error, if any, is lost

  // Frames must match the calibration's image size (CV_8UC3) and have
  // strictly increasing sequence numbers and non-decreasing mono_ns; a frame
  // that does not is rejected (error, nothing written, writer stays usable).
  Status write(const hal::StereoFrame& frame);

  // Finalises the manifest (frame count, complete = true). Idempotent.
  Status close();

  std::size_t frames_written() const noexcept;
  const std::string& dir() const noexcept;

 private:
  struct Impl;
  explicit RecordingWriter(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// One line of frames.jsonl, with paths resolved against the recording dir.
struct RecordedFrame {
  std::uint64_t sequence = 0;
  hal::Timestamp capture{};  // as recorded
  std::uint32_t source_id = 0;
  std::string left_path, right_path, depth_path;  // depth_path empty: no depth
};

// Ground truth of one frame as read from truth.jsonl (depth not included).
struct RecordedTruth {
  bool valid = false;
  int count = 0;
  std::array<hal::PersonTruth, hal::kMaxTruthPeople> people{};
};

// Reads a recording. open() parses and validates the manifest, calibration
// and both indexes and checks that every referenced file exists; read()
// decodes one frame. read() reuses its file buffer, so after the first frame
// it allocates only inside the PNG decoder (its state and the decoded image).
class RecordingReader {
 public:
  static Result<RecordingReader> open(const std::string& dir);

  RecordingReader(RecordingReader&&) noexcept;
  RecordingReader& operator=(RecordingReader&&) noexcept;
  RecordingReader(const RecordingReader&) = delete;
  RecordingReader& operator=(const RecordingReader&) = delete;
  ~RecordingReader();

  const std::string& dir() const noexcept;
  const hal::StereoCalibration& calibration() const noexcept;
  cv::Size frame_size() const noexcept;
  std::size_t frame_count() const noexcept;
  bool complete() const noexcept;   // the writer closed it cleanly
  bool has_truth() const noexcept;  // truth.jsonl present
  // Frames per second from the recorded mono_ns (15 when under two frames).
  double recorded_fps() const noexcept;

  // Index entries and truth, i < frame_count() (unchecked).
  const RecordedFrame& frame(std::size_t i) const noexcept;
  const RecordedTruth& truth(std::size_t i) const noexcept;  // valid=false without truth.jsonl
  hal::Timestamp timestamp(std::size_t i) const noexcept { return frame(i).capture; }

  // Decodes frame i into `out`: left, right (CV_8UC3, created if `out` is not
  // yet allocated for frame_size()), sequence, capture and source_id as
  // recorded, truth fields, and depth in metres (0 mm -> NaN) into
  // out.truth.depth_m when the frame has depth; without depth an allocated
  // depth_m is filled with NaN. Errors name the file; on error `out` is left
  // as it was, so a file that does not decode never passes off an earlier
  // frame's pixels as frame i.
  Status read(std::size_t i, hal::StereoFrame& out);

 private:
  struct Impl;
  explicit RecordingReader(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace rapport::drivers
