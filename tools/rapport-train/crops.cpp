// rapport-train crops: the faces as the daemon's FaceCropper cuts them, for
// the CNN trainer, so that training and the daemon see the same pixels.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "train.hpp"

namespace rapport::tools {

namespace lrn = perception::learning;

namespace {

// NumPy's .npy format, version 1.0: magic, header length, a Python dict
// literal padded with spaces to a multiple of 64 bytes, then C-order data.
Status write_npy(const std::string& path, const char* descr, const std::vector<int>& shape, const void* data,
                 std::size_t bytes) {
  std::string dims;
  for (int d : shape) dims += std::to_string(d) + ", ";
  std::string header = "{'descr': '" + std::string(descr) + "', 'fortran_order': False, 'shape': (" + dims + "), }";
  const std::size_t total = 10 + header.size() + 1;
  header.append((64 - total % 64) % 64, ' ');
  header += '\n';
  std::ofstream out(path, std::ios::binary);
  const char magic[] = "\x93NUMPY\x01\x00";
  out.write(magic, 8);
  const auto len = static_cast<std::uint16_t>(header.size());
  const char le[2] = {static_cast<char>(len & 0xff), static_cast<char>(len >> 8)};
  out.write(le, 2);
  out << header;
  out.write(static_cast<const char*>(data), static_cast<std::streamsize>(bytes));
  return out ? Status::ok() : Status::error(path + ": cannot write");
}

}  // namespace

Status export_crops(const std::vector<FaceSample>& samples, const lrn::CropSpec& crop, float context,
                    const std::string& dir) {
  if (!(context >= 1.f && context <= 3.f)) return Status::error("context: in [1, 3]");
  lrn::CropSpec plain = crop;
  plain.normalisation = lrn::Normalisation::None;
  lrn::CropSpec wide = plain;
  wide.width = static_cast<int>(std::lround(static_cast<float>(crop.width) * context));
  wide.height = static_cast<int>(std::lround(static_cast<float>(crop.height) * context));
  wide.scale_x *= context;
  wide.scale_y *= context;
  lrn::FaceCropper a, b;
  int widest = 1;
  for (const FaceSample& s : samples) widest = std::max(widest, s.gray.cols);
  if (Status st = a.init(plain, widest); !st) return st;
  if (Status st = b.init(wide, widest); !st) return st;
  const std::vector<int> group = duplicate_groups(samples);
  std::vector<std::uint8_t> crops, contexts;
  std::vector<float> labels;
  std::vector<float> buf(static_cast<std::size_t>(std::max(plain.values(), wide.values())));
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const FaceSample& s = samples[i];
    if (s.face.width <= 0) return Status::error(s.path + ": no face rectangle (the crop sets only)");
    // The context reaches beyond a crop set's image: its border repeats.
    if (!a.crop(s.gray, s.face, buf) || !b.crop(s.gray, s.face, buf, 0.f))
      return Status::error(s.path + ": the face cannot be cropped");
    crops.insert(crops.end(), a.last_crop().datastart, a.last_crop().dataend);
    contexts.insert(contexts.end(), b.last_crop().datastart, b.last_crop().dataend);
    labels.insert(labels.end(), {static_cast<float>(s.smile), static_cast<float>(s.yaw_deg),
                                 static_cast<float>(s.pitch_deg), static_cast<float>(group[i])});
  }
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return Status::error(dir + ": " + ec.message());
  const int n = static_cast<int>(samples.size());
  if (Status st = write_npy(dir + "/crops.npy", "|u1", {n, plain.height, plain.width}, crops.data(), crops.size()); !st)
    return st;
  if (Status st = write_npy(dir + "/context.npy", "|u1", {n, wide.height, wide.width}, contexts.data(),
                            contexts.size());
      !st)
    return st;
  if (Status st = write_npy(dir + "/labels.npy", "<f4", {n, 4}, labels.data(), labels.size() * sizeof(float)); !st)
    return st;
  // The crop the arrays were cut with, for the trainer to put in the model.
  cv::FileStorage fs(dir + "/crops.yml", cv::FileStorage::WRITE);
  if (!fs.isOpened()) return Status::error(dir + "/crops.yml: cannot write");
  fs << "crop"
     << "{"
     << "width" << crop.width << "height" << crop.height << "scale_x" << crop.scale_x << "scale_y" << crop.scale_y
     << "shift_y" << crop.shift_y << "normalisation" << lrn::to_string(crop.normalisation) << "}";
  fs << "context" << context << "faces" << n;
  return Status::ok();
}

}  // namespace rapport::tools
