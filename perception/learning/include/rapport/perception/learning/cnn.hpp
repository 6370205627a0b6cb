// A small convolutional network evaluated without allocating: the stronger
// face-cue method beside the thesis' PCA + SVM. Trained offline (PyTorch,
// tools/rapport-train/cnn), exported as OpenCV FileStorage, and run here by
// a fixed-size forward pass whose buffers are sized at load.
//
// Layers, in order (NCHW, batch 1, float):
//   conv3x3   in -> out channels, padding 1, stride 1 (batch norm folded in), optional ReLU
//   maxpool2  2x2, stride 2 (odd sizes drop the last row/column, as PyTorch)
//   gap       global average pool: C x H x W -> C
//   flatten   C x H x W -> C*H*W, in that order (PyTorch's flatten(1))
//   linear    in -> out, optional ReLU
#pragma once

#include <span>
#include <string>
#include <vector>

#include "rapport/hal/status.hpp"

namespace rapport::perception::learning {

class Cnn {
 public:
  enum class Kind { Conv3x3, MaxPool2, Gap, Flatten, Linear };
  struct Layer {
    Kind kind = Kind::Conv3x3;
    int in = 0, out = 0;  // channels or features
    bool relu = false;
    std::vector<float> weights;  // conv: out x in x 3 x 3; linear: out x in
    std::vector<float> bias;     // out
    std::vector<float> packed;   // conv, filled by finish(): [ky][kx][in][out]
    // Shapes, filled by finish(): the layer's input H x W.
    int h = 0, w = 0;
  };

  // OpenCV FileStorage text; `origin` names it in messages.
  static Result<Cnn> parse(const std::string& text, const std::string& origin);
  // From parts (tests, tools): checks the chain of shapes.
  static Result<Cnn> assemble(int channels, int height, int width, std::vector<Layer> layers);

  int input_channels() const noexcept { return c_; }
  int input_height() const noexcept { return h_; }
  int input_width() const noexcept { return w_; }
  int outputs() const noexcept { return outputs_; }
  long long multiply_adds() const noexcept { return macs_; }
  const std::vector<Layer>& layers() const noexcept { return layers_; }

  // input: channels x height x width floats; out: outputs() floats.
  // Not reentrant (the activations live in the object). No allocation.
  void forward(std::span<const float> input, std::span<float> out) const noexcept;

 private:
  Status finish();

  int c_ = 1, h_ = 0, w_ = 0, outputs_ = 0;
  long long macs_ = 0;
  std::vector<Layer> layers_;
  mutable std::vector<float> a_, b_;   // ping-pong activations
  mutable std::vector<float> padded_;  // one zero-padded input plane set
};

}  // namespace rapport::perception::learning
