// Min-max pyramid over the cubes' halved Bézier control nets (paper §4.3, with tighter leaf bounds: octree.h).
#include "pcube/internal/octree.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <type_traits>

#include "leaf_block.h"
#include "pcube/kernel.h"

namespace pcube {

namespace {

// Range of the Bézier control nets of every cube of one row (fixed j, k) — the row form of
// ControlNetRange in filter.h, which the tests check it against: the tensor patch of a cube lies
// in the convex hull of its net, so [min, max] of the net bounds the field on the cube, exactly
// at the corners, where the patch meets its net. Quadratic filter: per axis the cube's 1D Bézier
// points are ((P(c-1) + P(c))/2, P(c), (P(c) + P(c+1))/2), indices clamped like the field's,
// halved at the cube's middle into the nets of its two halves (kHalvedNet: 4 points that
// matter per axis, 64 per cube), which bound the patch tighter still. Trilinear: the net is the
// cell's 8 corner voxels.
template <typename S>
void NetRangeOfRow(const S* p, const std::array<std::int64_t, 3>& d, Filter filter, std::int64_t j, std::int64_t k,
                   std::int64_t cubes_x, std::vector<double>* lo, std::vector<double>* hi, std::vector<double>* scratch) {
  const std::int64_t nx = d[0];
  auto row = [&](std::int64_t y, std::int64_t z) {
    y = std::clamp<std::int64_t>(y, 0, d[1] - 1);
    z = std::clamp<std::int64_t>(z, 0, d[2] - 1);
    return p + nx * (y + d[1] * z);
  };
  lo->assign(static_cast<std::size_t>(cubes_x), std::numeric_limits<double>::infinity());
  hi->assign(static_cast<std::size_t>(cubes_x), -std::numeric_limits<double>::infinity());
  if (filter == Filter::kTrilinear) {
    for (std::int64_t dz = 0; dz < 2; ++dz)
      for (std::int64_t dy = 0; dy < 2; ++dy) {
        const S* r = row(j + dy, k + dz);
        for (std::int64_t i = 0; i < cubes_x; ++i)
          for (std::int64_t dx = 0; dx < 2; ++dx) {
            const double v = static_cast<double>(r[i + dx]);
            (*lo)[i] = std::min((*lo)[i], v), (*hi)[i] = std::max((*hi)[i], v);
          }
      }
    return;
  }
  // x: the halved net's points per cube (kHalvedNet, filter.h) of the 9 voxel rows
  // (y, z) ∈ {j-1, j, j+1} × {k-1, k, k+1}; then y and z, each a branch-free loop over the row's
  // cubes (the compiler vectorizes them). 4³ = 64 points per cube. Integer samples (≤ 16 bits)
  // times the dyadic weights need ≤ 22 bits, so float is exact for them (twice the lanes);
  // float32 samples are combined in double.
  using C = std::conditional_t<std::is_same_v<S, float>, double, float>;
  constexpr int q_n = kHalvedNetPoints;
  C w[q_n][3];
  for (int q = 0; q < q_n; ++q)
    for (int t = 0; t < 3; ++t) w[q][t] = static_cast<C>(kHalvedNet[q][t]);
  const std::size_t n = static_cast<std::size_t>(cubes_x);
  static_assert(kHalvedNetPoints == 4, "the z pass below names the four points");
  scratch->resize((((9 + 3 * q_n) * q_n + 5) * n * sizeof(C) + 2 * sizeof(C) + sizeof(double) - 1) / sizeof(double));
  C* xs = reinterpret_cast<C*>(scratch->data());  // x points: [dz][dy][a], 9·q_n rows of n
  C* ys = xs + 9 * q_n * n;                       // y points: [dz][a][b], 3·q_n² rows of n
  for (int dz = 0; dz < 3; ++dz)
    for (int dy = 0; dy < 3; ++dy) {
      const S* r = row(j + dy - 1, k + dz - 1);
      C* x0 = xs + ((dz * 3 + dy) * q_n) * n;
      // The row with its edge samples repeated (the clamped indices), so that the loop below
      // has no branches and vectorizes.
      C* padded = ys + 3 * q_n * q_n * n + 2 * n;
      padded[0] = static_cast<C>(r[0]);
      for (std::size_t i = 0; i < n; ++i) padded[i + 1] = static_cast<C>(r[i]);
      padded[n + 1] = static_cast<C>(r[nx - 1]);
      for (int q = 0; q < q_n; ++q) {
        const C w0 = w[q][0], w1 = w[q][1], w2 = w[q][2];
        C* out = x0 + q * n;
        for (std::size_t i = 0; i < n; ++i) out[i] = w0 * padded[i] + w1 * padded[i + 1] + w2 * padded[i + 2];
      }
    }
  for (int dz = 0; dz < 3; ++dz)
    for (int a = 0; a < q_n; ++a) {
      const C* y0 = xs + ((dz * 3 + 0) * q_n + a) * n;
      const C* y1 = xs + ((dz * 3 + 1) * q_n + a) * n;
      const C* y2 = xs + ((dz * 3 + 2) * q_n + a) * n;
      C* out = ys + ((dz * q_n + a) * q_n) * n;
      for (int q = 0; q < q_n; ++q)
        for (std::size_t i = 0; i < n; ++i) out[q * n + i] = w[q][0] * y0[i] + w[q][1] * y1[i] + w[q][2] * y2[i];
    }
  C* mn = ys + 3 * q_n * q_n * n;  // running range of each cube's points
  C* mx = mn + n;
  for (std::size_t i = 0; i < n; ++i) mn[i] = std::numeric_limits<C>::infinity(), mx[i] = -std::numeric_limits<C>::infinity();
  for (int ab = 0; ab < q_n * q_n; ++ab) {
    const C* z0 = ys + (0 * q_n * q_n + ab) * n;
    const C* z1 = ys + (1 * q_n * q_n + ab) * n;
    const C* z2 = ys + (2 * q_n * q_n + ab) * n;
    for (std::size_t i = 0; i < n; ++i) {
      const C v0 = w[0][0] * z0[i] + w[0][1] * z1[i] + w[0][2] * z2[i];
      const C v1 = w[1][0] * z0[i] + w[1][1] * z1[i] + w[1][2] * z2[i];
      const C v2 = w[2][0] * z0[i] + w[2][1] * z1[i] + w[2][2] * z2[i];
      const C v3 = w[3][0] * z0[i] + w[3][1] * z1[i] + w[3][2] * z2[i];
      mn[i] = std::min(mn[i], std::min(std::min(v0, v1), std::min(v2, v3)));
      mx[i] = std::max(mx[i], std::max(std::max(v0, v1), std::max(v2, v3)));
    }
  }
  double* l = lo->data();
  double* h = hi->data();
  for (std::size_t i = 0; i < n; ++i) l[i] = static_cast<double>(mn[i]), h[i] = static_cast<double>(mx[i]);
}

}  // namespace

// The three code functions first clamp the quotient into the code range, so that the loops that
// correct its rounding run at most a few steps whatever the value: a double code above 2^53 no
// longer changes when decremented, which made an isovalue of 1e300 spin forever. NaN compares
// false everywhere and ends at the first clamp. Inside those clamps floor and ceil are
// truncations (q ≥ 0, resp. > -1, and below 2^16): no library call (baseline x86-64 has no
// rounding instruction), and with integer codes no division, for each of the build's two codes
// a leaf — the build calls these inline, the members below are the same functions.
namespace {
inline std::uint16_t LowCodeOf(double offset, double scale, double v) {
  const double q = scale == 1 ? v - offset : (v - offset) / scale;
  if (!(q >= 0)) return 0;
  if (!(q < 65536)) return 65535;
  double c = static_cast<double>(static_cast<std::int32_t>(q));  // floor
  while (c > 0 && offset + scale * c > v) c -= 1;
  while (c < 65535 && offset + scale * (c + 1) <= v) c += 1;  // q rounded down onto c
  return static_cast<std::uint16_t>(c);
}
inline std::uint16_t HighCodeOf(double offset, double scale, double v) {
  const double q = scale == 1 ? v - offset : (v - offset) / scale;
  if (!(q > -1)) return 0;
  if (!(q <= 65535)) return 65535;
  const double t = static_cast<double>(static_cast<std::int32_t>(q));  // toward zero
  double c = std::max(0.0, t < q ? t + 1 : t);                         // ceil, at least 0
  while (c < 65535 && offset + scale * c < v) c += 1;
  while (c > 0 && offset + scale * (c - 1) >= v) c -= 1;  // q rounded up onto c
  return static_cast<std::uint16_t>(c);
}
}  // namespace

MinMaxOctree::MinMaxOctree(const Volume& volume, Filter filter, int leaf_edge, const Kernels* kernels)
    : filter_(filter), leaf_edge_(leaf_edge) {
  Build(volume, kernels, nullptr);
}

MinMaxOctree::MinMaxOctree(const Volume& volume, Filter filter, int leaf_edge, const Kernels* kernels, const Window& window)
    : filter_(filter), leaf_edge_(leaf_edge) {
  Build(volume, kernels, &window);
}

void MinMaxOctree::Build(const Volume& volume, const Kernels* kernels, const Window* window) {
  const Filter filter = filter_;
  const int leaf_edge = leaf_edge_;
  const auto& d = volume.dims();
  const std::array<std::int64_t, 3> cubes = window != nullptr
                                                ? window->cubes
                                                : std::array<std::int64_t, 3>{CubeCount(filter, d[0]), CubeCount(filter, d[1]),
                                                                              CubeCount(filter, d[2])};
  const std::array<std::int64_t, 3> first = window != nullptr ? window->first : std::array<std::int64_t, 3>{0, 0, 0};
  const VoxelIndex n = volume.voxel_count();
  double vmin = std::numeric_limits<double>::infinity(), vmax = -vmin;
  bool finite = true;
  volume.Visit([&](const auto* p) {
    for (VoxelIndex i = 0; i < n; ++i) {
      const double x = static_cast<double>(p[i]);
      finite &= std::isfinite(x);  // NaN would pass min/max unseen
      vmin = std::min<double>(vmin, x);
      vmax = std::max<double>(vmax, x);
    }
  });
  if (n == 0) vmin = vmax = 0;
  samples_finite_ = finite && std::isfinite(vmin) && std::isfinite(vmax);
  if (window != nullptr && samples_finite_) {
    PCUBE_DCHECK(window->value_min <= vmin && vmax <= window->value_max);
    vmin = window->value_min, vmax = window->value_max;
  }
  if (!samples_finite_) vmin = 0, vmax = 1;  // a code space that keeps the build well defined
  sample_min_ = vmin, sample_max_ = vmax;
  // Code space: exact (scale 1) when the data are integers spanning ≤ 65535, else 65535 steps.
  offset_ = vmin;
  const bool integral = volume.type() != SampleType::kFloat32;
  scale_ = (integral && vmax - vmin <= 65535) ? 1.0 : (vmax > vmin ? (vmax - vmin) / 65535.0 : 1.0);
  // Level dimensions, brick grids and storage (padding slots hold the empty code pair).
  layout_ = Plan(cubes, leaf_edge);
  for (std::int64_t slots : layout_.slots) {
    std::vector<std::uint16_t> storage(static_cast<std::size_t>(2 * slots));
    for (std::size_t i = 0; i < storage.size(); i += 2) storage[i] = 65535, storage[i + 1] = 0;
    levels_.push_back(std::move(storage));
  }
  // The leaves' codes, written straight into their slots: no per-cube storage besides them.
  auto store_slot = [this](std::int64_t slot, double lo, double hi) {
    levels_[0][2 * slot] = LowCodeOf(offset_, scale_, lo);
    levels_[0][2 * slot + 1] = HighCodeOf(offset_, scale_, hi);
  };
  auto store_leaf = [this, &store_slot](std::int64_t x, std::int64_t y, std::int64_t z, double lo, double hi) {
    store_slot(Slot(0, x, y, z), lo, hi);
  };
  // Every block of edge³ cubes from cube 0 (the last ones cut by the grid): its samples and its
  // cubes' net ranges found together (LeafBlock) by the given kernel's BrickNetRanges, else the
  // scalar reference's — in float for integer samples (exact: ≤ 16 bits times dyadic weights),
  // in double for float32 ones; then visit(first cube, block, cubes of the block in the grid).
  auto for_each_block = [&](auto zero, int edge, const auto& visit) {
    using T = decltype(zero);
    std::shared_ptr<const CubeKernel<T>> kernel;
    if (kernels != nullptr) {
      if constexpr (std::is_same_v<T, float>) {
        kernel = kernels->f;
      } else {
        kernel = kernels->d;
      }
    }
    if (!kernel) kernel = MakeScalarKernel<T>();
    LeafBlock<T> block;
    for (std::int64_t bz = 0; bz < cubes[2]; bz += edge)
      for (std::int64_t by = 0; by < cubes[1]; by += edge)
        for (std::int64_t bx = 0; bx < cubes[0]; bx += edge) {
          block.Fill(volume, filter, *kernel, first[0] + bx, first[1] + by, first[2] + bz, edge, 0.0);
          const int in_grid[3] = {static_cast<int>(std::min<std::int64_t>(edge, cubes[0] - bx)),
                                  static_cast<int>(std::min<std::int64_t>(edge, cubes[1] - by)),
                                  static_cast<int>(std::min<std::int64_t>(edge, cubes[2] - bz))};
          visit(bx, by, bz, block, in_grid);
        }
  };
  if (leaf_edge == 1 && integral) {
    // One cube per leaf, integer samples: the cubes' net ranges a block of 8³ at a time, the
    // cubes along x in the kernel's lanes — exactly ControlNetRange's values (float is exact
    // here), so the same codes as the row-by-row pass below.
    // A block is one brick of level 0's storage (kBrickLevels = 3: 8³ leaves in Morton order),
    // so a cube's slot is the block's first slot or'ed with its Morton code inside the block.
    static_assert(LeafBlock<float>::kMaxEdge == 1 << kBrickLevels, "a block is one storage brick");
    for_each_block(0.0f, LeafBlock<float>::kMaxEdge,
                   [&](std::int64_t bx, std::int64_t by, std::int64_t bz, const auto& block, const int* in_grid) {
                     const std::int64_t base = Slot(0, bx, by, bz);
                     for (int k = 0; k < in_grid[2]; ++k)
                       for (int j = 0; j < in_grid[1]; ++j)
                         for (int i = 0; i < in_grid[0]; ++i)
                           store_slot(base | Spread(i) | (Spread(j) << 1) | (Spread(k) << 2), block.lo(i, j, k), block.hi(i, j, k));
                   });
  } else if (leaf_edge == 1) {
    // One cube per leaf: the range of its control net, one row of cubes at a time.
    std::vector<double> row_lo, row_hi, scratch;
    volume.Visit([&](const auto* p) {
      for (std::int64_t k = 0; k < cubes[2]; ++k)
        for (std::int64_t j = 0; j < cubes[1]; ++j) {
          NetRangeOfRow(p, d, filter, first[1] + j, first[2] + k, first[0] + cubes[0], &row_lo, &row_hi, &scratch);
          for (std::int64_t i = 0; i < cubes[0]; ++i) store_leaf(i, j, k, row_lo[first[0] + i], row_hi[first[0] + i]);
        }
    });
  } else {
    // A brick of cubes per leaf: the range of its cubes' control nets.
    auto bricks = [&](auto zero) {
      using T = decltype(zero);
      for_each_block(zero, leaf_edge, [&](std::int64_t bx, std::int64_t by, std::int64_t bz, const auto& block, const int* in_grid) {
        T mn = std::numeric_limits<T>::infinity(), mx = -mn;
        for (int k = 0; k < in_grid[2]; ++k)
          for (int j = 0; j < in_grid[1]; ++j)
            for (int i = 0; i < in_grid[0]; ++i) mn = std::min(mn, block.lo(i, j, k)), mx = std::max(mx, block.hi(i, j, k));
        store_leaf(bx / leaf_edge, by / leaf_edge, bz / leaf_edge, static_cast<double>(mn), static_cast<double>(mx));
      });
    };
    if (integral) {
      bricks(0.0f);
    } else {
      bricks(0.0);
    }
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
  // Integer samples spanning ≤ 255 have codes 0..255 (value − minimum): kept as bytes, the empty
  // bound of padding slots (65535, 0) becoming (255, 0).
  if (scale_ == 1 && sample_max_ - sample_min_ <= 255) {
    for (const auto& wide : levels_) {
      std::vector<std::uint8_t> narrow(wide.size());
      for (std::size_t i = 0; i < wide.size(); ++i) narrow[i] = static_cast<std::uint8_t>(std::min<std::uint16_t>(wide[i], 255));
      byte_levels_.push_back(std::move(narrow));
    }
    levels_.clear();
    levels_.shrink_to_fit();
  }
}

MinMaxOctree::Layout MinMaxOctree::Plan(const std::array<std::int64_t, 3>& cubes, int leaf_edge) {
  Layout l;
  l.dims.push_back(
      {(cubes[0] + leaf_edge - 1) / leaf_edge, (cubes[1] + leaf_edge - 1) / leaf_edge, (cubes[2] + leaf_edge - 1) / leaf_edge});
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

std::uint16_t MinMaxOctree::LowCode(double v) const { return LowCodeOf(offset_, scale_, v); }
std::uint16_t MinMaxOctree::HighCode(double v) const { return HighCodeOf(offset_, scale_, v); }

std::uint32_t MinMaxOctree::IsoCode(double iso) const {
  if (!(iso > offset_)) return 0;
  const double q = (iso - offset_) / scale_;
  if (!(q <= 65536)) return 65536;  // above every code (NaN too)
  double c = std::ceil(q);
  while (c > 0 && offset_ + scale_ * (c - 1) >= iso) c -= 1;
  while (c <= 65535 && offset_ + scale_ * c < iso) c += 1;
  return static_cast<std::uint32_t>(c);
}

std::size_t MinMaxOctree::bytes() const {
  std::size_t b = sizeof(*this) +
                  layout_.dims.size() * (sizeof(layout_.dims[0]) + sizeof(layout_.bricks[0]) + sizeof(layout_.slots[0]));
  for (const auto& l : levels_) b += l.size() * sizeof(std::uint16_t);
  for (const auto& l : byte_levels_) b += l.size();
  return b;
}

}  // namespace pcube
