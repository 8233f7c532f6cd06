#include "lcm_convert.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <limits>
#include <sstream>
#include <vector>

#include "voxplore/core/error.hpp"

namespace voxplore::msgs {

namespace {

bool refuse(std::string* why, const std::string& text) {
  if (why != nullptr) *why = text;
  return false;
}

bool finite3(const double v[3]) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); }

void put3(const Vec3& v, double out[3]) {
  for (int i = 0; i < 3; ++i) out[i] = v[i];
}
Vec3 get3(const double v[3]) { return Vec3(v[0], v[1], v[2]); }

bool littleEndianHost() {
  const std::uint16_t one = 1;
  unsigned char b[2];
  std::memcpy(b, &one, 2);
  return b[0] == 1;
}

std::uint32_t bigEndian32(const unsigned char* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | std::uint32_t{p[3]};
}

template <class M>
bool decodeChecked(const void* data, int size, M* message, const char* type, std::string* why) {
  if (data == nullptr || size < 8) return refuse(why, std::string(type) + ": " + std::to_string(size) + " bytes, fewer than the type hash");
  try {
    const int used = message->decode(data, 0, size);
    if (used < 0)
      return refuse(why, std::string(type) + ": the bytes do not decode (another type, a different version of it, or truncated)");
    if (used != size)
      return refuse(why, std::string(type) + ": " + std::to_string(size - used) + " bytes left over after the message");
  } catch (const std::exception& e) {
    return refuse(why, std::string(type) + ": hostile lengths in the bytes (" + e.what() + ")");
  }
  return true;
}

}  // namespace

voxplore_msgs::header_t header(TimeNs t, std::int64_t seq, const std::string& frame_id) {
  voxplore_msgs::header_t h;
  h.stamp_ns = t;
  h.seq = seq;
  h.frame_id = frame_id;
  return h;
}

void toWxyz(const Mat3& R, double q[4]) {
  Eigen::Quaterniond e(R);
  e.normalize();
  if (e.w() < 0.0) e.coeffs() = -e.coeffs();  // one of the two signs, always the same
  q[0] = e.w();
  q[1] = e.x();
  q[2] = e.y();
  q[3] = e.z();
}

bool fromWxyz(const double q[4], Mat3* R) {
  for (int i = 0; i < 4; ++i)
    if (!std::isfinite(q[i])) return false;
  Eigen::Quaterniond e(q[0], q[1], q[2], q[3]);
  const double n = e.norm();
  if (!(std::abs(n - 1.0) <= 1e-3)) return false;
  e.coeffs() /= n;
  *R = e.toRotationMatrix();
  return true;
}

// ---- depth ------------------------------------------------------------------------------

voxplore_msgs::depth_image_t toMessage(const DepthFrame& f, DepthEncoding encoding, double scale_m) {
  voxplore_msgs::depth_image_t m;
  m.header = header(f.stamp_ns, f.seq, "camera");
  const CameraConfig& c = f.camera;
  m.width = f.depth_m.width();
  m.height = f.depth_m.height();
  m.fx = c.fx_px;
  m.fy = c.fy_px;
  m.cx = c.cx_px;
  m.cy = c.cy_px;
  const double k[5] = {c.distortion.k1, c.distortion.k2, c.distortion.p1, c.distortion.p2, c.distortion.k3};
  std::copy(k, k + 5, m.distortion);
  m.d_min_m = c.d_min_m;
  m.d_max_m = c.d_max_m;
  put3(c.T_BC.translation(), m.p_BC_m);
  toWxyz(c.T_BC.rotation(), m.q_BC);
  m.no_return_is_far = f.no_return_is_far;
  const std::size_t n = f.depth_m.size();
  if (encoding == DepthEncoding::kFloat32) {
    m.encoding = voxplore_msgs::depth_image_t::ENCODING_FLOAT32;
    m.depth_scale_m = 1.0;
    m.data.resize(4 * n);
    for (std::size_t i = 0; i < n; ++i) {
      std::uint32_t bits;
      std::memcpy(&bits, f.depth_m.data() + i, 4);
      for (int b = 0; b < 4; ++b) m.data[4 * i + b] = static_cast<std::uint8_t>(bits >> (8 * b));
    }
  } else {
    m.encoding = voxplore_msgs::depth_image_t::ENCODING_UINT16;
    m.depth_scale_m = scale_m;
    m.data.resize(2 * n);
    for (std::size_t i = 0; i < n; ++i) {
      const double d = f.depth_m.data()[i];
      std::uint16_t raw = 0;
      if (std::isfinite(d) && d > 0.0) raw = static_cast<std::uint16_t>(std::min(65535.0, std::round(d / scale_m)));
      m.data[2 * i] = static_cast<std::uint8_t>(raw & 0xff);
      m.data[2 * i + 1] = static_cast<std::uint8_t>(raw >> 8);
    }
  }
  m.data_size = static_cast<std::int32_t>(m.data.size());
  return m;
}

