#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace relnav {

// Dense row-major HxWxC pixels owned elsewhere (a slot of a caller's batch
// array, say): what renderers draw into.
template <typename T>
struct ImageSpan {
  T* data = nullptr;
  int height = 0, width = 0, channels = 0;
  bool empty() const { return data == nullptr || height == 0 || width == 0; }
  T* at(int y, int x) const { return data + (static_cast<size_t>(y) * width + x) * channels; }
};

// Dense row-major HxWxC image.
template <typename T>
struct Image {
  int height = 0, width = 0, channels = 0;
  std::vector<T> data;

  void resize(int h, int w, int c) {
    height = h;
    width = w;
    channels = c;
    data.resize(static_cast<size_t>(h) * w * c);
  }
  bool empty() const { return data.empty(); }
  ImageSpan<T> span() { return {data.data(), height, width, channels}; }
  T* at(int y, int x) { return &data[(static_cast<size_t>(y) * width + x) * channels]; }
  const T* at(int y, int x) const { return &data[(static_cast<size_t>(y) * width + x) * channels]; }
  bool operator==(const Image& o) const {
    return height == o.height && width == o.width && channels == o.channels && data == o.data;
  }
};

using ImageU8 = Image<uint8_t>;  // RGB, 3 channels
using ImageF32 = Image<float>;   // depth in metres, 1 channel
using ImageU16 = Image<uint16_t>;  // instance ids (segmentation), 1 channel

}  // namespace relnav
