#pragma once
// Dense row-major images. Image<T> holds width*height*channels values of T; pixel (u, v) channel c
// is at data[(v * width + u) * channels + c].

#include <cassert>
#include <cstdint>
#include <vector>

namespace occamview {

template <typename T>
class Image {
 public:
  Image() = default;
  Image(int width, int height, int channels = 1, T fill = T{})
      : width_(width), height_(height), channels_(channels), data_(static_cast<std::size_t>(width) * height * channels, fill) {}

  int width() const { return width_; }
  int height() const { return height_; }
  int channels() const { return channels_; }
  bool empty() const { return data_.empty(); }
  std::size_t size() const { return data_.size(); }

  T& at(int u, int v, int c = 0) {
    assert(u >= 0 && u < width_ && v >= 0 && v < height_ && c >= 0 && c < channels_);
    return data_[(static_cast<std::size_t>(v) * width_ + u) * channels_ + c];
  }
  const T& at(int u, int v, int c = 0) const {
    assert(u >= 0 && u < width_ && v >= 0 && v < height_ && c >= 0 && c < channels_);
    return data_[(static_cast<std::size_t>(v) * width_ + u) * channels_ + c];
  }
  T* data() { return data_.data(); }
  const T* data() const { return data_.data(); }
  std::vector<T>& values() { return data_; }
  const std::vector<T>& values() const { return data_; }

 private:
  int width_ = 0;
  int height_ = 0;
  int channels_ = 0;
  std::vector<T> data_;
};

using ImageRgb8 = Image<std::uint8_t>;      ///< 3 channels, sRGB-ish 0..255
using DepthImage = Image<float>;            ///< 1 channel, z-depth in metres, 0 = invalid
using InstanceImage = Image<std::int32_t>;  ///< 1 channel, instance id, -1 = no hit

}  // namespace occamview
