// Simulator throughput, as the SITL loop uses it: the depth camera and the quadrotor.
//
//   bench_sim [--frames N] [--repeats R] [--sim-seconds S]
//
// 1. Depth camera: DepthCamera::render (Embree packets of 16 rays) against a plain loop over
//    Embree's ray-stream API on the same scene and the same rays, one thread. Scene: the
//    procedural MAZE shipped as scenes/maze.yaml (generator "maze", seed 1: 20.2 × 20.2 ×
//    2.5 m, 9 × 9 cells). Camera: FLYBO (600 × 450, 90° × 73.74°, 5 m, thesis §3.4.1), N
//    poses visiting the cell centres in serpentine order at 1.2 m, yaw turning 50° per frame,
//    elevation within ±0.15 rad. Each frame's time is the fastest of R passes over the path
//    (this machine is shared; the minimum is the repeatable figure); the figure is the median
//    frame. The reference is timed like render(): it generates the rays of a 32 × 32 pixel
//    tile, calls rtcIntersect1M on them (RTC_INTERSECT_CONTEXT_FLAG_COHERENT), writes the
//    tile's pixels, tile after tile: the rays stay in the cache, as DepthCamera's do, so the
//    ratio compares tracing, not the memory layout of a whole frame of rays.
// 2. Dynamics: 1 kHz steps with the geometric controller in the loop, flying a figure-eight
//    inside a furnished room mesh, the collision sphere checked against the mesh every step;
//    then the pieces (controller, dynamics alone, collision query with the grid vs brute force).
//
// Prints depth_mrays_per_s, ms_per_frame_median, ratio_vs_embree_stream, dynamics_steps_per_s
// first, then informative lines.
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

#include "sim/sensors/depth_camera.hpp"
#include "sim/world/scene_generators.hpp"
#include "sim/sensors/sensor_noise.hpp"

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

TriangleMesh mazeMesh() { return generateScene("maze", {}, 1).mesh; }

// n camera poses visiting the centres of the 9 × 9 cells of the 20.2 m maze in serpentine
// order (rows along x, alternating direction), 1.2 m up.
std::vector<Transform> mazePath(int n) {
  const double cell = 20.2 / 9.0;
  std::vector<Vec3> centres;
  for (int j = 0; j < 9; ++j)
    for (int i = 0; i < 9; ++i) {
      const int ii = j % 2 == 0 ? i : 8 - i;
      centres.push_back(Vec3(-10.1 + cell * (ii + 0.5), -10.1 + cell * (j + 0.5), 1.2));
    }
  std::vector<Transform> poses;
  for (int k = 0; k < n; ++k)
    poses.push_back(cameraPose(centres[static_cast<std::size_t>(k) % centres.size()], 0.8726646 * k,
                               0.15 * std::sin(0.3 * k)));
  return poses;
}

