// The harness of voxplore-map's readers (apps/map/rgbd_dataset.hpp, map_tool.hpp).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "fuzz/harnesses.hpp"
#include "map_tool.hpp"
#include "rgbd_dataset.hpp"
#include "voxplore/core/error.hpp"

namespace voxplore::fuzz {
namespace {

[[noreturn]] void finding(const std::string& what) {
  std::fprintf(stderr, "fuzz_dataset: %s\n", what.c_str());
  std::abort();
}

}  // namespace

int fuzzDataset(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    switch (data[0] % 3) {
      case 0: {
        const std::vector<maptool::StampedPose> tr = maptool::parseTumTrajectory(text, "groundtruth.txt");
        for (std::size_t i = 0; i < tr.size(); ++i) {
          if (!std::isfinite(tr[i].t_s) || !tr[i].p_W.allFinite() || std::abs(tr[i].q_WC.norm() - 1.0) > 1e-9 ||
              (i > 0 && !(tr[i].t_s > tr[i - 1].t_s)))
            finding("an accepted trajectory with a non-finite value, a quaternion off unit norm or time not increasing");
        }
        if (tr.empty()) break;
        // Poses at the ends, between samples and beyond: a rotation whenever one is given.
        const double stamps[] = {tr.front().t_s - 0.01, tr.front().t_s, 0.5 * (tr.front().t_s + tr.back().t_s),
                                 tr.back().t_s, tr.back().t_s + 0.03};
        for (const double t : stamps) {
          Transform T;
          std::string why;
          if (maptool::poseAt(tr, t, maptool::TumAssociation{}, &T, &why)) {
            if (!rigidTransformError(T, 1e-6).empty()) finding("poseAt gave a pose that is not rigid");
          } else if (why.empty()) {
            finding("poseAt refused a stamp without a reason");
          }
        }
        break;
      }
      case 1: {
        const Transform T = maptool::parseSevenScenesPose(text, "frame-000000.pose.txt");
        if (!T.matrix().allFinite()) finding("an accepted pose with a non-finite entry");
        const Transform R = orthonormalisedPose(T, "pose");  // throws InvalidArgument, a voxplore error
        if (!rigidTransformError(R, 1e-6).empty()) finding("orthonormalisedPose returned a non-rigid pose");
        break;
      }
      default: {
        maptool::MapToolConfig c = maptool::parseMapToolConfig(text, "map.yaml");
        c.dataset_dir = "x";
        c.validate();
        // Documented: a validated camera builds. A distorted camera's table costs time linear
        // in its pixels (up to 3 s for 640 × 480 under the sanitizers with a lens far from a
        // real one): built up to 128 K pixels, so that the 10 s limit per input finds loops,
        // not large images.
        if (static_cast<long long>(c.camera.width_px) * c.camera.height_px <= (1LL << 17)) {
          const PinholeCamera cam(c.camera);
          (void)cam;
        }
        break;
      }
    }
  } catch (const Error& e) {
    if (std::string(e.what()).empty()) finding("an error without a message");
  } catch (const std::exception& e) {
    finding(std::string("an exception that is not a voxplore error: ") + e.what());
  } catch (...) {
    finding("an exception that is not a std::exception");
  }
  return 0;
}

}  // namespace voxplore::fuzz
