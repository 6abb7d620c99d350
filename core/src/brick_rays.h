// Which cubes of a 4³ brick each pixel's ray may cross, as one 64-bit word (internal to the
// renderer): orthographic rays, so that a brick's pixels are decided together instead of each
// cube's pixels one cube at a time.
//
// Bit w of a word is the cube whose coordinates, mirrored on every axis where the view direction
// is negative, are (w & 3, (w >> 2) & 3, w >> 4): ascending bits are the walk's front-to-back
// order of the brick's cubes (k, then j, then i, each along the view), and in the mirrored
// coordinates every component d_a of the direction is ≥ 0.
//
// The ray of pixel (px, py) is q + s·d in the brick's mirrored cube units, cube (i, j, k) the box
// [i − ½, i + ½] × … . It crosses the box where its three slabs' parameter intervals share a
// point, and intervals on a line share a point when every two of them do (Helly's theorem in one
// dimension): so where the ray's shadow on each coordinate plane (a, b) crosses the cube's square
// there. That shadow is a line of direction (d_a, d_b) at offset c = q_a·d_b − q_b·d_a, and it
// crosses the square (m, n) when |c − (m·d_b − n·d_a)| ≤ (d_a + d_b)/2: one scalar decides the
// 16 squares of a plane. So each plane's squares are tabulated once per view against c, in
// buckets, and a pixel's word is the AND of three table entries at its c's, which are linear in
// (px, py). A plane whose shadow is a point (d_a = d_b = 0: a view along the third axis) is left
// out: the other two planes then hold its two slab conditions already.
//
// The squares are widened by kSlack cube units and each bucket holds every square any of its
// offsets crosses: the word is a superset of the cubes whose exact interval (OrthographicPair) is
// non-empty, which the caller still tests.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

namespace pcube {

// The brick's cubes as bits, mirrored (the words above) or not (bit i + 4·(j + 4·k)): the same
// permutation both ways, since mirroring twice is the identity.
inline std::uint64_t MirrorBrickBits(std::uint64_t m, const int flip[3]) {
  if (flip[0]) {  // i → 3 − i: reverse each nibble
    m = ((m & 0x5555555555555555ull) << 1) | ((m >> 1) & 0x5555555555555555ull);
    m = ((m & 0x3333333333333333ull) << 2) | ((m >> 2) & 0x3333333333333333ull);
  }
  if (flip[1]) {  // j → 3 − j: reverse the nibbles of each 16 bits
    m = ((m & 0x0F0F0F0F0F0F0F0Full) << 4) | ((m >> 4) & 0x0F0F0F0F0F0F0F0Full);
    m = ((m & 0x00FF00FF00FF00FFull) << 8) | ((m >> 8) & 0x00FF00FF00FF00FFull);
  }
  if (flip[2]) {  // k → 3 − k: reverse the four 16-bit groups
    m = ((m & 0x0000FFFF0000FFFFull) << 16) | ((m >> 16) & 0x0000FFFF0000FFFFull);
    m = (m << 32) | (m >> 32);
  }
  return m;
}

// A brick's rows along x (bit j + 4·k) that hold a cube of `cubes` (unmirrored bits), and the
// cubes of `rows`: the bit of each row gathered from, or spread to, its nibble.
inline std::uint32_t RowsOfCubes(std::uint64_t cubes) {
  std::uint64_t m = cubes | (cubes >> 1);
  m = (m | (m >> 2)) & 0x1111111111111111ull;
  m = (m | (m >> 3)) & 0x0303030303030303ull;
  m = (m | (m >> 6)) & 0x000F000F000F000Full;
  m = (m | (m >> 12)) & 0x000000FF000000FFull;
  return static_cast<std::uint32_t>((m | (m >> 24)) & 0xFFFFu);
}
inline std::uint64_t CubesOfRows(std::uint32_t rows) {
  std::uint64_t m = rows & 0xFFFFu;
  m = (m | (m << 24)) & 0x000000FF000000FFull;
  m = (m | (m << 12)) & 0x000F000F000F000Full;
  m = (m | (m << 6)) & 0x0303030303030303ull;
  m = (m | (m << 3)) & 0x1111111111111111ull;
  return m * 0xF;
}

// The cubes (i, j, k) of a brick with i < n0, j < n1, k < n2 (unmirrored bits).
inline std::uint64_t BrickBox(int n0, int n1, int n2) {
  std::uint64_t x = 0, y = 0, z = 0;
  for (int i = 0; i < n0; ++i) x |= 0x1111111111111111ull << i;
  for (int j = 0; j < n1; ++j) y |= 0x000F000F000F000Full << (4 * j);
  for (int k = 0; k < n2; ++k) z |= 0xFFFFull << (16 * k);
  return x & y & z;
}

// The view's three tables (per frame).
class BrickRayTables {
 public:
  static constexpr double kSlack = 1e-3;
  static constexpr int kBuckets = 128;