// The reference: Embree's stream API over cache-sized tiles, the simplest fast way to use Embree.
// Same scene settings and the same float ray arithmetic as DepthCamera.
class StreamReference {
 public:
  static constexpr int kTile = 32;
  StreamReference(const TriangleMesh& mesh, const PinholeCamera& cam) : cam_(cam) {
    device_ = rtcNewDevice("threads=1");
    if (!device_) {
      std::fprintf(stderr, "rtcNewDevice failed\n");
      std::exit(1);
    }
    scene_ = rtcNewScene(device_);
    rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_HIGH);
    rtcSetSceneFlags(scene_, RTC_SCENE_FLAG_ROBUST);  // as DepthCamera: watertight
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
    for (int u = 0; u < cam.width(); ++u) xs_.push_back((u - cam.cx()) / cam.fx());
    for (int v = 0; v < cam.height(); ++v) ys_.push_back((v - cam.cy()) / cam.fy());
    col_.resize(3 * xs_.size());
    row_.resize(3 * ys_.size());
    rays_.resize(static_cast<std::size_t>(kTile) * kTile);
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
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    float* out = image->data();
    double ms = 0.0;
    // Tiles of kTile × kTile pixels, one stream call each: the rays of a tile (80 kB) stay in
    // the cache from their generation to their hits, so the ratio compares tracing, not the
    // memory traffic of a whole frame's rays.
    for (int v0 = 0; v0 < H; v0 += kTile)
      for (int u0 = 0; u0 < W; u0 += kTile) {
        const int v1 = std::min(H, v0 + kTile), u1 = std::min(W, u0 + kTile);
        std::size_t n = 0;
        for (int v = v0; v < v1; ++v)
          for (int u = u0; u < u1; ++u) {
            RTCRayHit& r = rays_[n++];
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
        const auto t0 = Clock::now();
        rtcIntersect1M(scene_, &context, rays_.data(), static_cast<unsigned>(n), sizeof(RTCRayHit));
        ms += msSince(t0);
        n = 0;
        for (int v = v0; v < v1; ++v)
          for (int u = u0; u < u1; ++u, ++n)
            out[static_cast<std::size_t>(v) * W + u] =
                (rays_[n].hit.geomID != RTC_INVALID_GEOMETRY_ID && rays_[n].ray.tfar < d_max) ? rays_[n].ray.tfar : 0.0f;
      }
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

void cameraBench(int frames, int repeats) {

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
  // The textbook reference, one thread: three N(0, 1) deviates a valid pixel (two rounded
  // jitter offsets, one axial) from std::mt19937_64 through the same ziggurat, as the noise
  // was drawn before its table and xoshiro256++ streams.
  std::vector<double> tnoise_ref;
  {
    std::mt19937_64 g(1);
    const DepthNoiseConfig nc;
    const int W = img.width(), H = img.height();
    for (int k = 0; k < 10; ++k) {
      const auto t0 = Clock::now();
      for (int v = 0; v < H; ++v) {
        float* out = noisy.row(v);
        for (int u = 0; u < W; ++u) {
          const long du = std::lround(nc.jitter_sigma_px * standardNormal(g));
          const long dv = std::lround(nc.jitter_sigma_px * standardNormal(g));
          const double z = img.at(static_cast<int>(std::clamp<long>(u + du, 0, W - 1)),
                                  static_cast<int>(std::clamp<long>(v + dv, 0, H - 1)));
          out[u] = z > 0.0 && z < nc.d_max_m
                       ? static_cast<float>(z + nc.axial_coeff_per_m * z * z * standardNormal(g))
                       : 0.0f;
        }
      }
      tnoise_ref.push_back(msSince(t0));
    }
  }
  DepthNoiseConfig noise2_cfg;
  noise2_cfg.threads = 2;
  DepthNoise noise2(noise2_cfg, 1);
  std::vector<double> tnoise2;
  for (int k = 0; k < 10; ++k) {
    const auto t0 = Clock::now();
    noise2.apply(img, &noisy);
    tnoise2.push_back(msSince(t0));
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
  std::printf("depth_noise_threads_2_ms_per_frame_median: %.3f\n", median(tnoise2));
  std::printf("depth_noise_reference_ms_per_frame_median: %.3f (three mt19937_64 deviates a pixel, one thread)\n",
              median(tnoise_ref));
  std::printf("depth_noise_ratio_vs_reference: %.2f\n", median(tnoise_ref) / median(tnoise));
  std::printf("depth_noise_share_of_render: %.3f (one thread each)\n", median(tnoise) / ms1);
  std::printf("bvh_build_ms: %.2f (%zu triangles)\n", build_ms, mesh.numTriangles());
  std::printf("frames: %d, repeats: %d, image: %dx%d, d_max: %.1f m, fov: %.2f x %.2f deg\n", frames, repeats, cam.width(),
              cam.height(), cam.dMax(), cam.config().fovHorizontalRad() * 180.0 / kPi, cam.config().fovVerticalRad() * 180.0 / kPi);
  }

// ---------------------------------------------------------------------------------------------
// Dynamics

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "voxplore/recon/triangle_mesh.hpp"
#include "sim/vehicle/quadrotor.hpp"
#include "voxplore/control/geometric_controller.hpp"

namespace dyn {

using voxplore::FlatReference;
using voxplore::Vec3;
using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Rectangle split into n1 × n2 quads (two triangles each), normal e1 × e2.
void addTiledQuad(voxplore::TriangleMesh* m, const Vec3& p0, const Vec3& e1, const Vec3& e2, int n1, int n2) {
  for (int i = 0; i < n1; ++i)
    for (int j = 0; j < n2; ++j) m->addQuad(p0 + e1 * (double(i) / n1) + e2 * (double(j) / n2), e1 / n1, e2 / n2);
}

// A 12 × 10 × 3 m room (inward faces tiled in ~1.5 m quads) with eight pillars and a table.
voxplore::TriangleMesh furnishedRoom() {
  voxplore::TriangleMesh m;
  const Vec3 lo(-6, -5, 0), hi(6, 5, 3);
  const Vec3 ex(12, 0, 0), ey(0, 10, 0), ez(0, 0, 3);
  addTiledQuad(&m, lo, ex, ey, 8, 7);            // floor, normal +z
  addTiledQuad(&m, lo + ez, ey, ex, 7, 8);       // ceiling, -z
  addTiledQuad(&m, lo, ez, ex, 2, 8);            // wall y = -5, +y
  addTiledQuad(&m, lo + ey, ex, ez, 8, 2);       // wall y = 5, -y
  addTiledQuad(&m, lo, ey, ez, 7, 2);            // wall x = -6, +x
  addTiledQuad(&m, lo + ex, ez, ey, 2, 7);       // wall x = 6, -x
  for (int i = 0; i < 8; ++i) {
    const double a = 2.0 * M_PI * i / 8.0;
    const Vec3 c(4.6 * std::cos(a), 3.8 * std::sin(a), 0.0);
    m.addBox(c - Vec3(0.25, 0.25, 0.0), c + Vec3(0.25, 0.25, 3.0));
  }
  m.addBox(Vec3(-0.6, -0.4, 0.0), Vec3(0.6, 0.4, 0.75));  // table under the crossing point
  return m;
}

// Gerono figure-eight (x = A sin θ, y = B sin θ cos θ, z = 1.2 m) flown periodically after a
// smooth start: θ̇ = Ω s(t/T) with the quintic smoothstep s for t < T, then Ω.
struct Lemniscate {
  double A = 2.0, B = 2.0, T = 3.0, z = 1.2;
  double omega = 1.5 / std::sqrt(8.0);  // 1.5 m/s peak speed

  FlatReference operator()(double t) const {
    double th, th1, th2, th3;
    if (t < T) {
      const double u = t / T;
      th = omega * T * u * u * u * u * (2.5 - 3.0 * u + u * u);
      th1 = omega * u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
      th2 = omega * 30.0 * u * u * (1 - u) * (1 - u) / T;
      th3 = omega * 60.0 * u * (1 - u) * (1 - 2 * u) / (T * T);
    } else {
      th = omega * (0.5 * T + (t - T));
      th1 = omega;
      th2 = th3 = 0.0;
    }
    const double s = std::sin(th), c = std::cos(th), s2 = std::sin(2 * th), c2 = std::cos(2 * th);
    const Vec3 f1(A * c, B * c2, 0), f2(-A * s, -2 * B * s2, 0), f3(-A * c, -4 * B * c2, 0);
    FlatReference r;
    r.p_W = Vec3(A * s, 0.5 * B * s2, z);
    r.v_W = f1 * th1;
    r.a_W = f2 * th1 * th1 + f1 * th2;
    r.j_W = f3 * th1 * th1 * th1 + 3.0 * f2 * th1 * th2 + f1 * th3;
    r.yaw_rad = 0.6 * s;
    r.yaw_rate_radps = 0.6 * c * th1;
    return r;
  }
};

voxplore::sim::QuadrotorState hoverAt(const voxplore::QuadrotorParams& p, const Vec3& p_W) {
  voxplore::sim::QuadrotorState s;
  s.p_W = p_W;
  s.rotor_speeds_radps.fill(p.hoverRotorSpeedRadps());
  return s;
}

}  // namespace dyn

using namespace dyn;

void dynamicsBench(double sim_seconds) {
  const double dt = 1e-3;
  const long steps = std::lround(sim_seconds / dt);
  const voxplore::QuadrotorParams params = voxplore::QuadrotorParams::hummingbird();
  const voxplore::GeometricController ctrl(params);
  const voxplore::TriangleMesh scene = furnishedRoom();
  const Lemniscate ref;

  // 1. Full loop: reference, controller, dynamics, collision check — the SITL inner loop.
  voxplore::sim::Quadrotor quad(params);
  quad.setScene(scene);
  quad.reset(hoverAt(params, ref(0).p_W));
  double sum2 = 0.0, min_clearance = 1e9;
  long saturated = 0, done = 0;
  const auto t0 = Clock::now();
  for (long k = 0; k < steps; ++k) {
    const FlatReference r = ref(k * dt);
    const voxplore::sim::QuadrotorState s = quad.state();
    sum2 += (s.p_W - r.p_W).squaredNorm();
    const voxplore::ControlOutput out = ctrl.compute(r, s.multirotor());
    saturated += out.saturated ? 1 : 0;
    quad.commandRotorSpeeds(out.rotor_speeds_radps);
    if (!quad.step(dt)) break;
    ++done;
  }
  const double loop_s = secondsSince(t0);
  // Clearance sampled afterwards so that it does not count in the timed loop.
  {
    voxplore::sim::Quadrotor replay(params);
    replay.setScene(scene);
    replay.reset(hoverAt(params, ref(0).p_W));
    for (long k = 0; k < done; k += 10) {
      for (int j = 0; j < 10 && k + j < done; ++j) {
        const voxplore::sim::QuadrotorState s = replay.state();
        replay.commandRotorSpeeds(ctrl.compute(ref((k + j) * dt), s.multirotor()).rotor_speeds_radps);
        replay.step(dt);
      }
      min_clearance = std::min(min_clearance, replay.distanceToScene(replay.state().p_W, 2.0));
    }
  }

  // 2. The pieces, each timed alone.
  const int reps = 200000;
  double sink = 0.0;
  auto t1 = Clock::now();
  {
    voxplore::MultirotorState s;
    s.p_W = Vec3(0.01, -0.02, 1.19);
    for (int k = 0; k < reps; ++k) sink += ctrl.compute(ref(4.0 + k * 1e-4), s).thrust_N;
  }
  const double ctrl_us = secondsSince(t1) / reps * 1e6;

  voxplore::sim::Quadrotor bare(params);  // no scene: dynamics only
  bare.reset(hoverAt(params, Vec3(0, 0, 1.2)));
  t1 = Clock::now();
  for (int k = 0; k < reps; ++k) bare.step(dt);
  const double dyn_us = secondsSince(t1) / reps * 1e6;
  sink += bare.state().p_W.z();

  std::mt19937 rng(1);
  std::uniform_real_distribution<double> ux(-5.5, 5.5), uy(-4.5, 4.5), uz(0.3, 2.7);
  std::vector<Vec3> pts(20000);
  for (Vec3& p : pts) p = Vec3(ux(rng), uy(rng), uz(rng));
  t1 = Clock::now();
  for (const Vec3& p : pts) sink += quad.distanceToScene(p, params.collision_radius_m);
  const double grid_us = secondsSince(t1) / pts.size() * 1e6;
  double brute_mismatch = 0.0;
  std::vector<Vec3> a(scene.numTriangles()), b(a.size()), c(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    a[i] = scene.vertices[scene.triangles[i][0]].cast<double>();
    b[i] = scene.vertices[scene.triangles[i][1]].cast<double>();
    c[i] = scene.vertices[scene.triangles[i][2]].cast<double>();
  }
  t1 = Clock::now();
  std::vector<double> brute(pts.size());
  for (std::size_t k = 0; k < pts.size(); ++k) {
    double best = params.collision_radius_m;
    for (std::size_t i = 0; i < a.size(); ++i)
      best = std::min(best, (pts[k] - voxplore::closestPointOnTriangle(pts[k], a[i], b[i], c[i])).norm());
    brute[k] = best;
  }
  const double brute_us = secondsSince(t1) / pts.size() * 1e6;
  for (std::size_t k = 0; k < pts.size(); ++k)
    brute_mismatch = std::max(brute_mismatch, std::abs(brute[k] - quad.distanceToScene(pts[k], params.collision_radius_m)));

  const double steps_per_s = done / loop_s;
  std::printf("dynamics_steps_per_s: %.0f\n", steps_per_s);
  std::printf("real_time_factor: %.1f  (1 kHz steps, controller + dynamics + collision, one core)\n", steps_per_s * dt);
  std::printf("us_per_step_full_loop: %.3f\n", loop_s / done * 1e6);
  std::printf("us_per_controller_call: %.3f\n", ctrl_us);
  std::printf("us_per_dynamics_step_no_scene: %.3f\n", dyn_us);
  std::printf("scene_triangles: %zu\n", scene.numTriangles());
  std::printf("us_per_collision_query_grid: %.3f\n", grid_us);
  std::printf("us_per_collision_query_brute_force: %.3f  (grid speed-up %.1fx, max |difference| %.2e m)\n", brute_us,
              brute_us / grid_us, brute_mismatch);
  std::printf("sim_time_s: %.1f  steps: %ld  contacts: %zu\n", done * dt, done, quad.contacts().size());
  std::printf("figure_eight_rmse_m: %.4f  saturated_steps: %ld  min_clearance_m: %.3f\n", std::sqrt(sum2 / done),
              saturated, min_clearance);
  if (sink == 42.0) std::printf(" \n");  // keeps the timed work observable
  }

int main(int argc, char** argv) {
  int frames = 60, repeats = 3;
  double sim_seconds = 60.0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--frames" && i + 1 < argc) frames = std::atoi(argv[++i]);
    else if (a == "--repeats" && i + 1 < argc) repeats = std::atoi(argv[++i]);
    else if (a == "--sim-seconds" && i + 1 < argc) sim_seconds = std::atof(argv[++i]);
    else {
      std::fprintf(stderr, "usage: %s [--frames N] [--repeats R] [--sim-seconds S]\n", argv[0]);
      return 2;
    }
  }
  if (frames < 1 || repeats < 1 || !(sim_seconds > 0.0)) {
    std::fprintf(stderr, "--frames and --repeats must be >= 1, --sim-seconds > 0\n");
    return 2;
  }
  cameraBench(frames, repeats);
  dynamicsBench(sim_seconds);
  return 0;
}
