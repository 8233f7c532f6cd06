#include "voxplore/viz/foxglove_json.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>

namespace voxplore::viz {

std::string base64(const void* data, std::size_t n) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* p = static_cast<const unsigned char*>(data);
  std::string out;
  out.reserve((n + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 3 <= n; i += 3) {
    const std::uint32_t v = (std::uint32_t{p[i]} << 16) | (std::uint32_t{p[i + 1]} << 8) | p[i + 2];
    out.push_back(kAlphabet[(v >> 18) & 63]);
    out.push_back(kAlphabet[(v >> 12) & 63]);
    out.push_back(kAlphabet[(v >> 6) & 63]);
    out.push_back(kAlphabet[v & 63]);
  }
  if (i < n) {
    const std::uint32_t v = (std::uint32_t{p[i]} << 16) | (i + 1 < n ? std::uint32_t{p[i + 1]} << 8 : 0u);
    out.push_back(kAlphabet[(v >> 18) & 63]);
    out.push_back(kAlphabet[(v >> 12) & 63]);
    out.push_back(i + 1 < n ? kAlphabet[(v >> 6) & 63] : '=');
    out.push_back('=');
  }
  return out;
}

void appendNumber(std::string& out, double v) {
  if (!std::isfinite(v)) v = 0.0;
  if (v == 0.0) v = 0.0;  // no "-0"
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

void appendString(std::string& out, std::string_view s) {
  out.push_back('"');
  for (const char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          static constexpr char kHex[] = "0123456789abcdef";
          out += "\\u00";
          out.push_back(kHex[(c >> 4) & 0xF]);
          out.push_back(kHex[c & 0xF]);
        } else {
          out.push_back(c);
        }
    }
  }
  out.push_back('"');
}

Rgba colorMap(double s) {
  if (!std::isfinite(s)) s = 0.0;
  s = std::clamp(s, 0.0, 1.0);
  // Piecewise-linear blue → cyan → green → yellow → red.
  static constexpr float kStops[5][3] = {{0.19f, 0.07f, 0.23f}, {0.10f, 0.60f, 0.95f}, {0.25f, 0.90f, 0.35f},
                                         {0.98f, 0.80f, 0.15f}, {0.80f, 0.10f, 0.05f}};
  const double x = s * 4.0;
  const int i = std::min(3, static_cast<int>(x));
  const float f = static_cast<float>(x - i);
  Rgba c;
  c.r = kStops[i][0] + f * (kStops[i + 1][0] - kStops[i][0]);
  c.g = kStops[i][1] + f * (kStops[i + 1][1] - kStops[i][1]);
  c.b = kStops[i][2] + f * (kStops[i + 1][2] - kStops[i][2]);
  return c;
}

namespace {

void time(std::string& o, TimeNs t) {
  if (t < 0) t = 0;
  o += "{\"sec\":";
  o += std::to_string(t / 1000000000);
  o += ",\"nsec\":";
  o += std::to_string(t % 1000000000);
  o.push_back('}');
}
void vec3(std::string& o, double x, double y, double z) {
  o += "{\"x\":";
  appendNumber(o, x);
  o += ",\"y\":";
  appendNumber(o, y);
  o += ",\"z\":";
  appendNumber(o, z);
  o.push_back('}');
}
/// Positions to the micrometre: a voxel centre's 1.2500000000000002 is written 1.25.
double micro(double v) { return std::round(v * 1e6) / 1e6; }
void vec3(std::string& o, const Vec3& v) { vec3(o, micro(v.x()), micro(v.y()), micro(v.z())); }
void quat(std::string& o, const Eigen::Quaterniond& q) {
  o += "{\"x\":";
  appendNumber(o, q.x());
  o += ",\"y\":";
  appendNumber(o, q.y());
  o += ",\"z\":";
  appendNumber(o, q.z());
  o += ",\"w\":";
  appendNumber(o, q.w());
  o.push_back('}');
}
void identityPoseAt(std::string& o, const Vec3& p) {
  o += "{\"position\":";
  vec3(o, p);
  o += ",\"orientation\":{\"x\":0,\"y\":0,\"z\":0,\"w\":1}}";
}
/// Colour channels to 1/1000 (a float's 0.10000000149011612 is written 0.1).
double milli(float v) { return std::round(static_cast<double>(v) * 1e3) / 1e3; }
void color(std::string& o, const Rgba& c) {
  o += "{\"r\":";
  appendNumber(o, milli(c.r));
  o += ",\"g\":";
  appendNumber(o, milli(c.g));
  o += ",\"b\":";
  appendNumber(o, milli(c.b));
  o += ",\"a\":";
  appendNumber(o, milli(c.a));
  o.push_back('}');
}

}  // namespace

