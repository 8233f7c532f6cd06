// Depth camera speed: DepthCamera::render (Embree packets of 16 rays) against a plain loop
// over Embree's ray-stream API on the same scene and the same rays, one thread.
//
//   bench_sim_camera [--frames N] [--repeats R]
//
// Scene: a MAZE-like 20.2 × 20.2 × 2.5 m room seen from inside with 30 wall slabs 0.1 m thick
// (9 long walls forming a serpentine corridor, 21 short stubs jutting into it). Camera: FLYBO
// (600 × 450, 90° × 73.74°, 5 m, thesis §3.4.1), N poses along the corridor at 1.2 m height.
//
// Prints, in this order: depth_mrays_per_s, ms_per_frame_median, ratio_vs_embree_stream, then
// informative lines. Each frame's time is the fastest of R passes over the whole path (this
// machine is shared; the minimum is the repeatable figure), the figure is the median frame.
// The reference loop is timed like render(): it generates the 270 k rays of the frame, calls
// rtcIntersect1M once (RTC_INTERSECT_CONTEXT_FLAG_COHERENT) and writes the depth image.
#include <embree3/rtcore.h>

#if defined(__SSE__) || defined(_M_X64)
#include <xmmintrin.h>
#endif

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "sim/depth_camera.hpp"
#include "sim/sensor_noise.hpp"

using namespace voxplore;
using namespace voxplore::sim;
using Clock = std::chrono::steady_clock;

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kHalf = 10.1;    // half side of the 20.2 m room
constexpr double kHeight = 2.5;   // room height
constexpr double kWall = 0.1;     // wall thickness

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double msSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

void keepMin(std::vector<double>& best, const std::vector<double>& run) {
  if (best.empty()) best = run;
  for (std::size_t k = 0; k < run.size(); ++k) best[k] = std::min(best[k], run[k]);
}

// Walls at y = -8, -6, ..., 8 leave a 2 m gap at alternating ends: one serpentine corridor
// through the whole room. Stubs (0.6 m long) at fixed pseudo-random x break up the corridors.
TriangleMesh mazeMesh() {
  TriangleMesh mesh;
  mesh.addBox(Vec3(-kHalf, -kHalf, 0.0), Vec3(kHalf, kHalf, kHeight), /*inward=*/true);
  for (int k = 0; k < 9; ++k) {
    const double y = -8.0 + 2.0 * k;
    const bool gap_east = k % 2 == 0;
    const double x0 = gap_east ? -kHalf : -kHalf + 2.0, x1 = gap_east ? kHalf - 2.0 : kHalf;
    mesh.addBox(Vec3(x0, y - kWall / 2, 0.0), Vec3(x1, y + kWall / 2, kHeight));
  }
  for (int k = 0; k < 21; ++k) {
    const double y = -8.0 + 2.0 * (k % 9);
    const double x = -7.0 + (k * 37) % 15;
    mesh.addBox(Vec3(x - kWall / 2, y + kWall / 2, 0.0), Vec3(x + kWall / 2, y + 0.65, kHeight));
  }
  return mesh;
}

// n camera poses along the serpentine centre line, 1.2 m up, looking along the corridor with
// a ±0.6 rad yaw sway and ±0.15 rad elevation changes.
std::vector<Transform> mazePath(int n) {
  std::vector<Vec3> corners;
  for (int k = 0; k < 10; ++k) {
    const double y = -9.05 + 2.0 * k;
    const double xa = k % 2 == 0 ? -9.1 : 9.1;
    corners.push_back(Vec3(xa, y, 1.2));
    corners.push_back(Vec3(-xa, y, 1.2));
  }
  std::vector<double> s_at{0.0};
  for (std::size_t i = 1; i < corners.size(); ++i) s_at.push_back(s_at.back() + (corners[i] - corners[i - 1]).norm());
  std::vector<Transform> poses;
  for (int i = 0; i < n; ++i) {
    const double s = s_at.back() * (i + 0.5) / n;
    std::size_t j = 1;
    while (s_at[j] < s) ++j;
    const double a = (s - s_at[j - 1]) / (s_at[j] - s_at[j - 1]);
    const Vec3 p = corners[j - 1] + a * (corners[j] - corners[j - 1]);
    const Vec3 d = corners[j] - corners[j - 1];
    poses.push_back(cameraPose(p, std::atan2(d.y(), d.x()) + 0.6 * std::sin(0.7 * i), 0.15 * std::sin(0.3 * i)));
  }
  return poses;
}

