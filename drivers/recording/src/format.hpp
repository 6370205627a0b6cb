// Internal: names, JSON mapping of the truth types, and checked file I/O
// shared by the recording writer and reader.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "rapport/hal/status.hpp"
#include "rapport/hal/stereo_frame.hpp"

namespace rapport::drivers::format {

inline constexpr const char* kManifest = "recording.json";
inline constexpr const char* kCalibration = "calibration.yml";
inline constexpr const char* kFrames = "frames.jsonl";
inline constexpr const char* kTruth = "truth.jsonl";

// Largest depth a 16-bit millimetre PNG holds; deeper values saturate.
inline constexpr int kMaxDepthMm = 65535;

std::string frame_file(const char* subdir, std::size_t index);  // "left/000042.png"

nlohmann::json person_to_json(const hal::PersonTruth& p);
// Fills `out` from `j`; on failure returns a message naming the bad field.
Status person_from_json(const nlohmann::json& j, hal::PersonTruth& out);

// Metres (CV_32FC1, NaN/<=0/inf = unknown) <-> millimetres (CV_16UC1, 0 = unknown).
void depth_to_mm(const cv::Mat& depth_m, cv::Mat& mm);
void mm_to_depth(const cv::Mat& mm, cv::Mat& depth_m);

// Whole-file write (create/truncate); errors name the path and errno.
Status write_file(const std::string& path, const void* data, std::size_t size);
// Appends all of `data` to an O_APPEND descriptor, retrying short writes.
Status append_fd(int fd, const std::string& data, const std::string& path);
// Reads the whole file into `buf` (resized; no allocation within capacity).
Status read_file(const std::string& path, std::vector<unsigned char>& buf);
// Writes `text` to path + ".tmp" then renames it over `path`.
Status replace_file(const std::string& path, const std::string& text);

std::string errno_text(int err);

}  // namespace rapport::drivers::format
