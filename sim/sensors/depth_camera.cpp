#include "sim/sensors/depth_camera.hpp"

#include <embree3/rtcore.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#if defined(__SSE__) || defined(_M_X64)
#include <xmmintrin.h>
#define VOXPLORE_HAVE_MXCSR 1
#endif

#include "voxplore/core/error.hpp"

namespace voxplore::sim {
namespace {

constexpr int kMaxThreads = 256;

// One rtcIntersect16 packet covers an 8 × 2 pixel tile. 16 lanes is the native AVX-512
// packet width (Embree splits it into 8- or 4-wide packets on AVX2 / SSE). Measured on MAZE
// (bench_sim_camera, AVX-512 Embree 3.13): 8 × 2 tiles ~3 % faster than 4 × 4 and than 16 × 1
// strips, 8-ray packets ~40 % slower; 8 × 2 also tiles the FLYBO images (600 × 450) without
// partial packets.
constexpr int kTileW = 8;
constexpr int kTileH = 2;
static_assert(kTileW * kTileH == 16, "a tile is one RTCRayHit16 packet");

const char* embreeErrorName(RTCError code) {
  switch (code) {
    case RTC_ERROR_NONE: return "no error";
    case RTC_ERROR_UNKNOWN: return "unknown error";
    case RTC_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION: return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY: return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU: return "unsupported CPU";
    case RTC_ERROR_CANCELLED: return "cancelled";
  }
  return "unrecognised error code";
}

// Embree asks every thread that traces rays to flush denormals to zero; without it MAZE
// renders ~30 % slower here (bench_sim_camera). The calling thread's floating-point mode is
// the caller's business, so it is restored on exit.
class FlushDenormalsScope {
 public:
#ifdef VOXPLORE_HAVE_MXCSR
  FlushDenormalsScope() : saved_(_mm_getcsr()) { _mm_setcsr(saved_ | 0x8040u); }  // FTZ | DAZ
  ~FlushDenormalsScope() { _mm_setcsr(saved_); }

 private:
  unsigned int saved_;
#else
  FlushDenormalsScope() = default;
#endif
  FlushDenormalsScope(const FlushDenormalsScope&) = delete;
  FlushDenormalsScope& operator=(const FlushDenormalsScope&) = delete;
};

// A hit closer than the camera's minimum range: no reading (real sensors write 0 there; in
// the simulator 0 means "nothing within range", so the pixel is NaN, invalid).
constexpr float kInvalidDepth = std::numeric_limits<float>::quiet_NaN();

// Per-frame ray directions shared by the render threads, in the float precision Embree uses.
// The world direction of pixel (u, v) is R_WC (x_u, y_v, 1) = col[u] + row[v] with
// col[u] = x_u X_C + Z_C and row[v] = y_v Y_C (X_C, Y_C, Z_C: camera axes in W), so a ray
// costs three additions and the packet fill vectorises. A distorted camera's rays are not
// separable: they come per pixel (pix_*, raster order) from its undistortion table.
struct Frame {
  float org[3];
  std::vector<float> col_x, col_y, col_z;  // per image column u
  std::vector<float> row_x, row_y, row_z;  // per image row v
  std::vector<float> pix_x, pix_y, pix_z;  // distorted camera: per pixel
  float d_max;
  float d_min;  // hits closer than this are invalid (NaN): the sensor's minimum range
};

}  // namespace

struct DepthCamera::Impl {
  PinholeCamera camera;
  int num_threads;
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  // Thesis eq. 3.2 at unit depth: the camera-frame ray of pixel (u, v) is
  // ((u - c_x) / f_x, (v - c_y) / f_y, 1), so the ray parameter t of a hit is its z-depth.
  std::vector<double> x_of_u;
  std::vector<double> y_of_v;

  // Embree reports errors through a callback, possibly from a render thread; they are kept
  // here and thrown on the calling thread (an exception must not cross Embree's C frames).
  std::mutex error_mutex;
  std::string error_message;
  std::atomic<bool> has_error{false};

  Impl(const PinholeCamera& cam, int threads) : camera(cam), num_threads(threads) {}
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  static void onEmbreeError(void* user, RTCError code, const char* message) {
    auto* self = static_cast<Impl*>(user);
    std::lock_guard<std::mutex> lock(self->error_mutex);
    if (!self->error_message.empty()) self->error_message += "; ";
    self->error_message += std::string(embreeErrorName(code)) + ": " + (message ? message : "(no message)");
    self->has_error.store(true, std::memory_order_release);
  }