std::string frameTransformsJson(TimeNs t, const std::vector<NamedTransform>& transforms) {
  std::string o = "{\"transforms\":[";
  for (std::size_t i = 0; i < transforms.size(); ++i) {
    const NamedTransform& nt = transforms[i];
    if (i) o.push_back(',');
    o += "{\"timestamp\":";
    time(o, t);
    o += ",\"parent_frame_id\":";
    appendString(o, nt.parent_frame_id);
    o += ",\"child_frame_id\":";
    appendString(o, nt.child_frame_id);
    o += ",\"translation\":";
    vec3(o, nt.T_parent_child.translation());
    o += ",\"rotation\":";
    Eigen::Quaterniond q(nt.T_parent_child.linear());
    if (!std::isfinite(q.norm()) || q.norm() < 1e-9) q = Eigen::Quaterniond::Identity();
    quat(o, q.normalized());
    o.push_back('}');
  }
  o += "]}";
  return o;
}

std::string pointCloudJson(TimeNs t, const std::string& frame_id, const std::vector<CloudPoint>& points,
                           const std::string& value_field) {
  static_assert(sizeof(CloudPoint) == 16, "four float32 fields");
  std::vector<unsigned char> bytes(points.size() * 16);
  if (!points.empty()) std::memcpy(bytes.data(), points.data(), bytes.size());  // x86 and ARM: little-endian
  std::string o = "{\"timestamp\":";
  time(o, t);
  o += ",\"frame_id\":";
  appendString(o, frame_id);
  o += ",\"pose\":";
  identityPoseAt(o, Vec3::Zero());
  // PackedElementField types: 7 = FLOAT32.
  o += ",\"point_stride\":16,\"fields\":[{\"name\":\"x\",\"offset\":0,\"type\":7},{\"name\":\"y\",\"offset\":4,\"type\":7},"
       "{\"name\":\"z\",\"offset\":8,\"type\":7},{\"name\":";
  appendString(o, value_field);
  o += ",\"offset\":12,\"type\":7}],\"data\":\"";
  o += base64(bytes.data(), bytes.size());
  o += "\"}";
  return o;
}

std::string rawImageJson(TimeNs t, const std::string& frame_id, int width, int height, const float* data) {
  const std::size_t n = static_cast<std::size_t>(std::max(0, width)) * static_cast<std::size_t>(std::max(0, height));
  // 16UC1 millimetres, little-endian: 0 for no return, NaN or below 0.5 mm; 65535 beyond 65.5 m.
  std::vector<unsigned char> mm(2 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const float d = data[i];
    const double v = std::isfinite(d) && d > 0.0f ? std::min(65535.0, std::round(static_cast<double>(d) * 1000.0)) : 0.0;
    const auto u = static_cast<std::uint16_t>(v);
    mm[2 * i] = static_cast<unsigned char>(u & 0xFF);
    mm[2 * i + 1] = static_cast<unsigned char>(u >> 8);
  }
  std::string o = "{\"timestamp\":";
  time(o, t);
  o += ",\"frame_id\":";
  appendString(o, frame_id);
  o += ",\"width\":" + std::to_string(width) + ",\"height\":" + std::to_string(height);
  o += ",\"encoding\":\"16UC1\",\"step\":" + std::to_string(2 * width) + ",\"data\":\"";
  o += base64(mm.data(), mm.size());
  o += "\"}";
  return o;
}

std::string sceneUpdateJson(TimeNs t, const std::string& frame_id, const std::vector<std::string>& deleted_ids,
                            const std::vector<SceneEntity>& entities) {
  std::string o = "{\"deletions\":[";
  for (std::size_t i = 0; i < deleted_ids.size(); ++i) {
    if (i) o.push_back(',');
    o += "{\"timestamp\":";
    time(o, t);
    o += ",\"type\":0,\"id\":";  // 0 = MATCHING_ID
    appendString(o, deleted_ids[i]);
    o.push_back('}');
  }
  o += "],\"entities\":[";
  for (std::size_t e = 0; e < entities.size(); ++e) {
    const SceneEntity& en = entities[e];
    if (e) o.push_back(',');
    o += "{\"timestamp\":";
    time(o, t);
    o += ",\"frame_id\":";
    appendString(o, frame_id);
    o += ",\"id\":";
    appendString(o, en.id);
    o += ",\"lifetime\":{\"sec\":0,\"nsec\":0},\"frame_locked\":false,\"metadata\":[],\"arrows\":[],\"cubes\":[";
    for (std::size_t i = 0; i < en.cubes.size(); ++i) {
      if (i) o.push_back(',');
      o += "{\"pose\":";
      identityPoseAt(o, en.cubes[i].center_W);
      o += ",\"size\":";
      vec3(o, en.cubes[i].size);
      o += ",\"color\":";
      color(o, en.cubes[i].color);
      o.push_back('}');
    }
    o += "],\"spheres\":[";
    for (std::size_t i = 0; i < en.spheres.size(); ++i) {
      if (i) o.push_back(',');
      o += "{\"pose\":";
      identityPoseAt(o, en.spheres[i].center_W);
      o += ",\"size\":";
      const double d = en.spheres[i].diameter_m;
      vec3(o, d, d, d);
      o += ",\"color\":";
      color(o, en.spheres[i].color);
      o.push_back('}');
    }
    o += "],\"cylinders\":[],\"lines\":[";
    for (std::size_t i = 0; i < en.lines.size(); ++i) {
      if (i) o.push_back(',');
      // LineType 0 = LINE_STRIP.
      o += "{\"type\":0,\"pose\":";
      identityPoseAt(o, Vec3::Zero());
      o += ",\"thickness\":";
      appendNumber(o, en.lines[i].thickness_px);
      o += ",\"scale_invariant\":true,\"points\":[";
      for (std::size_t k = 0; k < en.lines[i].points_W.size(); ++k) {
        if (k) o.push_back(',');
        vec3(o, en.lines[i].points_W[k]);
      }
      o += "],\"color\":";
      color(o, en.lines[i].color);
      o += ",\"colors\":[],\"indices\":[]}";
    }
    o += "],\"triangles\":[],\"texts\":[],\"models\":[]}";
  }
  o += "]}";
  return o;
}