bool fromMessage(const voxplore_msgs::depth_image_t& m, DepthFrame* f, std::string* why) {
  if (m.width < 1 || m.height < 1 || static_cast<std::int64_t>(m.width) * m.height > kMaxDepthPixels) {
    std::ostringstream os;
    os << "depth image: " << m.width << " x " << m.height << " pixels (each side at least 1, at most "
       << kMaxDepthPixels << " pixels)";
    return refuse(why, os.str());
  }
  const std::int64_t n = static_cast<std::int64_t>(m.width) * m.height;
  int bytes_per_sample = 0;
  if (m.encoding == voxplore_msgs::depth_image_t::ENCODING_FLOAT32) bytes_per_sample = 4;
  else if (m.encoding == voxplore_msgs::depth_image_t::ENCODING_UINT16) bytes_per_sample = 2;
  else return refuse(why, "depth image: unknown encoding " + std::to_string(m.encoding) + " (1 = uint16, 2 = float32)");
  if (m.data_size != static_cast<std::int64_t>(m.data.size()) || m.data_size != n * bytes_per_sample) {
    std::ostringstream os;
    os << "depth image: " << m.data.size() << " bytes of samples, " << m.width << " x " << m.height << " x "
       << bytes_per_sample << " = " << n * bytes_per_sample << " expected";
    return refuse(why, os.str());
  }
  if (m.encoding == voxplore_msgs::depth_image_t::ENCODING_UINT16 && !(m.depth_scale_m > 0.0 && m.depth_scale_m <= 1.0))
    return refuse(why, "depth image: depth_scale_m " + std::to_string(m.depth_scale_m) + " outside (0, 1] m");
  CameraConfig c;
  c.width_px = m.width;
  c.height_px = m.height;
  c.fx_px = m.fx;
  c.fy_px = m.fy;
  c.cx_px = m.cx;
  c.cy_px = m.cy;
  c.d_min_m = m.d_min_m;
  c.d_max_m = m.d_max_m;
  c.distortion = BrownConrady{m.distortion[0], m.distortion[1], m.distortion[2], m.distortion[3], m.distortion[4]};
  Mat3 R_BC;
  if (!fromWxyz(m.q_BC, &R_BC)) return refuse(why, "depth image: q_BC is not a unit quaternion (norm off by more than 1e-3)");
  if (!finite3(m.p_BC_m)) return refuse(why, "depth image: p_BC_m is not finite");
  c.T_BC = Transform::Identity();
  c.T_BC.linear() = R_BC;
  c.T_BC.translation() = get3(m.p_BC_m);
  try {
    c.validate();
  } catch (const Error& e) {
    return refuse(why, std::string("depth image: ") + e.what());
  }
  // Cameras have at least 2 × 2 pixels; a smaller image is refused by validate() above.
  f->stamp_ns = m.header.stamp_ns;
  f->seq = m.header.seq;
  f->camera = c;
  f->no_return_is_far = m.no_return_is_far;
  f->depth_m = DepthImage(m.width, m.height);
  float* out = f->depth_m.data();
  if (bytes_per_sample == 4) {
    if (littleEndianHost()) {
      std::memcpy(out, m.data.data(), static_cast<std::size_t>(4 * n));
    } else {
      for (std::int64_t i = 0; i < n; ++i) {
        const std::uint8_t* b = m.data.data() + 4 * i;
        const std::uint32_t bits = std::uint32_t{b[0]} | (std::uint32_t{b[1]} << 8) | (std::uint32_t{b[2]} << 16) |
                                   (std::uint32_t{b[3]} << 24);
        std::memcpy(out + i, &bits, 4);
      }
    }
    for (std::int64_t i = 0; i < n; ++i)
      if (!(std::isfinite(out[i]) && out[i] > 0.0f)) out[i] = 0.0f;
  } else {
    const double s = m.depth_scale_m;
    for (std::int64_t i = 0; i < n; ++i) {
      const unsigned raw = m.data[2 * i] | (unsigned{m.data[2 * i + 1]} << 8);
      out[i] = static_cast<float>(raw * s);
    }
  }
  return true;
}

