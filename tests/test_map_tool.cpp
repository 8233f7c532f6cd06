// voxplore-map: recorded depth sequences (TUM RGB-D and 7-Scenes layouts) mapped and
// reconstructed. The sequences are rendered here, from an analytic room, written as a
// recording would be (16-bit PNG, the layout's pose files), damaged on purpose, then mapped by
// the tool and compared with the in-process integration of the same frames.
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "map_tool.hpp"
#include "output_schema.hpp"
#include "sim/world/box_world.hpp"
#include "voxplore/core/depth_integrator.hpp"
#include "voxplore/core/error.hpp"
#include "voxplore/core/map_io.hpp"

using namespace voxplore;
using namespace voxplore::maptool;
namespace fs = std::filesystem;

namespace {

sim::BoxWorld room() {
  sim::BoxWorld w(sim::Aabb{Vec3(-2.03, -1.46, 0.02), Vec3(1.97, 1.54, 2.52)});
  w.addSolid(sim::Aabb{Vec3(0.55, -0.42, 0.02), Vec3(1.23, 0.31, 0.81)});
  return w;
}

// A slow turn on the spot with a little drift: the camera pose of frame k.
Transform truePose(int k) {
  const double a = 0.35 * k;
  return cameraPose(Vec3(-0.4 + 0.02 * k, 0.1 * std::sin(a), 1.2 + 0.01 * k), a, 0.15 * std::sin(0.7 * a));
}

std::string fmt17(double x) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", x);
  return b;
}

struct Sequence {
  fs::path dir;
  std::vector<cv::Mat> raw;         // what each PNG holds (before damage)
  std::vector<Transform> T_WC;      // what each pose file says, as the tool reads it
  std::vector<bool> usable;         // integrated by the tool
  int corrupt = -1, no_pose = -1;
};

constexpr int kFrames = 16;

// Renders the frames and writes their 16-bit PNGs at `scale` units per metre (0 where nothing
// was hit). Frame `corrupt` is cut to half its bytes.
void writeFrames(Sequence* s, const PinholeCamera& cam, double scale, const std::string& name_of_frame_fmt) {
  const sim::BoxWorld w = room();
  for (int k = 0; k < kFrames; ++k) {
    const DepthImage d = w.render(cam, truePose(k));
    cv::Mat m(cam.height(), cam.width(), CV_16UC1);
    for (int v = 0; v < cam.height(); ++v)
      for (int u = 0; u < cam.width(); ++u) {
        const float z = d.at(u, v);
        m.at<std::uint16_t>(v, u) = z > 0.0f ? static_cast<std::uint16_t>(std::lround(z * scale)) : 0;
      }
    char name[64];
    std::snprintf(name, sizeof name, name_of_frame_fmt.c_str(), k);
    const fs::path p = s->dir / name;
    fs::create_directories(p.parent_path());
    ASSERT_TRUE(cv::imwrite(p.string(), m));
    s->raw.push_back(m);
    if (k == s->corrupt) {
      const auto size = fs::file_size(p);
      fs::resize_file(p, size / 2);
    }
  }
}

// TUM layout: depth.txt, groundtruth.txt (quaternions written with 17 digits, so that the
// tool reads the exact values), depth/<stamp>.png. Frame 5 has no trajectory sample near it.
Sequence writeTum(const fs::path& dir, const PinholeCamera& cam) {
  Sequence s;
  s.dir = dir;
  s.corrupt = 9;
  s.no_pose = 5;
  fs::remove_all(dir);
  fs::create_directories(dir / "depth");
  writeFrames(&s, cam, 5000.0, "depth/%02d.png");
  std::ofstream depth(dir / "depth.txt"), gt(dir / "groundtruth.txt");
  depth << "# depth maps\n# file: 'rgbd_dataset_test'\n# timestamp filename\n";
  gt << "# ground truth trajectory\n# timestamp tx ty tz qx qy qz qw\n";
  for (int k = 0; k < kFrames; ++k) {
    const double t = 1305031102.0 + 0.5 * k;  // 2 Hz: no interpolation reaches a missing sample
    char stamp[32];
    std::snprintf(stamp, sizeof stamp, "%.6f", t);
    char file[16];
    std::snprintf(file, sizeof file, "depth/%02d.png", k);
    depth << stamp << ' ' << file << '\n';
    const Transform T = truePose(k);
    const Eigen::Quaterniond q(T.linear());
    if (k == 3) gt << stamp << " 1.0 2.0 oops\n";  // a damaged line: left out, counted
    if (k != s.no_pose)
      gt << stamp << ' ' << fmt17(T.translation().x()) << ' ' << fmt17(T.translation().y()) << ' '
         << fmt17(T.translation().z()) << ' ' << fmt17(q.x()) << ' ' << fmt17(q.y()) << ' ' << fmt17(q.z()) << ' '
         << fmt17(q.w()) << '\n';
    Transform R = Transform::Identity();
    R.linear() = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).normalized().toRotationMatrix();
    R.translation() = T.translation();
    s.T_WC.push_back(R);
    s.usable.push_back(k != s.corrupt && k != s.no_pose);
  }
  return s;
}

