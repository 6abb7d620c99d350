// A bricked leaf's samples and its cubes' control-net ranges (leaf_block.h).
#include "leaf_block.h"

#include <algorithm>
#include <type_traits>
#include "pcube/internal/kernel_reference.h"

namespace pcube {

template <typename T>
void LeafBlock<T>::Fill(const Volume& volume, Filter filter, const CubeKernel<T>& kernel, std::int64_t ci, std::int64_t cj,
                        std::int64_t ck, int edge, double iso, const std::uint8_t* rows) {
  filter_ = filter;
  edge_ = edge;
  width_ = edge + SupportWidth(filter) - 1;
  const int w = width_;
  const std::size_t cubes = static_cast<std::size_t>(edge) * edge * edge;
  samples_.resize(static_cast<std::size_t>(w) * w * w);
  scratch_.resize(BrickScratchSize(edge));
  lo_.resize(cubes);
  hi_.resize(cubes);
  const auto& d = volume.dims();
  std::int64_t at[3][kMaxEdge + 2] = {};
  const std::int64_t first[3] = {ci, cj, ck};
  for (int a = 0; a < 3; ++a)
    for (int m = 0; m < w; ++m) at[a][m] = std::clamp<std::int64_t>(SupportStart(filter, first[a]) + m, 0, d[a] - 1);
  // Inside the grid along x (every brick but the first and the last of a row) the row's samples
  // are contiguous: a loop without the clamped indices, which the compiler vectorizes.
  const bool contiguous = at[0][w - 1] - at[0][0] == w - 1;
  const int support = SupportWidth(filter);
  bool wanted[(kMaxEdge + 2) * (kMaxEdge + 2)];  // per sample row (y, z)
  for (int z = 0; z < w; ++z) {
    const std::uint32_t slice_rows = BrickSliceRows(rows, edge, support, z);
    for (int y = 0; y < w; ++y) wanted[y + w * z] = BrickSampleRowWanted(slice_rows, support, y);
  }
  volume.Visit([&](const auto* p) {
    // The block's w² rows lie in as many cache lines, far apart in a volume of any size: asked
    // for all at once, their loads overlap instead of each waiting behind the conversions.
    for (int z = 0; z < w; ++z)
      for (int y = 0; y < w; ++y) {
        if (!wanted[y + w * z]) continue;
        const auto* row = p + d[0] * (at[1][y] + d[1] * at[2][z]);
        __builtin_prefetch(row + at[0][0]);
        __builtin_prefetch(row + at[0][w - 1]);
      }
    // The rows' widths as compile-time counts (every leaf size and filter), so that the
    // contiguous rows' conversions are unrolled and vectorized.
    auto rows_of = [&](auto width) {
      constexpr int W = decltype(width)::value;
      T* out = samples_.data();
      for (int z = 0; z < W; ++z)
        for (int y = 0; y < W; ++y, out += W) {
          if (!wanted[y + W * z]) continue;
          const auto* row = p + d[0] * (at[1][y] + d[1] * at[2][z]);
          if (contiguous) {
            const auto* src = row + at[0][0];
            for (int x = 0; x < W; ++x) out[x] = static_cast<T>(static_cast<double>(src[x]) - iso);
          } else {
            for (int x = 0; x < W; ++x) out[x] = static_cast<T>(static_cast<double>(row[at[0][x]]) - iso);
          }
        }
    };
    switch (w) {
      case 3: rows_of(std::integral_constant<int, 3>()); break;
      case 4: rows_of(std::integral_constant<int, 4>()); break;
      case 5: rows_of(std::integral_constant<int, 5>()); break;
      case 6: rows_of(std::integral_constant<int, 6>()); break;
      case 9: rows_of(std::integral_constant<int, 9>()); break;
      default: rows_of(std::integral_constant<int, kMaxEdge + 2>()); break;
    }
  });
  kernel.BrickNetRanges(filter, edge, samples_.data(), rows, scratch_.data(), lo_.data(), hi_.data());
}

template <typename T>
void LeafBlock<T>::Support(int i, int j, int k, T* out) const {
  const int n = SupportWidth(filter_);
  for (int c = 0; c < 3; ++c)
    for (int b = 0; b < 3; ++b) {
      T* row = out + 3 * b + 9 * c;
      if (b >= n || c >= n) {
        row[0] = row[1] = row[2] = 0;
        continue;
      }
      const T* src = Sample(i, j + b, k + c);
      row[0] = src[0];
      row[1] = src[1];
      row[2] = n == 3 ? src[2] : T(0);
    }
}

template <typename T>
void LeafBlock<T>::Verdicts(std::uint32_t rows, double cull_below, double inside_from, std::uint64_t* not_below,
                            std::uint64_t* above) const {
  std::uint64_t nb = 0, ab = 0;
  for (int r = 0; r < edge_ * edge_; ++r) {
    if (((rows >> r) & 1) == 0) continue;
    for (int c = edge_ * r; c < edge_ * (r + 1); ++c) {
      nb |= static_cast<std::uint64_t>(!NetBelow(c, cull_below)) << c;
      ab |= static_cast<std::uint64_t>(NetAbove(c, inside_from)) << c;
    }
  }
  *not_below = nb, *above = ab;
}

template class LeafBlock<float>;
template class LeafBlock<double>;

}  // namespace pcube