// ---- odometry ---------------------------------------------------------------------------

voxplore_msgs::odometry_t toMessage(const Odometry& o) {
  voxplore_msgs::odometry_t m;
  m.header = header(o.stamp_ns, o.seq, "world");
  m.child_frame_id = "body";
  put3(o.T_WB.translation(), m.p_W_m);
  toWxyz(o.T_WB.rotation(), m.q_WB);
  put3(o.v_W, m.v_W_mps);
  put3(o.omega_B, m.omega_B_radps);
  std::fill(m.pose_covariance, m.pose_covariance + 36, 0.0);
  std::fill(m.twist_covariance, m.twist_covariance + 36, 0.0);
  m.pose_covariance[0] = -1.0;  // unknown
  m.twist_covariance[0] = -1.0;
  m.estimator_status = o.estimator_status;
  return m;
}

bool fromMessage(const voxplore_msgs::odometry_t& m, Odometry* o, std::string* why) {
  if (!finite3(m.p_W_m)) return refuse(why, "odometry: p_W_m is not finite");
  if (!finite3(m.v_W_mps)) return refuse(why, "odometry: v_W_mps is not finite");
  if (!finite3(m.omega_B_radps)) return refuse(why, "odometry: omega_B_radps is not finite");
  Mat3 R;
  if (!fromWxyz(m.q_WB, &R)) return refuse(why, "odometry: q_WB is not a unit quaternion (norm off by more than 1e-3)");
  o->stamp_ns = m.header.stamp_ns;
  o->seq = m.header.seq;
  o->T_WB = Transform::Identity();
  o->T_WB.linear() = R;
  o->T_WB.translation() = get3(m.p_W_m);
  o->v_W = get3(m.v_W_mps);
  o->omega_B = get3(m.omega_B_radps);
  o->estimator_status = m.estimator_status;
  return true;
}

// ---- reference --------------------------------------------------------------------------

voxplore_msgs::reference_t toMessage(const Reference& r) {
  voxplore_msgs::reference_t m;
  m.header = header(r.stamp_ns, r.seq, "world");
  m.kind = r.kind;
  put3(r.flat.p_W, m.p_W_m);
  put3(r.flat.v_W, m.v_W_mps);
  put3(r.flat.a_W, m.a_W_mps2);
  put3(r.flat.j_W, m.j_W_mps3);
  m.yaw_rad = r.flat.yaw_rad;
  m.yaw_rate_radps = r.flat.yaw_rate_radps;
  m.q_WB_cmd[0] = 1.0;
  m.q_WB_cmd[1] = m.q_WB_cmd[2] = m.q_WB_cmd[3] = 0.0;
  m.thrust_n = -1.0;
  m.mission_state = r.mission_state;
  return m;
}

