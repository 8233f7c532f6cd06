#include "rgbd_dataset.hpp"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "voxplore/core/error.hpp"

namespace voxplore::maptool {
namespace fs = std::filesystem;

namespace {

// Text files of a sequence are small (a trajectory of an hour at 100 Hz is 30 MB).
constexpr std::uintmax_t kMaxListBytes = 256ull << 20;

std::string readText(const fs::path& p, const char* what) {
  std::error_code ec;
  const std::uintmax_t size = fs::file_size(p, ec);
  if (ec) throw Error(std::string("cannot read the ") + what + " '" + p.string() + "': " + ec.message());
  if (size > kMaxListBytes)
    throw FormatError(std::string("the ") + what + " '" + p.string() + "' is " + std::to_string(size) +
                      " bytes; at most " + std::to_string(kMaxListBytes) + " are read");
  std::ifstream f(p, std::ios::binary);
  if (!f) throw Error(std::string("cannot open the ") + what + " '" + p.string() + "'");
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

// The whitespace-separated fields of a line ('#' starts a comment).
std::vector<std::string> fieldsOf(const std::string& line) {
  std::vector<std::string> f;
  std::istringstream is(line.substr(0, line.find('#')));
  std::string w;
  while (is >> w) f.push_back(w);
  return f;
}

bool parseNumber(const std::string& s, double* v) {
  errno = 0;
  char* end = nullptr;
  *v = std::strtod(s.c_str(), &end);
  return end != s.c_str() && *end == '\0' && errno != ERANGE && std::isfinite(*v);
}

[[noreturn]] void badLine(const std::string& name, std::size_t line, const std::string& what) {
  throw FormatError(name + ", line " + std::to_string(line) + ": " + what);
}

std::uint32_t bigEndian32(const unsigned char* b) {
  return (std::uint32_t{b[0]} << 24) | (std::uint32_t{b[1]} << 16) | (std::uint32_t{b[2]} << 8) | b[3];
}

}  // namespace

const char* layoutName(DatasetLayout layout) { return layout == DatasetLayout::kTum ? "tum" : "7scenes"; }

std::vector<StampedPose> parseTumTrajectory(const std::string& text, const std::string& name,
                                            std::vector<std::string>* skipped) {
  std::vector<StampedPose> out;
  std::istringstream is(text);
  std::string line;
  std::size_t n = 0;
  while (std::getline(is, line)) {
    ++n;
    const std::vector<std::string> f = fieldsOf(line);
    if (f.empty()) continue;
    try {
      if (f.size() != 8)
        badLine(name, n, "expected 8 fields (timestamp tx ty tz qx qy qz qw), found " + std::to_string(f.size()));
      double v[8];
      for (int i = 0; i < 8; ++i)
        if (!parseNumber(f[i], &v[i]))
          badLine(name, n, "field " + std::to_string(i + 1) + " '" + f[i] + "' is not a finite number");
      StampedPose s;
      s.t_s = v[0];
      s.p_W = Vec3(v[1], v[2], v[3]);
      const Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);  // the file writes qx qy qz qw
      if (!(q.norm() > 0.5 && q.norm() < 1.5))
        badLine(name, n, "the quaternion's norm is " + std::to_string(q.norm()) + ", not about 1");
      s.q_WC = q.normalized();
      if (!out.empty() && !(s.t_s > out.back().t_s))
        badLine(name, n, "timestamp " + f[0] + " does not follow the previous one");
      out.push_back(s);
    } catch (const FormatError& e) {
      if (skipped == nullptr) throw;
      if (skipped->size() < 1000) skipped->push_back(e.what());  // a bound on what is kept
      else if (skipped->size() == 1000) skipped->push_back("... and more");
    }
  }
  return out;
}

bool poseAt(const std::vector<StampedPose>& tr, double t, const TumAssociation& a, Transform* T_WC, std::string* why) {
  if (tr.empty()) {
    *why = "the trajectory is empty";
    return false;
  }
  const auto it = std::lower_bound(tr.begin(), tr.end(), t, [](const StampedPose& s, double x) { return s.t_s < x; });
  const auto toPose = [](const Vec3& p, const Eigen::Quaterniond& q) {
    Transform T = Transform::Identity();
    T.linear() = q.toRotationMatrix();
    T.translation() = p;
    return T;
  };
  // The nearest sample, when close enough.
  const StampedPose* nearest = nullptr;
  if (it != tr.end()) nearest = &*it;
  if (it != tr.begin() && (nearest == nullptr || t - std::prev(it)->t_s < nearest->t_s - t)) nearest = &*std::prev(it);
  if (it != tr.end() && it != tr.begin()) {
    const StampedPose &s0 = *std::prev(it), &s1 = *it;
    if (s1.t_s - s0.t_s <= a.max_gap_s) {
      const double w = (t - s0.t_s) / (s1.t_s - s0.t_s);
      if (w == 0.0 || w == 1.0) {
        *T_WC = toPose(w == 0.0 ? s0.p_W : s1.p_W, w == 0.0 ? s0.q_WC : s1.q_WC);
      } else {
        *T_WC = toPose(s0.p_W + w * (s1.p_W - s0.p_W), s0.q_WC.slerp(w, s1.q_WC));
      }
      return true;
    }
  }
  if (std::abs(nearest->t_s - t) <= a.max_dt_s) {
    *T_WC = toPose(nearest->p_W, nearest->q_WC);
    return true;
  }
  std::ostringstream os;
  os.precision(6);
  os << std::fixed << "no trajectory sample within " << a.max_dt_s << " s (nearest " << std::abs(nearest->t_s - t)
     << " s away) and no two around it within " << a.max_gap_s << " s";
  *why = os.str();
  return false;
}

Transform parseSevenScenesPose(const std::string& text, const std::string& name) {
  std::istringstream is(text);
  std::vector<double> v;
  std::string w;
  while (is >> w) {
    double x;
    if (!parseNumber(w, &x)) throw FormatError(name + ": '" + w + "' is not a finite number");
    if (v.size() == 16) throw FormatError(name + ": more than the 16 numbers of a 4 x 4 matrix");
    v.push_back(x);
  }
  if (v.size() != 16) throw FormatError(name + ": " + std::to_string(v.size()) + " numbers, a 4 x 4 matrix has 16");
  Transform T;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) T.matrix()(r, c) = v[4 * r + c];
  return T;
}

