// The reconstruction filters and their monomial form (paper §2–§3).
//
// Every "cube" is a unit cube of index space with local coordinates u = (x, y, z) - centre in
// [-1/2, 1/2]³. The field inside is a tensor polynomial h(u) = Σ_{i,j,k≤2} S_ijk x^i y^j z^k
// (eq. 1b). The paper writes it with t = u + 1/2 in [0, 1]; centring keeps the coefficients
// symmetric and smaller, and the two forms differ only by that shift.
//
// Quadratic (the paper's filter, §2): cube of voxel c spans [c - 1/2, c + 1/2], support is the
//   3×3×3 voxels c-1..c+1 (clamped to the grid). In 1D
//     f(u) = ½(½-u)² P(c-1) + (¾-u²) P(c) + ½(½+u)² P(c+1),
//   i.e. f(t) = ((P0+P2)/2 - P1) t² + (P1 - P0) t + (P0+P1)/2 with t = u + ½ (paper, §2).
// Trilinear (the paper's ray-casting comparison): cell c spans [c, c+1], support is the 2×2×2
//   voxels c..c+1, f(u) = (½-u) P(c) + (½+u) P(c+1); the x², y², z² terms vanish.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

#include "pcube/status.h"
#include "pcube/volume.h"

namespace pcube {

enum class Filter { kQuadratic, kTrilinear };
std::string_view FilterName(Filter f);              // "quadratic", "trilinear"
Result<Filter> ParseFilter(std::string_view name);  // refuses other names, listing the choices

inline constexpr int kSupport = 27;  // 3×3×3 slots, x fastest: slot a + 3b + 9c
inline constexpr int kRayDegree = 6;
inline constexpr int kRayCoefficients = kRayDegree + 1;

// Offset of cube c's centre from voxel c, per axis: 0 (quadratic) or ½ (trilinear).
inline double CubeCentreOffset(Filter f) { return f == Filter::kQuadratic ? 0.0 : 0.5; }
// Number of cubes along an axis of n voxels: n (quadratic) or max(n-1, 0) (trilinear).
inline std::int64_t CubeCount(Filter f, std::int64_t n) { return f == Filter::kQuadratic ? n : (n > 1 ? n - 1 : 0); }
// First voxel of cube c's support along an axis: c-1 (quadratic) or c (trilinear).
inline std::int64_t SupportStart(Filter f, std::int64_t c) { return f == Filter::kQuadratic ? c - 1 : c; }
inline int SupportWidth(Filter f) { return f == Filter::kQuadratic ? 3 : 2; }
// The field's domain per axis in index coordinates: [-½, n-½] (quadratic), [0, n-1] (trilinear).
inline double DomainLow(Filter f) { return f == Filter::kQuadratic ? -0.5 : 0.0; }
inline double DomainHigh(Filter f, std::int64_t n) {
  return f == Filter::kQuadratic ? static_cast<double>(n) - 0.5 : static_cast<double>(n - 1);
}

// 1D weights of the support samples at local coordinate u (for tests and direct evaluation).
std::array<double, 3> FilterWeights(Filter f, double u);

// Gathers cube (ci,cj,ck)'s support minus iso into out[27] (slot a+3b+9c; unused slots of the
// trilinear filter are 0). Forming P - iso first keeps C_0 small near the surface (docs/numerics.md, "support").
template <typename T>
void GatherSupport(const Volume& v, Filter f, std::int64_t ci, std::int64_t cj, std::int64_t ck, double iso, T* out);

// Range of a cube's Bézier control net from its gathered support (slot a + 3b + 9c): the field
// on the cube lies in [lo, hi] (a tensor Bézier patch lies in its net's hull; see octree.h).
// Quadratic: per axis the net points are ((P0 + P1)/2, P1, (P1 + P2)/2), subdivided once at the
// cube's middle (de Casteljau): the nets of the cube's eight half-size sub-cubes, whose range is
// tighter than the 27-point net's (the hull's excess over the patch shrinks 4× per halving) and
// just as conservative. Trilinear: the 8 corners.
template <typename T>
void ControlNetRange(Filter f, const T* support, T* lo, T* hi);

// The halved net along one axis as weights of the support samples (P0, P1, P2): the left half's
// points (P0+P1)/2, (P0+3P1)/4, (P0+6P1+P2)/8 and the right half's (P0+6P1+P2)/8, (3P1+P2)/4,
// (P1+P2)/2. The shared middle point (the patch at the cube's middle) is the average of its two
// neighbours, in every axis of the tensor product, so it never widens the range: the four
// points here are all the range needs (4³ = 64 per cube). Dyadic: exact in binary floating point.
inline constexpr int kHalvedNetPoints = 4;
inline constexpr double kHalvedNet[kHalvedNetPoints][3] = {{0.5, 0.5, 0}, {0.25, 0.75, 0}, {0, 0.75, 0.25}, {0, 0.5, 0.5}};

// Reference evaluation of the field straight from the samples (eq. 1a, three 1D passes), at an
// index-space point inside the domain. The oracle for the monomial and ray-polynomial paths.
double EvaluateFieldDirect(const Volume& v, Filter f, double x, double y, double z);
// Cube containing index-space point p along one axis (clamped to the grid's cubes).
std::int64_t CubeOf(Filter f, double p, std::int64_t n);

// Central-difference gradient of the samples at voxel (i,j,k), clamped at the edges (index units).
std::array<double, 3> CentralDifference(const Volume& v, std::int64_t i, std::int64_t j, std::int64_t k);
// The central-difference gradients at the 8 corners of the trilinear cell whose first corner is
// voxel (i,j,k) (a cell of the grid: i+1, j+1, k+1 inside it), corner a + 2b + 4c at
// (i+a, j+b, k+c): exactly CentralDifference at each corner, from one gather of the 4³ clamped
// samples around the cell. The trilinear filter's normals need all eight at every hit.
void CornerGradients(const Volume& v, std::int64_t i, std::int64_t j, std::int64_t k, std::array<double, 3> out[8]);

}  // namespace pcube
