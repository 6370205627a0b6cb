// The same network in rapport's Cnn and in OpenCV's DNN module, built from
// one list of layers: the parity test's and the benchmark's peer.
#pragma once

#include <random>
#include <vector>

#include <opencv2/dnn.hpp>

#include "rapport/perception/learning/cnn.hpp"

namespace rapport::test {

using perception::learning::Cnn;

// conv3x3 widths with a 2x2 max-pool between them, then flatten (or gap),
// a hidden linear layer with ReLU and a linear output: the face-cue shape.
inline std::vector<Cnn::Layer> face_net_layers(std::vector<int> widths, int hw, int hidden, int outputs, bool gap,
                                               unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0.f, 1.f);
  std::vector<Cnn::Layer> layers;
  int c = 1;
  for (std::size_t i = 0; i < widths.size(); ++i) {
    Cnn::Layer l;
    l.kind = Cnn::Kind::Conv3x3;
    l.in = c;
    l.out = widths[i];
    l.relu = true;
    const float scale = std::sqrt(2.f / static_cast<float>(9 * c));
    for (int k = 0; k < l.out * l.in * 9; ++k) l.weights.push_back(g(rng) * scale);
    for (int k = 0; k < l.out; ++k) l.bias.push_back(0.1f * g(rng));
    layers.push_back(std::move(l));
    c = widths[i];
    if (i + 1 < widths.size()) {
      Cnn::Layer p;
      p.kind = Cnn::Kind::MaxPool2;
      layers.push_back(p);
      hw /= 2;
    }
  }
  Cnn::Layer f;
  f.kind = gap ? Cnn::Kind::Gap : Cnn::Kind::Flatten;
  layers.push_back(f);
  int features = gap ? c : c * hw * hw;
  for (int n : {hidden, outputs}) {
    Cnn::Layer l;
    l.kind = Cnn::Kind::Linear;
    l.in = features;
    l.out = n;
    l.relu = n == hidden;
    const float scale = std::sqrt(2.f / static_cast<float>(features));
    for (int k = 0; k < l.out * l.in; ++k) l.weights.push_back(g(rng) * scale);
    for (int k = 0; k < l.out; ++k) l.bias.push_back(0.1f * g(rng));
    layers.push_back(std::move(l));
    features = n;
  }
  return layers;
}

inline cv::dnn::Net opencv_net(const Cnn& cnn) {
  cv::dnn::Net net;
  int i = 0;
  for (const Cnn::Layer& l : cnn.layers()) {
    const std::string name = "l" + std::to_string(i++);
    cv::dnn::LayerParams p;
    switch (l.kind) {
      case Cnn::Kind::Conv3x3: {
        p.set("kernel_size", 3);
        p.set("pad", 1);
        p.set("num_output", l.out);
        p.set("bias_term", true);
        const int shape[] = {l.out, l.in, 3, 3};
        p.blobs.push_back(cv::Mat(4, shape, CV_32F, const_cast<float*>(l.weights.data())).clone());
        p.blobs.push_back(cv::Mat(1, l.out, CV_32F, const_cast<float*>(l.bias.data())).clone());
        net.addLayerToPrev(name, "Convolution", p);
        break;
      }
      case Cnn::Kind::MaxPool2:
        p.set("pool", "max");
        p.set("kernel_size", 2);
        p.set("stride", 2);
        p.set("ceil_mode", false);
        net.addLayerToPrev(name, "Pooling", p);
        break;
      case Cnn::Kind::Gap:
        p.set("pool", "ave");
        p.set("global_pooling", true);
        net.addLayerToPrev(name, "Pooling", p);
        {
          cv::dnn::LayerParams fl;
          net.addLayerToPrev(name + "f", "Flatten", fl);
        }
        break;
      case Cnn::Kind::Flatten: net.addLayerToPrev(name, "Flatten", p); break;
      case Cnn::Kind::Linear:
        p.set("num_output", l.out);
        p.set("bias_term", true);
        p.blobs.push_back(cv::Mat(l.out, l.in, CV_32F, const_cast<float*>(l.weights.data())).clone());
        p.blobs.push_back(cv::Mat(1, l.out, CV_32F, const_cast<float*>(l.bias.data())).clone());
        net.addLayerToPrev(name, "InnerProduct", p);
        break;
    }
    if (l.relu) {
      cv::dnn::LayerParams r;
      net.addLayerToPrev(name + "r", "ReLU", r);
    }
  }
  net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  return net;
}

}  // namespace rapport::test