bool fromMessage(const voxplore_msgs::reference_t& m, Reference* r, std::string* why) {
  using R = voxplore_msgs::reference_t;
  if (m.kind != R::KIND_POSITION && m.kind != R::KIND_VELOCITY && m.kind != R::KIND_NONE)
    return refuse(why, "reference: unknown kind " + std::to_string(m.kind) + " (1 position, 2 velocity, 3 none)");
  r->stamp_ns = m.header.stamp_ns;
  r->seq = m.header.seq;
  r->kind = m.kind;
  r->mission_state = m.mission_state;
  r->flat = FlatReference{};
  if (m.kind == R::KIND_NONE) return true;
  r->flat.p_W = get3(m.p_W_m);
  r->flat.v_W = get3(m.v_W_mps);
  r->flat.a_W = get3(m.a_W_mps2);
  r->flat.j_W = get3(m.j_W_mps3);
  r->flat.yaw_rad = m.yaw_rad;
  r->flat.yaw_rate_radps = m.yaw_rate_radps;
  if (!r->flat.allFinite()) return refuse(why, "reference: a position, derivative or yaw is not finite");
  return true;
}

// ---- checked decoding -------------------------------------------------------------------

// Each type's layout after its 8-byte hash, as its .lcm file declares it: fixed-size fields,
// strings (int32 length with the NUL, then the bytes) and the depth image's counted bytes.
// The walk checks every length against the buffer before LCM's decoder sees it (the decoder
// overflows on a length of INT32_MIN, throws on one of 0 or less, and sizes an array from its
// count before it checks the buffer). The round-trip tests check the layouts against the types.
namespace {

enum class Field { kString, kCountedBytes };
struct Step {
  int fixed_bytes = 0;          ///< fixed-size fields before `then`
  bool has_then = false;
  Field then = Field::kString;
};

Step fixed(int n) { return Step{n, false, Field::kString}; }
Step str(int before = 0) { return Step{before, true, Field::kString}; }
Step counted(int before) { return Step{before, true, Field::kCountedBytes}; }
// header_t: stamp_ns, seq (int64), frame_id (string).
Step header() { return str(16); }

bool walk(const void* data, int size, std::int64_t hash, const std::vector<Step>& steps, const char* type,
          std::string* why) {
  if (data == nullptr || size < 8) return refuse(why, std::string(type) + ": " + std::to_string(std::max(size, 0)) + " bytes, fewer than the type hash");
  const auto* b = static_cast<const unsigned char*>(data);
  std::uint64_t h = 0;
  for (int i = 0; i < 8; ++i) h = (h << 8) | b[i];
  if (static_cast<std::int64_t>(h) != hash)
    return refuse(why, std::string(type) + ": the bytes do not decode (another type, a different version of it, or truncated)");
  std::int64_t pos = 8;
  for (const Step& st : steps) {
    pos += st.fixed_bytes;
    if (pos > size) return refuse(why, std::string(type) + ": truncated at byte " + std::to_string(size));
    if (!st.has_then) continue;
    if (pos + 4 > size) return refuse(why, std::string(type) + ": truncated at byte " + std::to_string(size));
    const std::int64_t n = static_cast<std::int32_t>(bigEndian32(b + pos));
    pos += 4;
    if (st.then == Field::kString) {
      if (n < 1 || n > size - pos)
        return refuse(why, std::string(type) + ": a string length " + std::to_string(n) + " does not fit in the " +
                               std::to_string(size - pos) + " bytes left");
    } else if (n < 0 || n != size - pos) {
      return refuse(why, std::string(type) + ": the message claims " + std::to_string(n) + " sample bytes, " +
                             std::to_string(size - pos) + " follow");
    }
    pos += n;
  }
  if (pos != size) return refuse(why, std::string(type) + ": " + std::to_string(size - pos) + " bytes left over after the message");
  return true;
}

template <class M>
bool decodeWalked(const void* data, int size, M* m, const std::vector<Step>& steps, const char* type, std::string* why) {
  return walk(data, size, M::getHash(), steps, type, why) && decodeChecked(data, size, m, type, why);
}

}  // namespace