// 7-Scenes layout: frame-NNNNNN.depth.png (millimetres, 65535 where there is no reading) and
// frame-NNNNNN.pose.txt (4 x 4 camera-to-world). Frame 5 has no pose file, frame 11 a cut PNG.
Sequence writeSevenScenes(const fs::path& dir, const PinholeCamera& cam) {
  Sequence s;
  s.dir = dir;
  s.corrupt = 11;
  s.no_pose = 5;
  fs::remove_all(dir);
  fs::create_directories(dir);
  writeFrames(&s, cam, 1000.0, "frame-%06d.depth.png");
  for (int k = 0; k < kFrames; ++k) {
    // 7-Scenes marks "no reading" with 65535, not 0.
    cv::Mat& m = s.raw[k];
    m.setTo(65535, m == 0);
    char name[64];
    std::snprintf(name, sizeof name, "frame-%06d.depth.png", k);
    if (k != s.corrupt) cv::imwrite((dir / name).string(), m);  // the corrupt one stays cut
    const Transform T = truePose(k);
    Transform R = T;
    if (k != s.no_pose) {
      std::snprintf(name, sizeof name, "frame-%06d.pose.txt", k);
      std::ofstream f(dir / name);
      // 7 significant digits, as the dataset writes them: orthonormal only to about 1e-7..1e-4
      for (int r = 0; r < 4; ++r) {
        for (int c = 0; c < 4; ++c) {
          char v[32];
          std::snprintf(v, sizeof v, "%.7e", T.matrix()(r, c));
          f << v << (c == 3 ? "\n" : "\t");
          R.matrix()(r, c) = std::strtod(v, nullptr);
        }
      }
    }
    s.T_WC.push_back(orthonormalisedPose(R, "test pose"));
    s.usable.push_back(k != s.corrupt && k != s.no_pose);
  }
  return s;
}

MapConfig boxOf() {
  MapConfig c;
  c.box_min_W = Vec3(-2.5, -2.0, -0.3);
  c.box_max_W = Vec3(2.5, 2.0, 2.9);
  c.resolution_m = 0.05;
  c.depth_pixels = DepthPixelPolicy::realSensor();
  return c;
}

// The frames integrated here, with the decoding the tool documents: d = raw / scale in double,
// stored as float; the layout's invalid codes NaN.
std::string referenceMap(const Sequence& s, const PinholeCamera& cam, const DepthDecoding& dec) {
  OccupancyMap map(boxOf());
  DepthIntegrator integrator(cam);
  for (int k = 0; k < kFrames; ++k) {
    if (!s.usable[k]) continue;
    DepthImage d(cam.width(), cam.height());
    for (int v = 0; v < cam.height(); ++v)
      for (int u = 0; u < cam.width(); ++u) {
        const std::uint16_t raw = s.raw[k].at<std::uint16_t>(v, u);
        bool invalid = false;
        for (std::uint16_t c : dec.invalid_raw) invalid |= raw == c;
        d.at(u, v) = invalid ? std::numeric_limits<float>::quiet_NaN() : static_cast<float>(raw / dec.depth_scale);
      }
    integrator.integrate(d, s.T_WC[k], map);
  }
  std::ostringstream os;
  saveMap(map, os);
  return os.str();
}

std::string fileBytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

std::vector<std::string> statuses(const fs::path& csv) {
  std::ifstream f(csv);
  std::string line;
  std::getline(f, line);
  std::vector<std::string> out;
  while (std::getline(f, line)) {
    std::stringstream ss(line);
    std::string a, b, c;
    std::getline(ss, a, ',');
    std::getline(ss, b, ',');
    std::getline(ss, c, ',');
    out.push_back(c);
  }
  return out;
}

