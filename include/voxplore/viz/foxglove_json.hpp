// Foxglove's well-known message schemas (foxglove.FrameTransforms, PointCloud, SceneUpdate,
// RawImage) in their JSON form, and their JSON Schemas for the "jsonschema" schema encoding:
// what both the live server and the MCAP recordings carry. Binary fields (a point cloud's
// points, an image's pixels) are base64 text, as the JSON encoding of these schemas asks.
// Times are {sec, nsec}; colours are r, g, b, a in [0, 1]. A non-finite number is written as
// 0 (JSON has no NaN), so a bad pose never makes a message unreadable. Positions are written
// to the micrometre and colours to 1/1000, which keeps the map's messages short.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "voxplore/core/pose.hpp"
#include "voxplore/core/time.hpp"

namespace voxplore::viz {

/// Base64 (RFC 4648, with padding) of n bytes.
std::string base64(const void* data, std::size_t n);

/// The JSON text of a number: shortest round-trip form; 0 for NaN and ±inf.
void appendNumber(std::string& out, double v);
/// A JSON string literal (quotes, escapes, control characters as \u00XX).
void appendString(std::string& out, std::string_view s);

struct Rgba {
  float r = 1, g = 1, b = 1, a = 1;
};
/// The turbo-like colour map used for heights and scores: s in [0, 1] from blue to red.
Rgba colorMap(double s);

struct NamedTransform {
  std::string parent_frame_id, child_frame_id;
  Transform T_parent_child = Transform::Identity();
};
/// foxglove.FrameTransforms.
std::string frameTransformsJson(TimeNs t, const std::vector<NamedTransform>& transforms);

/// foxglove.PointCloud with float32 fields x, y, z and `value_field` (16 bytes a point), in
/// `frame_id` at the identity pose.
struct CloudPoint {
  float x, y, z, value;
};
std::string pointCloudJson(TimeNs t, const std::string& frame_id, const std::vector<CloudPoint>& points,
                           const std::string& value_field);

/// foxglove.RawImage "16UC1" (millimetres, the usual depth encoding; 0 = no measurement) of a
/// row-major float image in metres: half the bytes of 32FC1, 1 mm steps.
std::string rawImageJson(TimeNs t, const std::string& frame_id, int width, int height, const float* data);

/// The primitives of a foxglove.SceneEntity this project draws.
struct Cube {
  Vec3 center_W, size;
  Rgba color;
};
struct Sphere {
  Vec3 center_W;
  double diameter_m;
  Rgba color;
};
struct LineStrip {
  std::vector<Vec3> points_W;
  double thickness_px;  ///< scale invariant: pixels on screen
  Rgba color;
};
struct SceneEntity {
  std::string id;
  std::vector<Cube> cubes;
  std::vector<Sphere> spheres;
  std::vector<LineStrip> lines;
};
/// foxglove.SceneUpdate in `frame_id`: deletions by id first, then the entities (an entity
/// replaces the one of the same id the viewer holds).
std::string sceneUpdateJson(TimeNs t, const std::string& frame_id, const std::vector<std::string>& deleted_ids,
                            const std::vector<SceneEntity>& entities);

/// The JSON Schema of a well-known schema by name ("foxglove.FrameTransforms",
/// "foxglove.PointCloud", "foxglove.SceneUpdate", "foxglove.RawImage"); empty for others.
std::string foxgloveJsonSchema(std::string_view name);

}  // namespace voxplore::viz