bool decode(const void* d, int n, voxplore_msgs::depth_image_t* m, std::string* why) {
  // width, height (int32); fx fy cx cy, distortion[5], d_min, d_max, p_BC[3], q_BC[4] (double);
  // encoding (int8); depth_scale_m (double); no_return_is_far (boolean); then data_size + data.
  return decodeWalked(d, n, m, {header(), counted(4 + 4 + 8 * (4 + 5 + 2 + 3 + 4) + 1 + 8 + 1)}, "depth_image_t", why);
}
bool decode(const void* d, int n, voxplore_msgs::odometry_t* m, std::string* why) {
  // child_frame_id; p[3] q[4] v[3] omega[3] covariances 2 × 36 (double); estimator_status (int32).
  return decodeWalked(d, n, m, {header(), str(), fixed(8 * (3 + 4 + 3 + 3 + 72) + 4)}, "odometry_t", why);
}
bool decode(const void* d, int n, voxplore_msgs::vehicle_state_t* m, std::string* why) {
  // armed, offboard, landed; mode; voltage, fraction; link_ok; link_age; link.
  return decodeWalked(d, n, m, {header(), str(3), str(8 + 8 + 1 + 8)}, "vehicle_state_t", why);
}
bool decode(const void* d, int n, voxplore_msgs::reference_t* m, std::string* why) {
  // kind (int8); p v a j [3], yaw, yaw rate, q_WB_cmd[4], thrust (double); mission_state.
  return decodeWalked(d, n, m, {header(), str(1 + 8 * (12 + 2 + 4 + 1))}, "reference_t", why);
}
bool decode(const void* d, int n, voxplore_msgs::planner_status_t* m, std::string* why) {
  // planner; iteration (int64), goals, reachable_frontiers (int32), gain, compute (double),
  // success, complete (boolean); reason.
  return decodeWalked(d, n, m, {header(), str(), str(8 + 4 + 4 + 8 + 8 + 1 + 1)}, "planner_status_t", why);
}
bool decode(const void* d, int n, voxplore_msgs::map_summary_t* m, std::string* why) {
  // resolution, box min[3], max[3], explored, occupied (double); three int64.
  return decodeWalked(d, n, m, {header(), fixed(8 * (1 + 3 + 3 + 2) + 8 * 3)}, "map_summary_t", why);
}
bool decode(const void* d, int n, voxplore_msgs::mission_state_t* m, std::string* why) {
  // state, previous (int8); state_name; reason; transitions (int64), elapsed, left, battery
  // (double), overruns, watchdog_trips (int64).
  return decodeWalked(d, n, m, {header(), str(2), str(), fixed(8 + 8 * 3 + 8 * 2)}, "mission_state_t", why);
}
bool decode(const void* d, int n, voxplore_msgs::operator_command_t* m, std::string* why) {
  // command_id (int64), command (int8); source.
  return decodeWalked(d, n, m, {header(), str(8 + 1)}, "operator_command_t", why);
}
bool decode(const void* d, int n, voxplore_msgs::command_ack_t* m, std::string* why) {
  // command_id (int64), command (int8), accepted (boolean); result.
  return decodeWalked(d, n, m, {header(), str(8 + 1 + 1)}, "command_ack_t", why);
}

bool decode(const void* d, int n, voxplore_msgs::sim_clock_t* m, std::string* why) {
  // rate_factor (double).
  return decodeWalked(d, n, m, {header(), fixed(8)}, "sim_clock_t", why);
}

}  // namespace voxplore::msgs