// The reference: Embree's stream API over a whole frame, the simplest fast way to use Embree.
// Same scene settings and the same float ray arithmetic as DepthCamera.
class StreamReference {
 public:
  StreamReference(const TriangleMesh& mesh, const PinholeCamera& cam) : cam_(cam) {
    device_ = rtcNewDevice("threads=1");
    if (!device_) {
      std::fprintf(stderr, "rtcNewDevice failed\n");
      std::exit(1);
    }
    scene_ = rtcNewScene(device_);
    rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_HIGH);
    RTCGeometry g = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
    rtcSetGeometryBuildQuality(g, RTC_BUILD_QUALITY_HIGH);
    auto* vb = static_cast<float*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), mesh.vertices.size()));
    auto* ib = static_cast<unsigned*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), mesh.triangles.size()));
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
      for (int k = 0; k < 3; ++k) vb[3 * i + k] = mesh.vertices[i][k];
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
      for (int k = 0; k < 3; ++k) ib[3 * t + k] = mesh.triangles[t][k];
    rtcCommitGeometry(g);
    rtcAttachGeometry(scene_, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(scene_);
    for (int u = 0; u < cam.width(); ++u) xs_.push_back((u - cam.cxPx()) / cam.focalPx());
    for (int v = 0; v < cam.height(); ++v) ys_.push_back((v - cam.cyPx()) / cam.focalPx());
    col_.resize(3 * xs_.size());
    row_.resize(3 * ys_.size());
    rays_.resize(static_cast<std::size_t>(cam.width()) * cam.height());
  }
  ~StreamReference() {
    rtcReleaseScene(scene_);
    rtcReleaseDevice(device_);
  }
  StreamReference(const StreamReference&) = delete;
  StreamReference& operator=(const StreamReference&) = delete;

  // Renders into `image`; returns the time spent in rtcIntersect1M alone (ms).
  double render(const Transform& T_WC, DepthImage* image) {
    const int W = cam_.width(), H = cam_.height();
    // The same float rays as DepthCamera: R_WC (x_u, y_v, 1) = (x_u X_C + Z_C) + y_v Y_C.
    const Mat3 R = T_WC.linear();
    for (int u = 0; u < W; ++u) {
      const Vec3 c = R.col(0) * xs_[u] + R.col(2);
      for (int k = 0; k < 3; ++k) col_[3 * u + k] = static_cast<float>(c[k]);
    }
    for (int v = 0; v < H; ++v) {
      const Vec3 r = R.col(1) * ys_[v];
      for (int k = 0; k < 3; ++k) row_[3 * v + k] = static_cast<float>(r[k]);
    }
    float o[3];
    for (int k = 0; k < 3; ++k) o[k] = static_cast<float>(T_WC.translation()[k]);
    const float d_max = static_cast<float>(cam_.dMax());
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u) {
        RTCRayHit& r = rays_[static_cast<std::size_t>(v) * W + u];
        r.ray.org_x = o[0];
        r.ray.org_y = o[1];
        r.ray.org_z = o[2];
        r.ray.tnear = 0.0f;
        r.ray.dir_x = col_[3 * u] + row_[3 * v];
        r.ray.dir_y = col_[3 * u + 1] + row_[3 * v + 1];
        r.ray.dir_z = col_[3 * u + 2] + row_[3 * v + 2];
        r.ray.time = 0.0f;
        r.ray.tfar = d_max;
        r.ray.mask = 0xFFFFFFFFu;
        r.ray.id = 0u;
        r.ray.flags = 0u;
        r.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      }
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    const auto t0 = Clock::now();
    rtcIntersect1M(scene_, &context, rays_.data(), static_cast<unsigned>(rays_.size()), sizeof(RTCRayHit));
    const double ms = msSince(t0);
    float* out = image->data();
    for (std::size_t i = 0; i < rays_.size(); ++i)
      out[i] = (rays_[i].hit.geomID != RTC_INVALID_GEOMETRY_ID && rays_[i].ray.tfar < d_max) ? rays_[i].ray.tfar : 0.0f;
    return ms;
  }

 private:
  PinholeCamera cam_;
  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
  std::vector<double> xs_, ys_;  // eq. 3.2 at unit depth
  std::vector<float> col_, row_;
  std::vector<RTCRayHit> rays_;
};

}  // namespace

