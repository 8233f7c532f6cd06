// Reconstruction metrics of FLYBO (thesis §3.5, eq. 3.5–3.11): point clouds downsampled on a
// τ grid, recall and precision at a distance ε, F-score, and the RMSE of reconstructed points
// to the scene mesh.
#pragma once

#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "voxplore/recon/triangle_mesh.hpp"

namespace voxplore::sim {

/// The mean of the points in each cell of a grid of edge `cell_m` anchored at the origin
/// (DESIGN §6: τ = 2 cm), in the order of their cells' first points. Throws InvalidArgument
/// for a non-positive cell; non-finite points are dropped.
std::vector<Vec3> downsampleMean(const std::vector<Vec3>& points, double cell_m);

/// Points bucketed on a grid of edge `radius_m` (sorted by cell, one range per cell): "is there
/// a point closer than r?" and "which points are closer than r?" visit the 27 cells around the
/// query. Built once for a large cloud (the ground truth), queried with the small one.
class PointIndex {
 public:
  /// Throws InvalidArgument for a non-positive radius. Non-finite points are dropped.
  PointIndex(const std::vector<Vec3>& points, double radius_m);
  /// True if some indexed point q has |p − q| < radius (strict, as δ(r, g) < ε in eq. 3.5).
  bool anyWithin(const Vec3& p) const;
  /// Sets marks[i] = 1 for every indexed point i closer than the radius to p; returns how many
  /// were newly marked. `marks` has size() entries (the index's own order, not the input's).
  std::size_t markWithin(const Vec3& p, std::vector<std::uint8_t>* marks) const;
  std::size_t size() const { return points_.size(); }
  double radius() const { return radius_; }

 private:
  std::uint64_t key(const Vec3& p) const;
  /// Calls fn(i) for each indexed point i closer than the radius to p, until fn returns false.
  template <typename F>
  void forEachNear(const Vec3& p, F&& fn) const;
  double radius_;
  std::vector<Vec3f> points_;  ///< sorted by cell; single precision (µm at 100 m) halves a 20 M-point cloud
  std::unordered_map<std::uint64_t, std::pair<std::uint32_t, std::uint32_t>> cells_;  ///< begin, end
};

/// Recall R(M, G, ε) with G indexed at ε (eq. 3.5–3.6): the fraction of ground-truth points
/// with a reconstructed point closer than ε. Cost ∝ |M|, whatever |G|.
double recallOf(const PointIndex& ground_truth, const std::vector<Vec3>& reconstruction);
/// Precision P(M, G, ε) (eq. 3.7–3.8): the fraction of reconstructed points with a
/// ground-truth point closer than ε. 0 for an empty reconstruction.
double precisionOf(const PointIndex& ground_truth, const std::vector<Vec3>& reconstruction);

/// Fraction of `reference` points that have a `query` point closer than ε: with reference =
/// ground truth G and query = reconstruction M this is the recall R(M, G, ε) (eq. 3.5–3.6);
/// swapped, it is the precision P (eq. 3.7–3.8). 0 for an empty reference.
double fractionMatched(const std::vector<Vec3>& reference, const std::vector<Vec3>& query, double eps_m);

/// Eq. 3.9; 0 when P + R = 0.
double fScore(double precision, double recall);

/// Root mean square of the distance e(r, S) of every point to the nearest triangle of the mesh
/// (eq. 3.10–3.11; the thesis prints the root of the mean distance, a typo for the RMSE its
/// numbers are). Exact point–triangle distances. 0 for no points; Error for an empty mesh.
double rmseToMesh(const std::vector<Vec3>& points, const TriangleMesh& mesh);

struct ReconstructionScore {
  double precision = 0.0;
  double recall = 0.0;
  double fscore = 0.0;
  double rmse_m = 0.0;
  std::size_t reconstructed_points = 0;  ///< after downsampling
  std::size_t ground_truth_points = 0;   ///< after downsampling
};

/// Both clouds downsampled on a τ grid, then P, R and F at ε = 2τ and the RMSE of the
/// downsampled reconstruction to the mesh (DESIGN §6, thesis §3.5: τ = 2 cm).
ReconstructionScore scoreReconstruction(const std::vector<Vec3>& reconstruction, const std::vector<Vec3>& ground_truth,
                                        const TriangleMesh& mesh, double tau_m = 0.02);
/// Same, with the ground truth already downsampled on the τ grid and indexed at ε = 2τ.
ReconstructionScore scoreReconstruction(const std::vector<Vec3>& reconstruction, const PointIndex& ground_truth,
                                        const TriangleMesh& mesh, double tau_m = 0.02);

}  // namespace voxplore::sim