MapToolConfig toolConfig(const Sequence& s, DatasetLayout layout, const fs::path& out) {
  MapToolConfig c;
  c.layout = layout;
  c.dataset_dir = s.dir.string();
  c.out_dir = out.string();
  c.camera = cameraPreset(layout == DatasetLayout::kTum ? "tum" : "7scenes");
  c.decoding.depth_scale = layout == DatasetLayout::kTum ? 5000.0 : 1000.0;
  c.decoding.invalid_raw = layout == DatasetLayout::kTum ? std::vector<std::uint16_t>{0} : std::vector<std::uint16_t>{0, 65535};
  c.map = boxOf();
  c.auto_box = false;
  c.progress = false;
  return c;
}

void expectMatchesReference(const Sequence& s, const MapToolConfig& c, const MapToolResult& r) {
  const PinholeCamera cam(c.camera);
  EXPECT_EQ(r.frames.listed, static_cast<std::size_t>(kFrames));
  EXPECT_EQ(r.frames.integrated, static_cast<std::size_t>(kFrames - 2));
  EXPECT_EQ(r.frames.no_pose, 1u);
  EXPECT_EQ(r.frames.unreadable + r.frames.missing, 1u);
  EXPECT_EQ(r.frames.non_rigid_pose, 0u);
  EXPECT_GT(r.occupied_voxels, 10000u);
  EXPECT_GT(r.mesh_triangles, 10000u);
  // The map, voxel for voxel: the tool's file is the in-process integration's.
  EXPECT_TRUE(fileBytes(fs::path(c.out_dir) / "map.vxm") == referenceMap(s, cam, c.decoding));
  const std::vector<std::string> st = statuses(fs::path(c.out_dir) / "frames.csv");
  ASSERT_EQ(st.size(), static_cast<std::size_t>(kFrames));
  EXPECT_EQ(st[s.no_pose], "no_pose");
  EXPECT_TRUE(st[s.corrupt] == "unreadable" || st[s.corrupt] == "missing") << st[s.corrupt];
  EXPECT_EQ(st[0], "integrated");
}

}  // namespace

TEST(MapTool, ATumSequenceIsMappedExactlyLikeItsFramesInProcessAndItsDamageCounted) {
  const fs::path dir = fs::path(::testing::TempDir()) / "voxplore_tum_seq";
  const PinholeCamera cam(cameraPreset("tum"));
  const Sequence s = writeTum(dir, cam);
  const MapToolConfig c = toolConfig(s, DatasetLayout::kTum, dir / "out");
  const MapToolResult r = runMapTool(c, nullptr);
  std::printf("TUM: %zu frames integrated, %zu occupied voxels, mapping %.2f ms/frame, %zu mesh triangles\n",
              r.frames.integrated, r.occupied_voxels, r.mapping_ms_median, r.mesh_triangles);
  expectMatchesReference(s, c, r);
  EXPECT_EQ(r.frames.unreadable, 1u);
  EXPECT_EQ(r.frames.trajectory_lines_skipped, 1u);
  for (const char* f : {"map.vxm", "occupied.ply", "reconstruction.ply", "frames.csv", "summary.json"})
    EXPECT_TRUE(fs::exists(dir / "out" / f)) << f;
}

TEST(MapTool, ASevenScenesSequenceIsMappedExactlyLikeItsFramesInProcess) {
  const fs::path dir = fs::path(::testing::TempDir()) / "voxplore_7scenes_seq";
  const PinholeCamera cam(cameraPreset("7scenes"));
  const Sequence s = writeSevenScenes(dir, cam);
  const MapToolConfig c = toolConfig(s, DatasetLayout::kSevenScenes, dir / "out");
  const MapToolResult r = runMapTool(c, nullptr);
  expectMatchesReference(s, c, r);
  EXPECT_EQ(r.frames.unreadable, 1u);
  // A frame whose image is gone altogether: missing, the rest as before.
  fs::remove(s.dir / "frame-000011.depth.png");
  const MapToolResult r2 = runMapTool(c, nullptr);
  EXPECT_EQ(r2.frames.missing, 1u);
  EXPECT_EQ(r2.frames.unreadable, 0u);
  EXPECT_EQ(r2.frames.integrated, static_cast<std::size_t>(kFrames - 2));
}