int main(int argc, char** argv) {
  int frames = 60, repeats = 3;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--frames" && i + 1 < argc) frames = std::atoi(argv[++i]);
    else if (a == "--repeats" && i + 1 < argc) repeats = std::atoi(argv[++i]);
    else {
      std::fprintf(stderr, "usage: %s [--frames N] [--repeats R]\n", argv[0]);
      return 2;
    }
  }
  if (frames < 1 || repeats < 1) {
    std::fprintf(stderr, "--frames and --repeats must be >= 1\n");
    return 2;
  }

  const TriangleMesh mesh = mazeMesh();
  const PinholeCamera cam(CameraConfig::flybo());
  const std::vector<Transform> poses = mazePath(frames);
  const double rays = static_cast<double>(cam.width()) * cam.height();

  auto t_build = Clock::now();
  const DepthCamera camera1(mesh, cam, 1);
  const double build_ms = msSince(t_build);
  const DepthCamera camera2(mesh, cam, 2);
  StreamReference reference(mesh, cam);

  DepthImage img(cam.width(), cam.height()), ref_img(cam.width(), cam.height());
  std::vector<double> best1, best2, best_ref, best_ref_isect;
  long mismatches = 0, valid = 0;
  for (int r = 0; r < repeats; ++r) {
    std::vector<double> t1, t2, tref, tisect;
    for (int k = 0; k < frames; ++k) {
      auto t0 = Clock::now();
      camera1.render(poses[k], &img);
      t1.push_back(msSince(t0));

      {
        // Embree asks ray-tracing threads to flush denormals; DepthCamera does it internally.
#if defined(__SSE__) || defined(_M_X64)
        const unsigned int csr = _mm_getcsr();
        _mm_setcsr(csr | 0x8040u);
#endif
        t0 = Clock::now();
        tisect.push_back(reference.render(poses[k], &ref_img));
        tref.push_back(msSince(t0));
#if defined(__SSE__) || defined(_M_X64)
        _mm_setcsr(csr);
#endif
      }
      if (r == 0)
        for (std::size_t i = 0; i < img.size(); ++i) {
          mismatches += std::abs(img.data()[i] - ref_img.data()[i]) > 1e-5f;
          valid += img.data()[i] > 0.0f;
        }

      t0 = Clock::now();
      camera2.render(poses[k], &img);
      t2.push_back(msSince(t0));
    }
    keepMin(best1, t1);
    keepMin(best2, t2);
    keepMin(best_ref, tref);
    keepMin(best_ref_isect, tisect);
  }

  // Depth noise on the last frame, for scale (informative).
  DepthNoise noise(DepthNoiseConfig{}, 1);
  DepthImage noisy;
  std::vector<double> tnoise;
  camera1.render(poses[0], &img);
  for (int k = 0; k < 10; ++k) {
    const auto t0 = Clock::now();
    noise.apply(img, &noisy);
    tnoise.push_back(msSince(t0));
  }

  const double ms1 = median(best1), ms2 = median(best2), ms_ref = median(best_ref), ms_isect = median(best_ref_isect);
  const double mrays1 = rays / (ms1 * 1e-3) / 1e6;
  const double mrays_ref = rays / (ms_ref * 1e-3) / 1e6;
  std::printf("depth_mrays_per_s: %.2f\n", mrays1);
  std::printf("ms_per_frame_median: %.3f\n", ms1);
  std::printf("ratio_vs_embree_stream: %.3f\n", mrays1 / mrays_ref);
  std::printf("embree_stream_mrays_per_s: %.2f\n", mrays_ref);
  std::printf("embree_stream_ms_per_frame_median: %.3f\n", ms_ref);
  std::printf("embree_stream_intersect_only_ms_median: %.3f\n", ms_isect);
  std::printf("ratio_vs_embree_stream_intersect_only: %.3f\n", ms_isect / ms1);
  std::printf("threads_2_mrays_per_s: %.2f\n", rays / (ms2 * 1e-3) / 1e6);
  std::printf("threads_2_ms_per_frame_median: %.3f\n", ms2);
  std::printf("thread_scaling_2: %.2f\n", ms1 / ms2);
  std::printf("pixels_differing_from_reference: %ld of %.0f\n", mismatches, rays * frames);
  std::printf("valid_pixel_fraction: %.3f\n", valid / (rays * frames));
  std::printf("depth_noise_ms_per_frame_median: %.3f\n", median(tnoise));
  std::printf("bvh_build_ms: %.2f (%zu triangles)\n", build_ms, mesh.numTriangles());
  std::printf("frames: %d, repeats: %d, image: %dx%d, d_max: %.1f m, fov: %.2f x %.2f deg\n", frames, repeats, cam.width(),
              cam.height(), cam.dMax(), cam.config().fov_h_rad * 180.0 / kPi, cam.config().fov_v_rad * 180.0 / kPi);
  return 0;
}