  void throwIfEmbreeFailed(const char* during) {
    const RTCError code = device ? rtcGetDeviceError(device) : RTC_ERROR_NONE;
    if (code == RTC_ERROR_NONE && !has_error.load(std::memory_order_acquire)) return;
    std::string message;
    {
      std::lock_guard<std::mutex> lock(error_mutex);
      message.swap(error_message);
      has_error.store(false, std::memory_order_release);
    }
    if (message.empty()) message = embreeErrorName(code);
    throw Error(std::string("DepthCamera: Embree failed while ") + during + ": " + message);
  }

  void build(const TriangleMesh& mesh);
  void renderTileRows(const Frame& frame, std::atomic<int>* next_tile_row, DepthImage* image) const;
};

void DepthCamera::Impl::build(const TriangleMesh& mesh) {
  // The device's threads only build the BVH (Embree's TBB tasks); rays are traced by our own
  // threads. Capping Embree at num_threads keeps the whole camera within the caller's budget.
  const std::string config = "threads=" + std::to_string(num_threads);
  device = rtcNewDevice(config.c_str());
  if (!device)
    throw Error(std::string("DepthCamera: Embree could not create a device (") + embreeErrorName(rtcGetDeviceError(nullptr)) +
                ")");
  rtcSetDeviceErrorFunction(device, &Impl::onEmbreeError, this);

  scene = rtcNewScene(device);
  throwIfEmbreeFailed("creating the scene");
  // A static scene rendered tens of thousands of times per run: the SAH builder with spatial
  // splits (HIGH) costs more once and can only make traversal faster.
  rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
  // Watertight intersection: the fast one lets a ray through the edge between two faces (a
  // camera on a 0.2 m grid looking past a box corner on that grid sees its far faces from
  // inside; 1 % of such views' returns). A real camera never sees through a corner; this
  // costs about a fifth of the ray throughput (docs/BENCHMARKS.md).
  rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);

  RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  throwIfEmbreeFailed("creating the triangle geometry");
  rtcSetGeometryBuildQuality(geometry, RTC_BUILD_QUALITY_HIGH);
  // Embree-owned buffers (padded as Embree's SIMD loads need), so the mesh need not outlive us.
  auto* vertices = static_cast<float*>(
      rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), mesh.vertices.size()));
  auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                 3 * sizeof(unsigned), mesh.triangles.size()));
  if (!vertices || !indices) {
    rtcReleaseGeometry(geometry);
    throwIfEmbreeFailed("allocating the mesh buffers");
    throw Error("DepthCamera: Embree could not allocate the mesh buffers");
  }
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
    for (int k = 0; k < 3; ++k) vertices[3 * i + k] = mesh.vertices[i][k];
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) indices[3 * t + k] = mesh.triangles[t][k];
  rtcCommitGeometry(geometry);
  rtcAttachGeometry(scene, geometry);
  rtcReleaseGeometry(geometry);  // the scene holds its own reference
  throwIfEmbreeFailed("committing the mesh geometry");

  rtcCommitScene(scene);
  throwIfEmbreeFailed("building the scene BVH");
}