TEST(MapTool, TheBinaryWritesTheSameMapAndItsOutputsMatchTheSchemaInDocsOutputsMd) {
  const fs::path dir = fs::path(::testing::TempDir()) / "voxplore_tum_cli";
  const PinholeCamera cam(cameraPreset("tum"));
  const Sequence s = writeTum(dir, cam);
  {
    std::ofstream y(dir / "map.yaml");
    y << "layout: tum\ncamera: tum\nmap:\n  resolution_m: 0.05\n  box_min: [-2.5, -2.0, -0.3]\n  box_max: [2.5, 2.0, 2.9]\n";
  }
  const std::string cmd = std::string(VOXPLORE_MAP_BIN) + " --tum " + dir.string() + " --config " +
                          (dir / "map.yaml").string() + " --out " + (dir / "out").string() + " --quiet > " +
                          (dir / "stdout.txt").string() + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << fileBytes(dir / "stdout.txt");
  EXPECT_NE(fileBytes(dir / "stdout.txt").find("14 of 16 frames integrated"), std::string::npos) << fileBytes(dir / "stdout.txt");
  EXPECT_TRUE(fileBytes(dir / "out" / "map.vxm") == referenceMap(s, cam, DepthDecoding{5000.0, {0}}));
  const auto docs = voxplore::testing::outputSchema(VOXPLORE_DOCS_DIR);
  ASSERT_TRUE(docs.count("voxplore-map summary.json"));
  ASSERT_TRUE(docs.count("voxplore-map frames.csv"));
  EXPECT_EQ(voxplore::testing::jsonKeys(dir / "out" / "summary.json"),
            voxplore::testing::expectedFields(docs.at("voxplore-map summary.json"), {"always"}));
  EXPECT_EQ(voxplore::testing::csvHeader(dir / "out" / "frames.csv"),
            voxplore::testing::expectedFields(docs.at("voxplore-map frames.csv"), {"always"}));
  // A config the tool does not understand: exit 2, the line named, nothing written.
  {
    std::ofstream y(dir / "bad.yaml");
    y << "layout: tum\nmap:\n  resolution: 0.05\n";
  }
  const std::string bad = std::string(VOXPLORE_MAP_BIN) + " --tum " + dir.string() + " --config " +
                          (dir / "bad.yaml").string() + " --out " + (dir / "out_bad").string() + " --quiet > " +
                          (dir / "bad.txt").string() + " 2>&1";
  const int rc = std::system(bad.c_str());
  EXPECT_EQ(WEXITSTATUS(rc), 2);
  EXPECT_NE(fileBytes(dir / "bad.txt").find("line 3: unknown map setting 'resolution'"), std::string::npos)
      << fileBytes(dir / "bad.txt");
  EXPECT_FALSE(fs::exists(dir / "out_bad" / "map.vxm"));
}

