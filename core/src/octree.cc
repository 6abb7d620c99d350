// Min-max pyramid over the cubes' supports (paper §4.3).
#include "pcube/octree.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace pcube {

MinMaxOctree::MinMaxOctree(const Volume& volume, Filter filter, int leaf_edge) : filter_(filter), leaf_edge_(leaf_edge) {
  const auto& d = volume.dims();
  const std::array<std::int64_t, 3> cubes{CubeCount(filter, d[0]), CubeCount(filter, d[1]), CubeCount(filter, d[2])};
  // Leaves: bricks of leaf_edge³ cubes (the last ones cut by the grid's edge).
  const std::array<std::int64_t, 3> leaves{(cubes[0] + leaf_edge - 1) / leaf_edge, (cubes[1] + leaf_edge - 1) / leaf_edge,
                                           (cubes[2] + leaf_edge - 1) / leaf_edge};
  const VoxelIndex n = volume.voxel_count();
  // Per-voxel values as double once; min/max over the support by three separable 1D passes
  // (each cube's support is voxels SupportStart..+width-1 per axis, clamped).
  std::vector<float> lo(static_cast<std::size_t>(n)), hi(static_cast<std::size_t>(n));
  volume.Visit([&](const auto* p) {
    for (VoxelIndex i = 0; i < n; ++i) lo[i] = hi[i] = static_cast<float>(p[i]);
  });
  double vmin = std::numeric_limits<double>::infinity(), vmax = -vmin;
  for (VoxelIndex i = 0; i < n; ++i) {
    vmin = std::min<double>(vmin, lo[i]);
    vmax = std::max<double>(vmax, hi[i]);
  }
  if (n == 0) vmin = vmax = 0;
  // Code space: exact (scale 1) when the data are integers spanning ≤ 65535, else 65535 steps.
  offset_ = vmin;
  const bool integral = volume.type() != SampleType::kFloat32;
  scale_ = (integral && vmax - vmin <= 65535) ? 1.0 : (vmax > vmin ? (vmax - vmin) / 65535.0 : 1.0);

  // Work array over leaves; for each axis in turn take min/max over the window of voxels that
  // the supports of the leaf's cubes cover: leaf_edge - 1 + the support width.
  std::array<std::int64_t, 3> cur = d;
  const int width = SupportWidth(filter) + leaf_edge - 1;
  for (int axis = 0; axis < 3; ++axis) {
    std::array<std::int64_t, 3> next = cur;
    next[axis] = leaves[axis];
    std::vector<float> nlo(static_cast<std::size_t>(next[0] * next[1] * next[2]));
    std::vector<float> nhi(nlo.size());
    for (std::int64_t z = 0; z < next[2]; ++z)
      for (std::int64_t y = 0; y < next[1]; ++y)
        for (std::int64_t x = 0; x < next[0]; ++x) {
          std::int64_t c[3] = {x, y, z};
          float mn = std::numeric_limits<float>::infinity(), mx = -mn;
          for (int w = 0; w < width; ++w) {
            std::int64_t s[3] = {x, y, z};
            s[axis] = std::clamp<std::int64_t>(SupportStart(filter, c[axis] * leaf_edge) + w, 0, cur[axis] - 1);
            const std::int64_t src = s[0] + cur[0] * (s[1] + cur[1] * s[2]);
            mn = std::min(mn, lo[src]);
            mx = std::max(mx, hi[src]);
          }
          const std::int64_t dst = x + next[0] * (y + next[1] * z);
          nlo[dst] = mn;
          nhi[dst] = mx;
        }
    lo.swap(nlo);
    hi.swap(nhi);
    cur = next;
  }
  // Level 0 codes, rounded outward so that decoded bounds always enclose the true ones.
  auto code_lo = [&](double v) {
    double c = std::floor((v - offset_) / scale_);
    while (c > 0 && offset_ + scale_ * c > v) c -= 1;
    return static_cast<std::uint16_t>(std::clamp(c, 0.0, 65535.0));
  };
  auto code_hi = [&](double v) {
    double c = std::ceil((v - offset_) / scale_);
    while (c < 65535 && offset_ + scale_ * c < v) c += 1;
    return static_cast<std::uint16_t>(std::clamp(c, 0.0, 65535.0));
  };
  // Level dimensions, brick grids and storage (padding slots hold the empty code pair).
  layout_ = Plan(cubes, leaf_edge);
  for (std::int64_t slots : layout_.slots) {
    std::vector<std::uint16_t> storage(static_cast<std::size_t>(2 * slots));
    for (std::size_t i = 0; i < storage.size(); i += 2) storage[i] = 65535, storage[i + 1] = 0;
    levels_.push_back(std::move(storage));
  }
  for (std::int64_t z = 0; z < leaves[2]; ++z)
    for (std::int64_t y = 0; y < leaves[1]; ++y)
      for (std::int64_t x = 0; x < leaves[0]; ++x) {
        const std::size_t i = static_cast<std::size_t>(x + leaves[0] * (y + leaves[1] * z));
        const std::int64_t slot = Slot(0, x, y, z);
        levels_[0][2 * slot] = code_lo(lo[i]);
        levels_[0][2 * slot + 1] = code_hi(hi[i]);
      }
  // Coarser levels: each node bounds its up to 8 children.
  for (std::size_t level = 1; level < layout_.dims.size(); ++level) {
    const auto& c = layout_.dims[level - 1];
    const auto& p = layout_.dims[level];
    for (std::int64_t z = 0; z < p[2]; ++z)
      for (std::int64_t y = 0; y < p[1]; ++y)
        for (std::int64_t x = 0; x < p[0]; ++x) {
          std::uint16_t mn = 65535, mx = 0;
          for (std::int64_t dz = 0; dz < 2; ++dz)
            for (std::int64_t dy = 0; dy < 2; ++dy)
              for (std::int64_t dx = 0; dx < 2; ++dx) {
                const std::int64_t cx = 2 * x + dx, cy = 2 * y + dy, cz = 2 * z + dz;
                if (cx >= c[0] || cy >= c[1] || cz >= c[2]) continue;
                const std::int64_t i = Slot(static_cast<int>(level) - 1, cx, cy, cz);
                mn = std::min(mn, levels_[level - 1][2 * i]);
                mx = std::max(mx, levels_[level - 1][2 * i + 1]);
              }
          const std::int64_t i = Slot(static_cast<int>(level), x, y, z);
          levels_[level][2 * i] = mn;
          levels_[level][2 * i + 1] = mx;
        }
  }
}