void DepthCamera::Impl::renderTileRows(const Frame& frame, std::atomic<int>* next_tile_row, DepthImage* image) const {
  FlushDenormalsScope denormals;
  const int W = camera.width(), H = camera.height();
  const int tile_rows = (H + kTileH - 1) / kTileH;

  // Primary rays of neighbouring pixels are coherent; told so, Embree traverses the packet
  // together. With the default (incoherent) flag it traces the lanes one by one: 4× slower.
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;

  // Embree writes only tfar and the hit record, so the rest of the packet is set once.
  alignas(64) RTCRayHit16 packet;
  alignas(64) int valid[16];
  for (int k = 0; k < 16; ++k) {
    packet.ray.org_x[k] = frame.org[0];
    packet.ray.org_y[k] = frame.org[1];
    packet.ray.org_z[k] = frame.org[2];
    packet.ray.tnear[k] = 0.0f;
    packet.ray.time[k] = 0.0f;
    packet.ray.mask[k] = 0xFFFFFFFFu;
    packet.ray.id[k] = static_cast<unsigned>(k);
    packet.ray.flags[k] = 0u;
  }

  const float* cx = frame.col_x.data();
  const float* cy = frame.col_y.data();
  const float* cz = frame.col_z.data();
  for (;;) {
    const int tile_row = next_tile_row->fetch_add(1, std::memory_order_relaxed);
    if (tile_row >= tile_rows) break;
    const int v0 = tile_row * kTileH;
    const bool full_rows = v0 + kTileH <= H;
    for (int u0 = 0; u0 < W; u0 += kTileW) {
      if (!frame.pix_x.empty()) {
        // Distorted camera: each lane's ray from the per-pixel table.
        for (int k = 0; k < 16; ++k) {
          const int u = u0 + k % kTileW, v = v0 + k / kTileW;
          valid[k] = (u < W && v < H) ? -1 : 0;
          const std::size_t i = static_cast<std::size_t>(std::min(v, H - 1)) * W + std::min(u, W - 1);
          packet.ray.dir_x[k] = frame.pix_x[i];
          packet.ray.dir_y[k] = frame.pix_y[i];
          packet.ray.dir_z[k] = frame.pix_z[i];
          packet.ray.tfar[k] = frame.d_max;
          packet.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
        }
      } else if (full_rows && u0 + kTileW <= W) {
        // Interior tile: straight-line loops over constant bounds, which the compiler vectorises.
        for (int r = 0; r < kTileH; ++r) {
          const float rx = frame.row_x[v0 + r], ry = frame.row_y[v0 + r], rz = frame.row_z[v0 + r];
          for (int c = 0; c < kTileW; ++c) {
            const int k = r * kTileW + c;
            valid[k] = -1;
            packet.ray.dir_x[k] = cx[u0 + c] + rx;
            packet.ray.dir_y[k] = cy[u0 + c] + ry;
            packet.ray.dir_z[k] = cz[u0 + c] + rz;
            packet.ray.tfar[k] = frame.d_max;
            packet.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
          }
        }
      } else {
        // Border tile: lanes past the image are masked off (they still get a sane ray).
        for (int k = 0; k < 16; ++k) {
          const int u = u0 + k % kTileW, v = v0 + k / kTileW;
          valid[k] = (u < W && v < H) ? -1 : 0;
          const int uc = std::min(u, W - 1), vc = std::min(v, H - 1);
          packet.ray.dir_x[k] = cx[uc] + frame.row_x[vc];
          packet.ray.dir_y[k] = cy[uc] + frame.row_y[vc];
          packet.ray.dir_z[k] = cz[uc] + frame.row_z[vc];
          packet.ray.tfar[k] = frame.d_max;
          packet.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
        }
      }
      rtcIntersect16(valid, scene, &context, &packet);
      for (int r = 0; r < kTileH && v0 + r < H; ++r) {
        float* out = image->row(v0 + r) + u0;
        const int n = std::min(kTileW, W - u0);
        for (int c = 0; c < n; ++c) {
          const int k = r * kTileW + c;
          // Embree accepts hits at t == tfar; a z-depth of d_max or more is no return.
          const bool hit = packet.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID && packet.ray.tfar[k] < frame.d_max;
          out[c] = hit ? (packet.ray.tfar[k] >= frame.d_min ? packet.ray.tfar[k] : kInvalidDepth) : 0.0f;
        }
      }
    }
  }
}

DepthCamera::DepthCamera(const TriangleMesh& mesh, const PinholeCamera& camera, int num_threads)
    : impl_(std::make_unique<Impl>(camera, num_threads)) {
  if (num_threads < 1 || num_threads > kMaxThreads)
    throw InvalidArgument("DepthCamera: num_threads = " + std::to_string(num_threads) + " is out of range; allowed: 1 .. " +
                          std::to_string(kMaxThreads));
  if (mesh.empty())
    throw InvalidArgument("DepthCamera: the mesh is empty (0 triangles); it needs at least one triangle");
  mesh.validate();

  const int W = camera.width(), H = camera.height();
  impl_->x_of_u.resize(static_cast<std::size_t>(W));
  impl_->y_of_v.resize(static_cast<std::size_t>(H));
  for (int u = 0; u < W; ++u) impl_->x_of_u[u] = (u - camera.cx()) / camera.fx();
  for (int v = 0; v < H; ++v) impl_->y_of_v[v] = (v - camera.cy()) / camera.fy();

  impl_->build(mesh);
}

DepthCamera::~DepthCamera() = default;
DepthCamera::DepthCamera(DepthCamera&&) noexcept = default;
DepthCamera& DepthCamera::operator=(DepthCamera&&) noexcept = default;

const PinholeCamera& DepthCamera::camera() const { return impl_->camera; }
int DepthCamera::numThreads() const { return impl_->num_threads; }

DepthImage DepthCamera::render(const Transform& T_WC) const {
  DepthImage image(impl_->camera.width(), impl_->camera.height());
  render(T_WC, &image);
  return image;
}