std::vector<DatasetFrame> listTumFrames(const std::string& dir, const TumAssociation& assoc,
                                        std::vector<std::string>* skipped_lines) {
  const fs::path root(dir);
  const std::string depth_list = readText(root / "depth.txt", "TUM depth list");
  std::vector<std::string> skipped;
  const std::vector<StampedPose> traj = parseTumTrajectory(readText(root / "groundtruth.txt", "TUM trajectory"),
                                                           (root / "groundtruth.txt").string(), &skipped);
  if (skipped_lines) *skipped_lines = skipped;
  std::vector<DatasetFrame> frames;
  std::istringstream is(depth_list);
  std::string line;
  std::size_t n = 0;
  while (std::getline(is, line)) {
    ++n;
    const std::vector<std::string> f = fieldsOf(line);
    if (f.empty()) continue;
    DatasetFrame fr;
    fr.id = f[0];
    if (f.size() != 2 || !parseNumber(f[0], &fr.stamp_s)) {
      // A damaged line is one frame lost, not the sequence.
      fr.id = "line " + std::to_string(n);
      fr.no_pose_reason = "depth.txt line " + std::to_string(n) + " is not 'timestamp filename'";
      frames.push_back(fr);
      continue;
    }
    fr.depth_path = (root / f[1]).string();
    fr.has_pose = poseAt(traj, fr.stamp_s, assoc, &fr.T_WC, &fr.no_pose_reason);
    frames.push_back(fr);
  }
  return frames;
}

