#include "voxplore/core/depth_image.hpp"

#include <string>

#include "voxplore/core/error.hpp"

namespace voxplore {

DepthImage::DepthImage(int width, int height, float fill_m) : width_(width), height_(height) {
  if (width <= 0 || height <= 0)
    throw InvalidArgument("depth image size " + std::to_string(width) + "x" + std::to_string(height) +
                          " is invalid; both sides must be positive");
  data_.assign(static_cast<std::size_t>(width) * height, fill_m);
}

}  // namespace voxplore