TEST(MapTool, TumPosesAreInterpolatedBetweenTrajectorySamplesWithinTheTolerances) {
  // A trajectory at 100 Hz of a constant-rate turn and a straight line: the pose between two
  // samples is the motion's own (slerp and lerp are exact for it).
  std::string text = "# timestamp tx ty tz qx qy qz qw\n";
  const auto poseAtTime = [](double t) {
    Transform T = Transform::Identity();
    T.linear() = Eigen::AngleAxisd(0.8 * t, Vec3(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
    T.translation() = Vec3(0.4 * t, -0.2 * t, 1.0 + 0.1 * t);
    return T;
  };
  for (int k = 0; k <= 300; ++k) {
    if (k >= 150 && k < 170) continue;  // a 0.2 s hole in the motion capture
    const double t = 100.0 + 0.01 * k;
    const Transform T = poseAtTime(t - 100.0);
    const Eigen::Quaterniond q(T.linear());
    text += fmt17(t) + " " + fmt17(T.translation().x()) + " " + fmt17(T.translation().y()) + " " +
            fmt17(T.translation().z()) + " " + fmt17(q.x()) + " " + fmt17(q.y()) + " " + fmt17(q.z()) + " " +
            fmt17(q.w()) + "\n";
  }
  const std::vector<StampedPose> tr = parseTumTrajectory(text, "groundtruth.txt");
  ASSERT_EQ(tr.size(), 281u);
  const TumAssociation assoc;
  Transform T;
  std::string why;
  for (const double t : {100.004, 100.5551, 101.2349, 102.9999}) {
    ASSERT_TRUE(poseAt(tr, t, assoc, &T, &why)) << t << ": " << why;
    const Transform ref = poseAtTime(t - 100.0);
    EXPECT_LT((T.translation() - ref.translation()).norm(), 1e-9) << t;
    EXPECT_LT((T.linear() - ref.linear()).cwiseAbs().maxCoeff(), 1e-9) << t;
  }
  // In the hole: 0.21 s between the samples around it, over max_gap_s, and none within 20 ms.
  EXPECT_FALSE(poseAt(tr, 101.595, assoc, &T, &why));
  EXPECT_NE(why.find("no trajectory sample within 0.020000 s"), std::string::npos) << why;
  // Near its edge the nearest sample serves.
  ASSERT_TRUE(poseAt(tr, 101.505, assoc, &T, &why)) << why;
  EXPECT_LT((T.translation() - poseAtTime(1.49).translation()).norm(), 1e-12);
  // Before the first sample and after the last, only within max_dt_s.
  EXPECT_TRUE(poseAt(tr, 99.99, assoc, &T, &why));
  EXPECT_FALSE(poseAt(tr, 99.97, assoc, &T, &why));
  EXPECT_FALSE(poseAt(tr, 103.03, assoc, &T, &why));
}

TEST(MapTool, MalformedTrajectoriesPosesAndConfigsAreRefusedWithTheLine) {
  const auto error = [](auto f) {
    try {
      f();
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_NE(error([] { parseTumTrajectory("1 2 3 4 0 0 0 1\n2 2 3 4 0 0 0\n", "gt.txt"); })
                .find("gt.txt, line 2: expected 8 fields"),
            std::string::npos);
  EXPECT_NE(error([] { parseTumTrajectory("1 2 3 nan 0 0 0 1\n", "gt.txt"); }).find("line 1: field 4 'nan'"),
            std::string::npos);
  EXPECT_NE(error([] { parseTumTrajectory("1 0 0 0 0 0 0 0\n", "gt.txt"); }).find("norm is 0"), std::string::npos);
  EXPECT_NE(error([] { parseTumTrajectory("2 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n", "gt.txt"); })
                .find("line 2: timestamp 1 does not follow"),
            std::string::npos);
  // Given a list, damaged lines are left out and described instead.
  std::vector<std::string> skipped;
  const auto kept = parseTumTrajectory("1 0 0 0 0 0 0 1\n2 0 0\n1.5 0 0 0 0 0 0 1\n3 0 0 0 0 0 0 1\n", "gt.txt", &skipped);
  ASSERT_EQ(kept.size(), 3u);
  EXPECT_EQ(kept[2].t_s, 3.0);
  ASSERT_EQ(skipped.size(), 1u);
  EXPECT_NE(skipped[0].find("line 2: expected 8 fields"), std::string::npos);
  EXPECT_NE(error([] { parseSevenScenesPose("1 0 0 0\n0 1 0 0\n0 0 1 0\n", "p.txt"); }).find("12 numbers"),
            std::string::npos);
  EXPECT_NE(error([] { parseSevenScenesPose("1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 x", "p.txt"); }).find("'x'"),
            std::string::npos);
  EXPECT_NE(error([] { parseMapToolConfig("camera: kinect\n", "m.yaml"); }).find("camera preset 'kinect' is unknown"),
            std::string::npos);
  EXPECT_NE(error([] { parseMapToolConfig("map:\n  box_min: [0, 0, 0]\n", "m.yaml"); }).find("go together"),
            std::string::npos);
  EXPECT_NE(error([] { parseMapToolConfig("frame_step: 1.5\n", "m.yaml"); }).find("line 1: frame_step must be a whole number"),
            std::string::npos);
  EXPECT_NE(error([] { parseMapToolConfig("invalid_raw: [70000]\n", "m.yaml"); }).find("0 .. 65535"), std::string::npos);
  EXPECT_NE(error([] { parseMapToolConfig("speed: 3\n", "m.yaml"); }).find("unknown setting 'speed'"), std::string::npos);
  // A full camera: fx ≠ fy, a lens; then validated by the run.
  const MapToolConfig c = parseMapToolConfig(
      "camera: {preset: tum, fx: 530.5, fy: 528.25, cx: 318.0, cy: 242.5, d_max: 4.5, distortion: [0.1, -0.02, 0, 0, 0]}\n"
      "depth_scale: 1000\ninvalid_raw: [0, 65535]\nframe_step: 3\n",
      "m.yaml");
  EXPECT_EQ(c.camera.fx_px, 530.5);
  EXPECT_EQ(c.camera.fy_px, 528.25);
  EXPECT_EQ(c.camera.d_max_m, 4.5);
  EXPECT_EQ(c.camera.distortion.k2, -0.02);
  EXPECT_EQ(c.decoding.invalid_raw, (std::vector<std::uint16_t>{0, 65535}));
  EXPECT_EQ(c.frame_step, 3);
  // A run with no usable frame, or no sequence, stops with the reason.
  MapToolConfig none;
  none.dataset_dir = (fs::path(::testing::TempDir()) / "voxplore_no_such_sequence").string();
  none.progress = false;
  EXPECT_NE(error([&] { runMapTool(none, nullptr); }).find("depth list"), std::string::npos);
}

TEST(MapTool, AnImageOfAnotherSizeIsSkippedBeforeItIsDecoded) {
  const fs::path dir = fs::path(::testing::TempDir()) / "voxplore_png_sizes";
  fs::create_directories(dir);
  const PinholeCamera cam(cameraPreset("tum"));
  cv::Mat small(240, 320, CV_16UC1, cv::Scalar(1000)), rgb(480, 640, CV_8UC3, cv::Scalar(1, 2, 3));
  cv::imwrite((dir / "small.png").string(), small);
  cv::imwrite((dir / "rgb.png").string(), rgb);
  {
    std::ofstream f(dir / "text.png");
    f << "not an image at all";
  }
  DepthImage out;
  std::string why;
  EXPECT_EQ(decodeDepthPng((dir / "small.png").string(), DepthDecoding{}, cam, &out, &why), DecodeStatus::kWrongSize);
  EXPECT_NE(why.find("320 x 240 px, the camera is 640 x 480"), std::string::npos) << why;
  EXPECT_EQ(decodeDepthPng((dir / "rgb.png").string(), DepthDecoding{}, cam, &out, &why), DecodeStatus::kUnreadable);
  EXPECT_NE(why.find("not a 16-bit grey image"), std::string::npos) << why;
  EXPECT_EQ(decodeDepthPng((dir / "text.png").string(), DepthDecoding{}, cam, &out, &why), DecodeStatus::kUnreadable);
  EXPECT_EQ(decodeDepthPng((dir / "none.png").string(), DepthDecoding{}, cam, &out, &why), DecodeStatus::kMissing);
  // A good one decodes with the documented conversion.
  cv::Mat good(480, 640, CV_16UC1, cv::Scalar(12345));
  good.at<std::uint16_t>(7, 9) = 0;
  cv::imwrite((dir / "good.png").string(), good);
  ASSERT_EQ(decodeDepthPng((dir / "good.png").string(), DepthDecoding{5000.0, {0}}, cam, &out, &why), DecodeStatus::kOk);
  EXPECT_EQ(out.at(0, 0), static_cast<float>(12345 / 5000.0));
  EXPECT_TRUE(std::isnan(out.at(9, 7)));
}

TEST(MapTool, TheBoxFromThePosesHoldsEveryFrustumAndAHugeGridIsRefusedBeforeAllocation) {
  const fs::path dir = fs::path(::testing::TempDir()) / "voxplore_tum_autobox";
  const PinholeCamera cam(cameraPreset("tum"));
  const Sequence s = writeTum(dir, cam);
  MapToolConfig c = toolConfig(s, DatasetLayout::kTum, dir / "out");
  c.auto_box = true;
  c.reconstruction = false;
  const MapToolResult r = runMapTool(c, nullptr);
  EXPECT_EQ(r.frames.integrated, static_cast<std::size_t>(kFrames - 2));
  const YAML::Node j = YAML::LoadFile((dir / "out" / "summary.json").string());
  // Every reading of every frame lies in the box: its corners reach 6 m along the widest ray.
  const double reach = 6.0 * std::sqrt(1.0 + std::pow(320.0 / 525.0, 2) + std::pow(240.0 / 525.0, 2));
  for (int a = 0; a < 3; ++a) {
    double lo = 1e9, hi = -1e9;
    for (int k = 0; k < kFrames; ++k)
      if (k != s.no_pose) {
        lo = std::min(lo, s.T_WC[k].translation()[a]);
        hi = std::max(hi, s.T_WC[k].translation()[a]);
      }
    EXPECT_NEAR(j["map_box_min_m"][a].as<double>(), lo - reach, 1e-6);
    EXPECT_NEAR(j["map_box_max_m"][a].as<double>(), hi + reach, 1e-6);
  }
  EXPECT_EQ(j["mesh_vertices"].as<int>(), 0);
  // 6 mm voxels over that box: 16 G voxels, refused with the figure before any allocation.
  c.map.resolution_m = 0.006;
  try {
    runMapTool(c, nullptr);
    ADD_FAILURE() << "a 6 mm grid over a 16 m box was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("voxels"), std::string::npos) << e.what();
  }
}