std::vector<DatasetFrame> listSevenScenesFrames(const std::string& dir) {
  const fs::path root(dir);
  std::error_code ec;
  if (!fs::is_directory(root, ec)) throw Error("the 7-Scenes sequence folder '" + dir + "' does not exist");
  // frame number -> (depth image, pose file)
  std::map<long, std::pair<std::string, std::string>> found;
  for (fs::directory_iterator it(root, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.rfind("frame-", 0) != 0) continue;
    const std::size_t dot = name.find('.');
    if (dot == std::string::npos || dot <= 6) continue;
    const std::string digits = name.substr(6, dot - 6), suffix = name.substr(dot);
    if (digits.size() > 9 || !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }))
      continue;
    const long k = std::stol(digits);
    if (suffix == ".depth.png") found[k].first = it->path().string();
    else if (suffix == ".pose.txt") found[k].second = it->path().string();
  }
  if (ec) throw Error("cannot list the 7-Scenes sequence folder '" + dir + "': " + ec.message());
  if (found.empty()) throw Error("the folder '" + dir + "' holds no frame-NNNNNN.depth.png nor frame-NNNNNN.pose.txt");
  std::vector<DatasetFrame> frames;
  for (const auto& [k, files] : found) {
    DatasetFrame fr;
    char id[32];
    std::snprintf(id, sizeof id, "frame-%06ld", k);
    fr.id = id;
    fr.stamp_s = static_cast<double>(k);
    fr.depth_path = files.first.empty() ? (root / (fr.id + ".depth.png")).string() : files.first;
    if (files.second.empty()) {
      fr.no_pose_reason = "no " + fr.id + ".pose.txt";
    } else {
      try {
        fr.T_WC = parseSevenScenesPose(readText(files.second, "7-Scenes pose"), files.second);
        fr.has_pose = true;
      } catch (const Error& e) {
        fr.no_pose_reason = e.what();
      }
    }
    frames.push_back(fr);
  }
  return frames;
}

DecodeStatus decodeDepthPng(const std::string& path, const DepthDecoding& decoding, const PinholeCamera& camera,
                            DepthImage* out, std::string* why) {
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    *why = "missing: " + path;
    return DecodeStatus::kMissing;
  }
  // PNG signature, then the IHDR chunk: length, "IHDR", width, height, bit depth, colour type.
  unsigned char head[26] = {};
  f.read(reinterpret_cast<char*>(head), sizeof head);
  static const unsigned char kSig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (f.gcount() != static_cast<std::streamsize>(sizeof head) || !std::equal(kSig, kSig + 8, head) ||
      std::string(reinterpret_cast<const char*>(head + 12), 4) != "IHDR") {
    *why = "not a PNG image: " + path;
    return DecodeStatus::kUnreadable;
  }
  const std::uint32_t w = bigEndian32(head + 16), h = bigEndian32(head + 20);
  if (w != static_cast<std::uint32_t>(camera.width()) || h != static_cast<std::uint32_t>(camera.height())) {
    *why = std::to_string(w) + " x " + std::to_string(h) + " px, the camera is " + std::to_string(camera.width()) + " x " +
           std::to_string(camera.height()) + ": " + path;
    return DecodeStatus::kWrongSize;
  }
  if (head[24] != 16 || head[25] != 0) {
    *why = "not a 16-bit grey image (bit depth " + std::to_string(head[24]) + ", colour type " +
           std::to_string(head[25]) + "): " + path;
    return DecodeStatus::kUnreadable;
  }
  f.close();
  cv::Mat raw;
  try {
    raw = cv::imread(path, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    *why = "undecodable PNG (" + std::string(e.what()) + "): " + path;
    return DecodeStatus::kUnreadable;
  }
  if (raw.empty() || raw.type() != CV_16UC1) {
    *why = "undecodable PNG: " + path;
    return DecodeStatus::kUnreadable;
  }
  if (raw.cols != camera.width() || raw.rows != camera.height()) {
    *why = "decoded size differs from its header: " + path;
    return DecodeStatus::kWrongSize;
  }
  if (out->width() != camera.width() || out->height() != camera.height()) *out = DepthImage(camera.width(), camera.height());
  for (int v = 0; v < raw.rows; ++v) {
    const std::uint16_t* src = raw.ptr<std::uint16_t>(v);
    float* dst = out->row(v);
    for (int u = 0; u < raw.cols; ++u) dst[u] = depthOfRaw(src[u], decoding);
  }
  return DecodeStatus::kOk;
}

}  // namespace voxplore::maptool