  // du, dv, dir: the view's pixel steps and direction per index axis (View); flip: the axes
  // where dir < 0.
  BrickRayTables(const double du[3], const double dv[3], const double dir[3], const int flip[3]) {
    double d[3], ga[3], gb[3];
    for (int a = 0; a < 3; ++a) {
      const double sign = flip[a] ? -1.0 : 1.0;  // mirrored: q_a → 3 − q_a
      d[a] = std::fabs(dir[a]), ga[a] = sign * du[a], gb[a] = sign * dv[a];
    }
    static constexpr int kPlanes[3][2] = {{0, 1}, {0, 2}, {1, 2}};
    for (const auto& ab : kPlanes) {
      const int a = ab[0], b = ab[1];
      if (d[a] == 0 && d[b] == 0) continue;
      Plane& p = planes_[planes_count_++];
      p.a = a, p.b = b;
      p.da = d[a], p.db = d[b];
      p.ka = ga[a] * d[b] - ga[b] * d[a];
      p.kb = gb[a] * d[b] - gb[b] * d[a];
      const double half = (d[a] + d[b]) * (0.5 + kSlack);
      // Square centres m·d_b − n·d_a, m, n in 0..3.
      p.lo = -3 * d[a] - half;
      const double hi = 3 * d[b] + half;
      const double width = (hi - p.lo) / kBuckets;
      p.inv_width = 1 / width;
      const double margin = 1e-6 * width;  // rounding of a pixel's bucket index
      std::uint64_t squares[4][4];
      for (int m = 0; m < 4; ++m)
        for (int n = 0; n < 4; ++n) squares[m][n] = Squares(a, b, m, n);
      for (int k = 0; k < kBuckets; ++k) {
        const double b0 = p.lo + k * width - margin, b1 = p.lo + (k + 1) * width + margin;
        std::uint64_t word = 0;
        for (int m = 0; m < 4; ++m)
          for (int n = 0; n < 4; ++n) {
            const double centre = m * d[b] - n * d[a];
            if (centre - half <= b1 && centre + half >= b0) word |= squares[m][n];
          }
        p.words[k] = word;
      }
    }
  }

  // One brick's: its first cube (unmirrored (0, 0, 0)) centred at pixel (a0, b0).
  class Brick {
   public:
    Brick(const BrickRayTables& t, double a0, double b0, const int flip[3]) : t_(t) {
      for (int i = 0; i < t.planes_count_; ++i) {
        const Plane& p = t.planes_[i];
        // q_a at pixel (a0, b0) is 0, mirrored 3; c = q_a·d_b − q_b·d_a there, minus the table's low end.
        const double qa = flip[p.a] ? 3.0 : 0.0, qb = flip[p.b] ? 3.0 : 0.0;
        c0_[i] = qa * p.db - qb * p.da - a0 * p.ka - b0 * p.kb - p.lo;
      }
    }
    // The cubes the ray of pixel (px, py) may cross (mirrored bits).
    // Without a branch on the pixel: a bucket index outside the table reads bucket 0 and its
    // word is dropped.
    std::uint64_t Cubes(int px, int py) const {
      std::uint64_t word = ~std::uint64_t{0};
      for (int i = 0; i < t_.planes_count_; ++i) {
        const Plane& p = t_.planes_[i];
        const double c = (c0_[i] + static_cast<double>(px) * p.ka + static_cast<double>(py) * p.kb) * p.inv_width;
        // Outside [0, kBuckets]: no square (k = kBuckets only at the table's top end, its last bucket).
        const bool in_table = (c >= 0) & (c <= kBuckets);
        const int bucket = in_table ? std::min(static_cast<int>(c), kBuckets - 1) : 0;
        word &= p.words[bucket] & (in_table ? ~std::uint64_t{0} : 0);
      }
      return word;
    }

   private:
    const BrickRayTables& t_;
    double c0_[3] = {};
  };

 private:
  // The cubes whose coordinates on axes a and b are m and n (mirrored bits).
  static std::uint64_t Squares(int a, int b, int m, int n) {
    std::uint64_t word = 0;
    for (int w = 0; w < 64; ++w) {
      const int c[3] = {w & 3, (w >> 2) & 3, w >> 4};
      if (c[a] == m && c[b] == n) word |= std::uint64_t{1} << w;
    }
    return word;
  }

  struct Plane {
    int a = 0, b = 0;
    double da = 0, db = 0;         // the mirrored direction's components on a and b
    double ka = 0, kb = 0;         // c's change per pixel along the image's rows and columns
    double lo = 0, inv_width = 1;  // the table's low end and buckets per unit of c
    std::array<std::uint64_t, kBuckets> words{};
  };
  Plane planes_[3];
  int planes_count_ = 0;
};

}  // namespace pcube