MinMaxOctree::Layout MinMaxOctree::Plan(const std::array<std::int64_t, 3>& cubes, int leaf_edge) {
  Layout l;
  l.dims.push_back({(cubes[0] + leaf_edge - 1) / leaf_edge, (cubes[1] + leaf_edge - 1) / leaf_edge,
                    (cubes[2] + leaf_edge - 1) / leaf_edge});
  while (l.dims.back()[0] > 1 || l.dims.back()[1] > 1 || l.dims.back()[2] > 1) {
    const auto c = l.dims.back();
    l.dims.push_back({(c[0] + 1) / 2, (c[1] + 1) / 2, (c[2] + 1) / 2});
  }
  for (std::size_t level = 0; level < l.dims.size(); ++level) {
    const int b = static_cast<int>(level) < kBrickLevels ? kBrickLevels - static_cast<int>(level) : 0;
    const std::int64_t edge = std::int64_t{1} << b;
    std::array<std::int64_t, 3> g{};
    for (int a = 0; a < 3; ++a) g[a] = (l.dims[level][a] + edge - 1) / edge;
    l.bricks.push_back(g);
    l.slots.push_back(g[0] * g[1] * g[2] * edge * edge * edge);
  }
  return l;
}

std::uint32_t MinMaxOctree::IsoCode(double iso) const {
  if (!(iso > offset_)) return 0;
  double c = std::ceil((iso - offset_) / scale_);
  while (c > 0 && offset_ + scale_ * (c - 1) >= iso) c -= 1;
  while (c <= 65535 && offset_ + scale_ * c < iso) c += 1;
  return static_cast<std::uint32_t>(std::min(c, 65536.0));  // 65536: above every code
}

std::size_t MinMaxOctree::bytes() const {
  std::size_t b = sizeof(*this) + layout_.dims.size() * (sizeof(layout_.dims[0]) + sizeof(layout_.bricks[0]) + sizeof(layout_.slots[0]));
  for (const auto& l : levels_) b += l.size() * sizeof(std::uint16_t);
  return b;
}

}  // namespace pcube
