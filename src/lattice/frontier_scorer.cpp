#include "voxplore/lattice/frontier_scorer.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "voxplore/core/error.hpp"
#include "voxplore/lattice/permutohedral_lattice.hpp"

namespace voxplore {
namespace {
template <typename T>
[[noreturn]] void bad(const char* field, const T& value, const char* allowed) {
  std::ostringstream os;
  os << "frontier_scorer." << field << " = " << value << " is out of range; allowed: " << allowed;
  throw InvalidArgument(os.str());
}
}  // namespace

void FrontierScorerConfig::validate() const {
  if (!lambda_m.allFinite() || (lambda_m.array() <= 0.01).any() || (lambda_m.array() > 100.0).any())
    bad("lambda_m", lambda_m.transpose(), "(0.01, 100] m per axis");
  if (!(reach_lambdas >= 1.0 && reach_lambdas <= 10.0)) bad("reach_lambdas", reach_lambdas, "[1, 10]");
  if (!(sample_cell_m >= 0.0 && sample_cell_m <= 10.0)) bad("sample_cell_m", sample_cell_m, "[0, 10] m (0 = exact)");
}

struct FrontierScorer::Impl {
  PermutohedralLattice<3> lattice{1 << 14};
  std::vector<std::uint8_t> near;  // per map block: within reach of a frontier block
  std::vector<std::uint8_t> tmp;
  std::vector<float> cell_sum;     // per sampling cell of a block: x, y, z sums and count
};

FrontierScorer::FrontierScorer(const FrontierScorerConfig& config) : config_(config), impl_(std::make_unique<Impl>()) {
  config_.validate();
}
FrontierScorer::~FrontierScorer() = default;
FrontierScorer::FrontierScorer(FrontierScorer&&) noexcept = default;
FrontierScorer& FrontierScorer::operator=(FrontierScorer&&) noexcept = default;

std::vector<ScoredFrontier> FrontierScorer::score(const OccupancyMap& map, ScoringStats* stats) {
  const double r = map.resolution();
  const std::vector<std::size_t> frontiers = map.frontierIndices();
  std::vector<ScoredFrontier> out;
  out.reserve(frontiers.size());
  ScoringStats st;
  st.frontiers = frontiers.size();
  auto& lattice = impl_->lattice;
  lattice.clear();
  // Map-relative voxel coordinates → lattice input (metres scaled by Λ⁻¹, thesis §2.5.2).
  const Vec3 to_lattice = Vec3::Constant(r).cwiseQuotient(config_.lambda_m);
  auto splatAt = [&](double x_vox, double y_vox, double z_vox, float w) {
    const float p[3] = {static_cast<float>(x_vox * to_lattice.x()), static_cast<float>(y_vox * to_lattice.y()),
                        static_cast<float>(z_vox * to_lattice.z())};
    lattice.splat(p, w);
    ++st.samples;
  };

  if (config_.source == FrontierScorerConfig::Source::kFrontiers) {
    for (const std::size_t i : frontiers) {
      const Index3 c = map.indexOf(i);
      splatAt(c.x() + 0.5, c.y() + 0.5, c.z() + 0.5, 1.0f);
    }
  } else if (!frontiers.empty()) {
    // Blocks within reach of a block holding frontiers (a separable box dilation of the
    // block grid): unknown space farther away contributes less than e^(-reach²/2).
    const Index3 bd = map.blockDims();
    const int B = OccupancyMap::kBlockEdge;
    const double reach_vox = config_.reach_lambdas * config_.lambda_m.maxCoeff() / r;
    const int R = static_cast<int>(std::ceil(reach_vox / B));
    auto& near = impl_->near;
    auto& tmp = impl_->tmp;
    near.assign(map.numBlocks(), 0);
    for (std::size_t b = 0; b < map.numBlocks(); ++b) near[b] = map.blockFrontierCount(b) > 0;
    const std::size_t stride[3] = {1, static_cast<std::size_t>(bd.x()), static_cast<std::size_t>(bd.x()) * bd.y()};
    for (int a = 0; a < 3; ++a) {
      tmp = near;
      for (std::size_t b = 0; b < near.size(); ++b) {
        if (!tmp[b]) continue;
        const int c = static_cast<int>((b / stride[a]) % bd[a]);
        for (int o = std::max(0, c - R); o <= std::min(bd[a] - 1, c + R); ++o) near[b + (o - c) * stride[a]] = 1;
      }
    }
    // Sampling cells: k³ voxels (k a power of two dividing the block edge), one sample each at
    // the centroid of its unknown voxels, weighted by their count. k = 0 samples every voxel.
    int k = 0;
    if (config_.sample_cell_m > 0.0) {
      k = 1;
      while (k < B && 2 * k * r <= config_.sample_cell_m + 1e-9) k *= 2;
    }
    const int cells = k > 0 ? B / k : 0;
    auto& cs = impl_->cell_sum;
    for (std::size_t b = 0; b < map.numBlocks(); ++b) {
      if (!near[b]) continue;
      const IndexBox box = map.blockBox(b);
      const std::size_t n_vox = box.count();
      const std::size_t known = map.blockKnownCount(b);
      if (known == n_vox) continue;
      st.unknown_voxels += n_vox - known;
      if (k > 0 && known == 0) {
        // Wholly unknown block: every cell is full, its centroid is its centre.
        for (int cz = box.min.z(); cz < box.max.z(); cz += k)
          for (int cy = box.min.y(); cy < box.max.y(); cy += k)
            for (int cx = box.min.x(); cx < box.max.x(); cx += k) {
              const int ex = std::min(k, box.max.x() - cx), ey = std::min(k, box.max.y() - cy),
                        ez = std::min(k, box.max.z() - cz);
              splatAt(cx + 0.5 * ex, cy + 0.5 * ey, cz + 0.5 * ez, static_cast<float>(ex * ey * ez));
            }
        continue;
      }
      if (k > 0) cs.assign(static_cast<std::size_t>(cells) * cells * cells * 4, 0.0f);
      for (int z = box.min.z(); z < box.max.z(); ++z)
        for (int y = box.min.y(); y < box.max.y(); ++y) {
          std::size_t i = map.linearIndex(Index3(box.min.x(), y, z));
          for (int x = box.min.x(); x < box.max.x(); ++x, ++i) {
            if (map.voxel(i).state != VoxelState::kUnknown) continue;
            if (k == 0) {
              splatAt(x + 0.5, y + 0.5, z + 0.5, 1.0f);
              continue;
            }
            const int c = (((z - box.min.z()) / k) * cells + (y - box.min.y()) / k) * cells + (x - box.min.x()) / k;
            float* s = &cs[4 * static_cast<std::size_t>(c)];
            s[0] += static_cast<float>(x - box.min.x()) + 0.5f;
            s[1] += static_cast<float>(y - box.min.y()) + 0.5f;
            s[2] += static_cast<float>(z - box.min.z()) + 0.5f;
            s[3] += 1.0f;
          }
        }
      if (k > 0) {
        for (std::size_t c = 0; c < cs.size() / 4; ++c) {
          const float* s = &cs[4 * c];
          if (s[3] == 0.0f) continue;
          splatAt(box.min.x() + s[0] / s[3], box.min.y() + s[1] / s[3], box.min.z() + s[2] / s[3], s[3]);
        }
      }
    }
  }

  for (const std::size_t i : frontiers) {
    const Index3 c = map.indexOf(i);
    const float p[3] = {static_cast<float>((c.x() + 0.5) * to_lattice.x()), static_cast<float>((c.y() + 0.5) * to_lattice.y()),
                        static_cast<float>((c.z() + 0.5) * to_lattice.z())};
    lattice.addQuery(p);
  }
  lattice.blur();
  for (std::size_t q = 0; q < frontiers.size(); ++q) {
    ScoredFrontier f;
    f.voxel = frontiers[q];
    f.p_W = map.voxelCenter_W(map.indexOf(frontiers[q]));
    f.score = lattice.sliceQuery(q);
    out.push_back(f);
  }
  st.lattice_vertices = lattice.numVertices();
  if (stats) *stats = st;
  return out;
}

}  // namespace voxplore
