// The harness of the onboard contract's checked decoding and conversions (msgs/lcm_convert):
// bytes from the network, as a hostile or broken peer would send them.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "fuzz/harnesses.hpp"
#include "lcm_convert.hpp"

namespace voxplore::fuzz {
namespace {

[[noreturn]] void finding(const std::string& what) {
  std::fprintf(stderr, "fuzz_lcm: %s\n", what.c_str());
  std::abort();
}

template <class M>
bool decoded(const std::uint8_t* data, std::size_t size, M* m) {
  std::string why;
  const bool ok = msgs::decode(data, static_cast<int>(size), m, &why);
  if (!ok && why.empty()) finding("a message refused without a reason");
  return ok;
}

}  // namespace

int fuzzLcm(const std::uint8_t* data, std::size_t size) {
  if (size == 0 || size > (1u << 30)) return 0;
  const std::uint8_t* b = data + 1;
  const std::size_t n = size - 1;
  std::string why;
  try {
    switch (data[0] % 5) {
      case 0: {
        voxplore_msgs::depth_image_t m;
        if (!decoded(b, n, &m)) break;
        msgs::DepthFrame f;
        if (msgs::fromMessage(m, &f, &why)) {
          if (f.depth_m.width() != m.width || f.depth_m.height() != m.height) finding("a frame of another size than its message");
          for (std::size_t i = 0; i < f.depth_m.size(); ++i)
            if (!(std::isfinite(f.depth_m.data()[i]) && f.depth_m.data()[i] >= 0.0f)) finding("an accepted frame with a NaN or negative reading");
          f.camera.validate();  // throws (a finding below) if the accepted camera is not one
          if (!rigidTransformError(f.camera.T_BC, 1e-6).empty()) finding("an accepted mount that is not rigid");
        } else if (why.empty()) {
          finding("a depth message refused without a reason");
        }
        break;
      }
      case 1: {
        voxplore_msgs::odometry_t m;
        if (!decoded(b, n, &m)) break;
        msgs::Odometry o;
        if (msgs::fromMessage(m, &o, &why)) {
          if (!rigidTransformError(o.T_WB, 1e-6).empty()) finding("an accepted pose that is not rigid");
          if (!o.v_W.allFinite() || !o.omega_B.allFinite()) finding("an accepted odometry with a non-finite rate");
        } else if (why.empty()) {
          finding("an odometry message refused without a reason");
        }
        break;
      }
      case 2: {
        voxplore_msgs::reference_t m;
        if (!decoded(b, n, &m)) break;
        msgs::Reference r;
        if (msgs::fromMessage(m, &r, &why) && !r.flat.allFinite()) finding("an accepted reference that is not finite");
        break;
      }
      case 3: {
        voxplore_msgs::vehicle_state_t v;
        decoded(b, n, &v);
        voxplore_msgs::operator_command_t c;
        decoded(b, n, &c);
        break;
      }
      case 4: {
        voxplore_msgs::mission_state_t s;
        decoded(b, n, &s);
        voxplore_msgs::planner_status_t p;
        decoded(b, n, &p);
        voxplore_msgs::map_summary_t ms;
        decoded(b, n, &ms);
        voxplore_msgs::command_ack_t a;
        decoded(b, n, &a);
        voxplore_msgs::sim_clock_t k;
        decoded(b, n, &k);
        break;
      }
    }
  } catch (const std::exception& e) {
    finding(std::string("an exception escaped: ") + e.what());
  }
  return 0;
}

}  // namespace voxplore::fuzz
