// Depth image: z-depth in metres per pixel, row-major, 0 = no return.
#pragma once

#include <cstddef>
#include <vector>

namespace voxplore {

class DepthImage {
 public:
  DepthImage() = default;
  /// Throws InvalidArgument unless both sizes are positive.
  DepthImage(int width, int height, float fill_m = 0.0f);

  int width() const { return width_; }
  int height() const { return height_; }
  std::size_t size() const { return data_.size(); }

  float at(int u, int v) const { return data_[static_cast<std::size_t>(v) * width_ + u]; }
  float& at(int u, int v) { return data_[static_cast<std::size_t>(v) * width_ + u]; }
  const float* row(int v) const { return data_.data() + static_cast<std::size_t>(v) * width_; }
  float* row(int v) { return data_.data() + static_cast<std::size_t>(v) * width_; }
  const float* data() const { return data_.data(); }
  float* data() { return data_.data(); }

 private:
  int width_ = 0;
  int height_ = 0;
  std::vector<float> data_;
};

}  // namespace voxplore