namespace {

// JSON Schema building blocks of the well-known schemas' fields.
const char* kTimeSchema =
    R"({"type":"object","properties":{"sec":{"type":"integer","minimum":0},"nsec":{"type":"integer","minimum":0,"maximum":999999999}}})";
const char* kVec3Schema =
    R"({"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"}}})";
const char* kQuatSchema =
    R"({"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"},"w":{"type":"number"}}})";
const char* kColorSchema =
    R"({"type":"object","properties":{"r":{"type":"number"},"g":{"type":"number"},"b":{"type":"number"},"a":{"type":"number"}}})";

std::string replaceAll(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size())) s.replace(p, from.size(), to);
  return s;
}
std::string expand(const char* text) {
  std::string s = text;
  s = replaceAll(s, "$POSE", std::string(R"({"type":"object","properties":{"position":$VEC3,"orientation":$QUAT}})"));
  s = replaceAll(s, "$TIME", kTimeSchema);
  s = replaceAll(s, "$VEC3", kVec3Schema);
  s = replaceAll(s, "$QUAT", kQuatSchema);
  s = replaceAll(s, "$COLOR", kColorSchema);
  return s;
}

}  // namespace

std::string foxgloveJsonSchema(std::string_view name) {
  if (name == "foxglove.FrameTransforms")
    return expand(R"({"title":"foxglove.FrameTransforms","type":"object","properties":{"transforms":{"type":"array","items":)"
                  R"({"type":"object","properties":{"timestamp":$TIME,"parent_frame_id":{"type":"string"},)"
                  R"("child_frame_id":{"type":"string"},"translation":$VEC3,"rotation":$QUAT}}}}})");
  if (name == "foxglove.PointCloud")
    return expand(R"({"title":"foxglove.PointCloud","type":"object","properties":{"timestamp":$TIME,"frame_id":{"type":"string"},)"
                  R"("pose":$POSE,"point_stride":{"type":"integer","minimum":0},"fields":{"type":"array","items":)"
                  R"({"type":"object","properties":{"name":{"type":"string"},"offset":{"type":"integer","minimum":0},)"
                  R"("type":{"type":"integer","minimum":0,"maximum":8}}}},"data":{"type":"string","contentEncoding":"base64"}}})");
  if (name == "foxglove.RawImage")
    return expand(R"({"title":"foxglove.RawImage","type":"object","properties":{"timestamp":$TIME,"frame_id":{"type":"string"},)"
                  R"("width":{"type":"integer","minimum":0},"height":{"type":"integer","minimum":0},"encoding":{"type":"string"},)"
                  R"("step":{"type":"integer","minimum":0},"data":{"type":"string","contentEncoding":"base64"}}})");
  if (name == "foxglove.SceneUpdate") {
    const char* prim = R"({"type":"array","items":{"type":"object","properties":{"pose":$POSE,"size":$VEC3,"color":$COLOR}}})";
    std::string s = R"({"title":"foxglove.SceneUpdate","type":"object","properties":{"deletions":{"type":"array","items":)"
                    R"({"type":"object","properties":{"timestamp":$TIME,"type":{"type":"integer","minimum":0,"maximum":1},)"
                    R"("id":{"type":"string"}}}},"entities":{"type":"array","items":{"type":"object","properties":{)"
                    R"("timestamp":$TIME,"frame_id":{"type":"string"},"id":{"type":"string"},"lifetime":$TIME,)"
                    R"("frame_locked":{"type":"boolean"},"metadata":{"type":"array"},"arrows":{"type":"array"},)"
                    R"("cubes":$PRIM,"spheres":$PRIM,"cylinders":{"type":"array"},"lines":{"type":"array","items":)"
                    R"({"type":"object","properties":{"type":{"type":"integer","minimum":0,"maximum":2},"pose":$POSE,)"
                    R"("thickness":{"type":"number"},"scale_invariant":{"type":"boolean"},"points":{"type":"array","items":$VEC3},)"
                    R"("color":$COLOR,"colors":{"type":"array"},"indices":{"type":"array"}}}},"triangles":{"type":"array"},)"
                    R"("texts":{"type":"array"},"models":{"type":"array"}}}}}})";
    return expand(replaceAll(s, "$PRIM", prim).c_str());
  }
  return {};
}

}  // namespace voxplore::viz
