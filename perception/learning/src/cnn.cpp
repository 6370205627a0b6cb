#include "rapport/perception/learning/cnn.hpp"
#include "rapport/hal/opencv_error.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <opencv2/core.hpp>

namespace rapport::perception::learning {

namespace {

const char* kind_name(Cnn::Kind k) {
  switch (k) {
    case Cnn::Kind::Conv3x3: return "conv3x3";
    case Cnn::Kind::MaxPool2: return "maxpool2";
    case Cnn::Kind::Gap: return "gap";
    case Cnn::Kind::Flatten: return "flatten";
    case Cnn::Kind::Linear: return "linear";
  }
  return "?";
}

// The activations are kept height x width x channels, so that the inner
// loops run along the output channels of one pixel: 8 to 64 contiguous
// floats, which vectorise whatever the plane's size (the deeper layers'
// rows are 10 or 5 pixels). The kernels are built twice, for x86-64-v3
// (AVX2, FMA) and the baseline, and the loader picks one for the CPU.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define RAPPORT_CNN_KERNEL __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define RAPPORT_CNN_KERNEL
#endif

// Eight output channels in one vector; loads and stores through memcpy, so
// no alignment is assumed.
using V8 = float __attribute__((vector_size(32)));

[[gnu::always_inline]] inline V8 load8(const float* p) noexcept {
  V8 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
[[gnu::always_inline]] inline void store8(float* p, V8 v) noexcept { std::memcpy(p, &v, sizeof v); }

// Output pixels x .. x + P - 1 of row y, channels co0 .. co0 + 8 * NB,
// accumulated in registers over the 3x3 taps and every input channel: P * NB
// independent sums keep the multiply-add units busy, and each weight load
// serves P pixels. `pad` is the input with a zero border of one pixel,
// (h + 2) x (w + 2) x cin, so that no tap needs a bounds test.
template <int P, int NB>
[[gnu::always_inline]] inline void conv_pixels(const float* __restrict pad, int w, int cin,
                                               const float* __restrict packed, const float* __restrict bias, int cout,
                                               bool relu, int y, int x, int co0, float* __restrict out) noexcept {
  V8 acc[P][NB];
  for (int p = 0; p < P; ++p)
    for (int b = 0; b < NB; ++b) acc[p][b] = load8(bias + co0 + 8 * b);
  const std::ptrdiff_t row = static_cast<std::ptrdiff_t>(w + 2) * cin;
  for (int ky = 0; ky < 3; ++ky)
    for (int kx = 0; kx < 3; ++kx) {
      const float* ip = pad + (y + ky) * row + static_cast<std::ptrdiff_t>(x + kx) * cin;
      const float* wp = packed + static_cast<std::ptrdiff_t>(ky * 3 + kx) * cin * cout + co0;
      for (int ci = 0; ci < cin; ++ci) {
        const float* wr = wp + static_cast<std::ptrdiff_t>(ci) * cout;
        V8 wv[NB];
        for (int b = 0; b < NB; ++b) wv[b] = load8(wr + 8 * b);
        for (int p = 0; p < P; ++p) {
          const V8 v = V8{} + ip[p * cin + ci];
          for (int b = 0; b < NB; ++b) acc[p][b] += v * wv[b];
        }
      }
    }
  for (int p = 0; p < P; ++p) {
    float* o = out + (static_cast<std::ptrdiff_t>(y) * w + x + p) * cout + co0;
    for (int b = 0; b < NB; ++b) {
      if (relu) acc[p][b] = acc[p][b] > 0.f ? acc[p][b] : V8{};
      store8(o + 8 * b, acc[p][b]);
    }
  }
}

template <int NB>
[[gnu::always_inline]] inline void conv_row(const float* __restrict pad, int w, int cin, const float* __restrict packed,
                                            const float* __restrict bias, int cout, bool relu, int y, int co0,
                                            float* __restrict out) noexcept {
  constexpr int kP = NB >= 4 ? 2 : 4;  // about eight sums in flight
  int x = 0;
  for (; x + kP <= w; x += kP) conv_pixels<kP, NB>(pad, w, cin, packed, bias, cout, relu, y, x, co0, out);
  for (; x < w; ++x) conv_pixels<1, NB>(pad, w, cin, packed, bias, cout, relu, y, x, co0, out);
}

// packed: [ky][kx][ci][co]; cout a multiple of 8 (finish() checks).
RAPPORT_CNN_KERNEL
void conv3x3(const float* __restrict in, int h, int w, int cin, const float* __restrict packed,
             const float* __restrict bias, int cout, bool relu, float* __restrict pad, float* __restrict out) noexcept {
  const std::ptrdiff_t row = static_cast<std::ptrdiff_t>(w + 2) * cin;
  std::fill(pad, pad + (h + 2) * row, 0.f);
  for (int y = 0; y < h; ++y)
    std::copy(in + static_cast<std::ptrdiff_t>(y) * w * cin, in + static_cast<std::ptrdiff_t>(y + 1) * w * cin,
              pad + (y + 1) * row + cin);
  for (int y = 0; y < h; ++y) {
    int co = 0;
    for (; co + 32 <= cout; co += 32) conv_row<4>(pad, w, cin, packed, bias, cout, relu, y, co, out);
    for (; co + 8 <= cout; co += 8) conv_row<1>(pad, w, cin, packed, bias, cout, relu, y, co, out);
  }
}

// Eight partial sums per output (the compiler may not reorder a float sum
// itself), then the remainder.
RAPPORT_CNN_KERNEL
void linear(const float* __restrict in, int n_in, const float* __restrict weights, const float* __restrict bias,
            int n_out, bool relu, float* __restrict out) noexcept {
  for (int o = 0; o < n_out; ++o) {
    const float* wr = weights + static_cast<std::ptrdiff_t>(o) * n_in;
    V8 acc{};
    int i = 0;
    for (; i + 8 <= n_in; i += 8) {
      acc += load8(wr + i) * load8(in + i);
    }
    float s = bias[o];
    for (int k = 0; k < 8; ++k) s += acc[k];
    for (; i < n_in; ++i) s += wr[i] * in[i];
    out[o] = relu ? std::max(s, 0.f) : s;
  }
}

void maxpool2(const float* __restrict in, int h, int w, int c, float* __restrict out) noexcept {
  const int oh = h / 2, ow = w / 2;
  for (int y = 0; y < oh; ++y)
    for (int x = 0; x < ow; ++x) {
      const float* a = in + (static_cast<std::ptrdiff_t>(2 * y) * w + 2 * x) * c;
      const float* b = a + static_cast<std::ptrdiff_t>(w) * c;
      float* o = out + (static_cast<std::ptrdiff_t>(y) * ow + x) * c;
      for (int k = 0; k < c; ++k) o[k] = std::max(std::max(a[k], a[k + c]), std::max(b[k], b[k + c]));
    }
}

}  // namespace

Status Cnn::finish() {
  if (c_ < 1 || h_ < 1 || w_ < 1) return Status::error("cnn: the input needs channels, height and width");
  int c = c_, h = h_, w = w_;
  bool flat = false;
  std::size_t biggest = static_cast<std::size_t>(c * h * w), pad = 1;
  macs_ = 0;
  for (std::size_t i = 0; i < layers_.size(); ++i) {
    Layer& l = layers_[i];
    const std::string at = "cnn: layer " + std::to_string(i) + " (" + kind_name(l.kind) + "): ";
    l.h = h;
    l.w = w;
    switch (l.kind) {
      case Kind::Conv3x3:
        if (flat) return Status::error(at + "a convolution after the features were flattened");
        if (l.in != c || l.out < 1)
          return Status::error(at + "takes " + std::to_string(l.in) + " channels, gets " + std::to_string(c));
        if (l.out % 8 != 0)
          return Status::error(at + "output channels must be a multiple of 8 (the kernel's vector width)");
        if (l.weights.size() != static_cast<std::size_t>(l.out * l.in * 9) ||
            l.bias.size() != static_cast<std::size_t>(l.out))
          return Status::error(at + "weights must be out x in x 3 x 3 and bias out");
        macs_ += 9LL * l.in * l.out * h * w;
        pad = std::max(pad, static_cast<std::size_t>((h + 2) * (w + 2) * l.in));
        l.packed.assign(l.weights.size(), 0.f);
        for (int co = 0; co < l.out; ++co)
          for (int ci = 0; ci < l.in; ++ci)
            for (int k = 0; k < 9; ++k)
              l.packed[(static_cast<std::size_t>(k) * static_cast<std::size_t>(l.in) + static_cast<std::size_t>(ci)) *
                           static_cast<std::size_t>(l.out) +
                       static_cast<std::size_t>(co)] =
                  l.weights[(static_cast<std::size_t>(co) * static_cast<std::size_t>(l.in) +
                             static_cast<std::size_t>(ci)) *
                                9 +
                            static_cast<std::size_t>(k)];
        c = l.out;
        break;
      case Kind::MaxPool2:
        if (flat || h < 2 || w < 2) return Status::error(at + "needs a plane of at least 2x2");
        l.in = l.out = c;
        h /= 2;
        w /= 2;
        break;
      case Kind::Gap:
        if (flat) return Status::error(at + "the features are flat already");
        l.in = l.out = c;
        h = w = 1;
        flat = true;
        break;
      case Kind::Flatten:
        if (flat) return Status::error(at + "the features are flat already");
        l.in = l.out = c * h * w;
        c = l.out;
        h = w = 1;
        flat = true;
        break;
      case Kind::Linear:
        if (!flat && (h != 1 || w != 1)) return Status::error(at + "needs flat features (gap or flatten before it)");
        flat = true;
        if (l.in != c || l.out < 1)
          return Status::error(at + "takes " + std::to_string(l.in) + " features, gets " + std::to_string(c));
        if (l.weights.size() != static_cast<std::size_t>(l.out * l.in) ||
            l.bias.size() != static_cast<std::size_t>(l.out))
          return Status::error(at + "weights must be out x in and bias out");
        macs_ += static_cast<long long>(l.in) * l.out;
        c = l.out;
        break;
    }
    for (float v : l.weights)
      if (!std::isfinite(v)) return Status::error(at + "non-finite weights");
    for (float v : l.bias)
      if (!std::isfinite(v)) return Status::error(at + "non-finite bias");
    biggest = std::max(biggest, static_cast<std::size_t>(c * h * w));
  }
  if (!flat) return Status::error("cnn: the last layer must give flat outputs (gap, flatten or linear)");
  outputs_ = c;
  a_.assign(biggest, 0.f);
  b_.assign(biggest, 0.f);
  padded_.assign(pad, 0.f);
  return Status::ok();
}

Result<Cnn> Cnn::assemble(int channels, int height, int width, std::vector<Layer> layers) {
  Cnn n;
  n.c_ = channels;
  n.h_ = height;
  n.w_ = width;
  n.layers_ = std::move(layers);
  if (Status s = n.finish(); !s) return s;
  return n;
}

Result<Cnn> Cnn::parse(const std::string& text, const std::string& origin) {
  std::vector<Layer> layers;
  int c = 0, h = 0, w = 0;
  try {
    cv::FileStorage fs(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
    if (!fs.isOpened()) return Result<Cnn>::error(origin + ": not an OpenCV FileStorage file");
    c = static_cast<int>(fs["input_channels"]);
    h = static_cast<int>(fs["input_height"]);
    w = static_cast<int>(fs["input_width"]);
    const cv::FileNode list = fs["layers"];
    if (!list.isSeq()) return Result<Cnn>::error(origin + ": 'layers' must be a sequence");
    for (const cv::FileNode& node : list) {
      Layer l;
      std::string kind;
      node["type"] >> kind;
      if (kind == "conv3x3") l.kind = Kind::Conv3x3;
      else if (kind == "maxpool2") l.kind = Kind::MaxPool2;
      else if (kind == "gap") l.kind = Kind::Gap;
      else if (kind == "flatten") l.kind = Kind::Flatten;
      else if (kind == "linear") l.kind = Kind::Linear;
      else
        return Result<Cnn>::error(origin + ": layer " + std::to_string(layers.size()) + ": type '" + kind +
                                  "' is not conv3x3, maxpool2, gap or linear");
      l.in = static_cast<int>(node["in"]);
      l.out = static_cast<int>(node["out"]);
      l.relu = static_cast<int>(node["relu"]) != 0;
      cv::Mat wm, bm;
      node["weights"] >> wm;
      node["bias"] >> bm;
      if (!wm.empty()) {
        wm.convertTo(wm, CV_32F);
        wm = wm.reshape(1, 1);
        l.weights.assign(wm.ptr<float>(), wm.ptr<float>() + wm.total());
      }
      if (!bm.empty()) {
        bm.convertTo(bm, CV_32F);
        bm = bm.reshape(1, 1);
        l.bias.assign(bm.ptr<float>(), bm.ptr<float>() + bm.total());
      }
      layers.push_back(std::move(l));
    }
  } catch (const cv::Exception& e) {
    return Result<Cnn>::error(origin + ": " + hal::opencv_error(e));
  }
  auto n = assemble(c, h, w, std::move(layers));
  if (!n) return Result<Cnn>::error(origin + ": " + n.message());
  return n;
}

void Cnn::forward(std::span<const float> input, std::span<float> out) const noexcept {
  float* cur = a_.data();
  float* next = b_.data();
  // The input comes channels first (PyTorch's order): to height x width x channels.
  const int plane = h_ * w_;
  for (int ch = 0; ch < c_; ++ch)
    for (int i = 0; i < plane; ++i) cur[i * c_ + ch] = input[static_cast<std::size_t>(ch * plane + i)];
  int c = c_;
  for (const Layer& l : layers_) {
    switch (l.kind) {
      case Kind::Conv3x3:
        conv3x3(cur, l.h, l.w, l.in, l.packed.data(), l.bias.data(), l.out, l.relu, padded_.data(), next);
        c = l.out;
        break;
      case Kind::MaxPool2: maxpool2(cur, l.h, l.w, c, next); break;
      case Kind::Gap: {
        const int n = l.h * l.w;
        for (int ch = 0; ch < c; ++ch) next[ch] = 0.f;
        for (int i = 0; i < n; ++i)
          for (int ch = 0; ch < c; ++ch) next[ch] += cur[i * c + ch];
        for (int ch = 0; ch < c; ++ch) next[ch] /= static_cast<float>(n);
        break;
      }
      case Kind::Flatten: {  // back to channels first, the order the next layer was trained on
        const int n = l.h * l.w;
        for (int ch = 0; ch < c; ++ch)
          for (int i = 0; i < n; ++i) next[ch * n + i] = cur[i * c + ch];
        c = l.out;
        break;
      }
      case Kind::Linear:
        linear(cur, l.in, l.weights.data(), l.bias.data(), l.out, l.relu, next);
        c = l.out;
        break;
    }
    std::swap(cur, next);
  }
  std::copy(cur, cur + outputs_, out.begin());
}

}  // namespace rapport::perception::learning