void DepthCamera::render(const Transform& T_WC, DepthImage* image) const {
  requireRigidTransform(T_WC, "DepthCamera::render T_WC");
  if (!image) throw InvalidArgument("DepthCamera::render: the output image pointer is null");
  const PinholeCamera& cam = impl_->camera;
  if (image->width() != cam.width() || image->height() != cam.height()) *image = DepthImage(cam.width(), cam.height());

  Frame frame;
  const Mat3 R_WC = T_WC.linear();
  const int W = cam.width(), H = cam.height();
  frame.col_x.resize(W);
  frame.col_y.resize(W);
  frame.col_z.resize(W);
  frame.row_x.resize(H);
  frame.row_y.resize(H);
  frame.row_z.resize(H);
  for (int k = 0; k < 3; ++k) frame.org[k] = static_cast<float>(T_WC.translation()[k]);
  for (int u = 0; u < W; ++u) {
    const Vec3 c = R_WC.col(0) * impl_->x_of_u[u] + R_WC.col(2);
    frame.col_x[u] = static_cast<float>(c.x());
    frame.col_y[u] = static_cast<float>(c.y());
    frame.col_z[u] = static_cast<float>(c.z());
  }
  for (int v = 0; v < H; ++v) {
    const Vec3 r = R_WC.col(1) * impl_->y_of_v[v];
    frame.row_x[v] = static_cast<float>(r.x());
    frame.row_y[v] = static_cast<float>(r.y());
    frame.row_z[v] = static_cast<float>(r.z());
  }
  frame.d_max = static_cast<float>(cam.dMax());
  frame.d_min = static_cast<float>(cam.dMin());
  if (cam.distorted()) {
    const std::size_t n = static_cast<std::size_t>(W) * H;
    frame.pix_x.resize(n);
    frame.pix_y.resize(n);
    frame.pix_z.resize(n);
    const double* table = cam.rayTable().data();
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3 d = R_WC.col(0) * table[2 * i] + R_WC.col(1) * table[2 * i + 1] + R_WC.col(2);
      frame.pix_x[i] = static_cast<float>(d.x());
      frame.pix_y[i] = static_cast<float>(d.y());
      frame.pix_z[i] = static_cast<float>(d.z());
    }
  }

  // Threads claim whole tile rows, so every packet holds the same rays whatever the thread
  // count and the image is bit-identical for 1 or N threads. Claiming rows one at a time
  // from a counter balances rows that hit nothing (cheap) against cluttered ones.
  std::atomic<int> next_tile_row{0};
  const int tile_rows = (cam.height() + kTileH - 1) / kTileH;
  const int workers = std::min(impl_->num_threads, tile_rows);
  std::vector<std::thread> helpers;
  helpers.reserve(static_cast<std::size_t>(workers - 1));
  for (int t = 1; t < workers; ++t) {
    try {
      helpers.emplace_back([this, &frame, &next_tile_row, image] { impl_->renderTileRows(frame, &next_tile_row, image); });
    } catch (const std::system_error&) {
      break;  // the OS refused a thread: the threads we have render every row, same image
    }
  }
  impl_->renderTileRows(frame, &next_tile_row, image);
  for (std::thread& th : helpers) th.join();

  if (impl_->has_error.load(std::memory_order_acquire)) impl_->throwIfEmbreeFailed("rendering");
}

float DepthCamera::castRay(const Vec3& origin_W, const Vec3& dir_W, float t_max) const {
  if (!origin_W.allFinite()) throw InvalidArgument("DepthCamera::castRay: origin_W is not finite");
  const double norm = dir_W.norm();
  if (!dir_W.allFinite() || !(norm > 0.0))
    throw InvalidArgument("DepthCamera::castRay: dir_W must be finite and non-zero");
  if (!(t_max > 0.0f))
    throw InvalidArgument("DepthCamera::castRay: t_max = " + std::to_string(t_max) + " is out of range; allowed: (0, +inf]");

  FlushDenormalsScope denormals;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh;
  const Vec3 d = dir_W / norm;
  rh.ray.org_x = static_cast<float>(origin_W.x());
  rh.ray.org_y = static_cast<float>(origin_W.y());
  rh.ray.org_z = static_cast<float>(origin_W.z());
  rh.ray.tnear = 0.0f;
  rh.ray.dir_x = static_cast<float>(d.x());
  rh.ray.dir_y = static_cast<float>(d.y());
  rh.ray.dir_z = static_cast<float>(d.z());
  rh.ray.time = 0.0f;
  rh.ray.tfar = t_max;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.id = 0u;
  rh.ray.flags = 0u;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &context, &rh);
  if (impl_->has_error.load(std::memory_order_acquire)) impl_->throwIfEmbreeFailed("casting a ray");
  return rh.hit.geomID != RTC_INVALID_GEOMETRY_ID ? rh.ray.tfar : std::numeric_limits<float>::infinity();
}

}  // namespace voxplore::sim
