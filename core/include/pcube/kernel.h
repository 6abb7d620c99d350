// The one kernel interface every implementation (the scalar reference here, Highway kernels in
// simd/) provides. The renderer talks only to this interface. Every method works on a batch.
//
// Layouts (T = float or double):
//   support, S:  27 values, slot i + 3j + 9k (x fastest), S_ijk the coefficient of x^i y^j z^k
//                in cube-centred local coordinates (filter.h).
//   K:           a quantized ray's table of kKTableSize = 160 values: K_ijkn, the coefficient
//                of t^n in x(t)^i y(t)^j z(t)^k (eq. 6), is zero for n > i+j+k, so the 17 rows
//                of degree i+j+k ≤ 3 keep n = 0..3 (part A: 4 values each, in ijk order, then 3
//                zero rows: 80 values) and the 10 rows of degree ≥ 4 keep n = 0..7 (part B: 8
//                values each, n = 7 zero: 80 values). KRow(ijk) gives a row's place. Whole
//                vectors of 4 or 8 coefficients and no reduction across lanes, in 160 values
//                instead of the 216 of padding every row to 8 (simd/README.md compares the
//                layouts). Tables are 64-byte aligned.
//   C:           7 coefficients per ray, C[r·7 + n], h(t) - iso = Σ C_n t^n on t ∈ [0,1] (eq. 3).
//   Segment:     the ray's entry point in local coordinates and exit - entry (eq. 2).
//   In lanes:    a batch of up to kCubeLanes cubes' supports or S side by side, value a of the
//                cube in lane l at [a·kCubeLanes + l]: a value of every cube in one vector of
//                the widest target's float lanes, so that a kernel computes the cubes as its
//                vector lanes (kLanesSize values).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "pcube/status.h"

#include "pcube/filter.h"
#include "pcube/shading.h"

namespace pcube {

template <typename T>
struct Segment {
  T entry[3];
  T delta[3];
};

template <typename T>
struct Point3 {
  T v[3];
};

inline constexpr int kCubeLanes = 16;
inline constexpr int kLanesSize = kSupport * kCubeLanes;

// Sentinel for "no crossing in this segment".
inline constexpr double kNoCrossing = -1.0;
inline constexpr int kKPartA = 80, kKTableSize = 160;
struct KRowPlace {
  int offset;  // index of K_ijk0 in the table
  int width;   // 4 (part A) or 8 (part B)
};
namespace detail {
constexpr std::array<KRowPlace, kSupport> MakeKRows() {
  std::array<KRowPlace, kSupport> rows{};
  int a = 0, b = 0;
  for (int ijk = 0; ijk < kSupport; ++ijk) {
    const int deg = ijk % 3 + (ijk / 3) % 3 + ijk / 9;
    rows[ijk] = deg <= 3 ? KRowPlace{4 * a++, 4} : KRowPlace{kKPartA + 8 * b++, 8};
  }
  return rows;
}
inline constexpr std::array<KRowPlace, kSupport> kKRows = MakeKRows();
}  // namespace detail
constexpr KRowPlace KRow(int ijk) { return detail::kKRows[ijk]; }
// K_ijkn of a table (0 where the layout stores nothing).
template <typename T>
constexpr T KEntry(const T* k, int ijk, int n) {
  const KRowPlace row = KRow(ijk);
  return n < row.width ? k[row.offset + n] : T(0);
}

template <typename T>
class CubeKernel {
 public:
  virtual ~CubeKernel() = default;
  virtual std::string Name() const = 0;

  // Eq. (1b): S = M⊗M⊗M applied to the support (M the filter's 3×3 monomial matrix), one cube.
  // The paper counts 316 additions and 80 multiplications; the separable form (per axis nine
  // transforms of three values by M) needs 3×9×(3×3). Exact up to rounding: |S - S_exact| ≤
  // 8 ε Σ|P|.
  virtual void CubeCoefficients(Filter f, const T* support, T* s) const = 0;
  // The same S for the cubes of lanes 0..count-1 (count ≤ kCubeLanes), supports and S in lanes,
  // with the cubes as the vector lanes: lane by lane the bits CubeCoefficients gives (so that a
  // cube's S does not depend on its batch). Lanes from count on may be read and written: they
  // must hold finite values.
  virtual void CubeCoefficientsInLanes(Filter f, const T* support, std::size_t count, T* s) const = 0;

  // Eq. (6): C_n = Σ_ijk S_ijk K_ijkn for `count` rays through one cube, K from the quantized
  // ray table (k[r] points at a kKTableSize table).
  virtual void RayPolynomialsFromK(const T* s, const T* const* k, std::size_t count, T* c) const = 0;

  // Eq. (2)+(1b) → (3) for exact rays: the same C from each ray's own segment, by contracting
  // one axis at a time (x, then y, then z) instead of forming K.
  virtual void RayPolynomialsFromSegments(const T* s, const Segment<T>* segments, std::size_t count, T* c) const = 0;
  // The same C for `count` rays each in its own cube: ray r's S is lane lane[r] of s (S in
  // lanes). The bits RayPolynomialsFromSegments gives on that lane's S.
  virtual void RayPolynomialsInLanes(const T* s, const std::int32_t* lane, const Segment<T>* segments, std::size_t count,
                                     T* c) const = 0;

  // Eq. (3)–(4): samples h - iso at t_n = n/steps, n = 0..steps; the first n with h(t_n) ≥ 0
  // gives τ = t_{n-1} + (t_n - t_{n-1})·(-h(t_{n-1}))/(h(t_n) - h(t_{n-1})), and τ = 0 when the
  // ray enters at or above the isovalue. tau[r] = kNoCrossing when no sample reaches it.
  // If `step` is not null, step[r] receives n (0 for a hit at entry, -1 for none).
  virtual void FirstCrossings(const T* c, std::size_t count, int steps, T* tau, int* step) const = 0;

  // The same sampled first crossing without forming C_n: eq. (1b) evaluated directly at
  // x(t_n) = entry + t_n·delta for each ray of one cube: no C_n to form, which pays when a cube
  // has few rays (simd/README.md). Same samples, refinement and outputs as FirstCrossings.
  virtual void FirstCrossingsDirect(const T* s, const Segment<T>* segments, std::size_t count, int steps, T* tau, int* step) const = 0;

  // The exact first crossing of each polynomial (core/internal/pcube/internal/exact_roots.h): the first t ∈ [0,1]
  // with h(t) ≥ iso, tangent touches included; kNoCrossing when there is none.
  virtual void ExactFirstCrossings(const T* c, std::size_t count, T* tau) const = 0;
  // RayPolynomialsInLanes then ExactFirstCrossings in one call, C_n kept in the kernel's lanes
  // between the two instead of written pair by pair and read back: the same τ, bit for bit.
  virtual void ExactCrossingsInLanes(const T* s, const std::int32_t* lane, const Segment<T>* segments, std::size_t count,
                                     T* tau) const = 0;

  // Eq. (5): ∇h at local points (index units), and h itself (used for the trilinear filter's
  // interpolated central-difference normals).
  virtual void Gradients(const T* s, const Point3<T>* local, std::size_t count, Point3<T>* grad) const = 0;
  virtual void Evaluate(const T* s, const Point3<T>* local, std::size_t count, T* value) const = 0;
  // ∇h at local[r] in the cube of lane lane[r] of s (S in lanes): each point in its own cube (a
  // batch's hits), the points as the vector lanes; the values Gradients gives on that lane's S.
  virtual void GradientsInLanes(const T* s, const std::int32_t* lane, const Point3<T>* local, std::size_t count,
                                Point3<T>* grad) const = 0;

  // The control-net range of every cube of a brick of edge³ cubes (edge 2, 4 or 8), with the
  // cubes as the vector lanes: `samples` holds the brick's (edge + 2)³ (quadratic) or (edge + 1)³
  // (trilinear) samples minus iso, x fastest, the first one the first cube's first support
  // sample; lo/hi[i + edge·(j + edge·k)] receive cube (i, j, k)'s range, the values
  // ControlNetRange (filter.h) gives for its support; `scratch` holds BrickScratchSize(edge).
  // `rows`: null for every cube, else `edge` bit masks, bit j of rows[k] flagging the row of
  // cubes (j, k) along x: only the cubes of the flagged rows get their range (the others' lo/hi
  // are left as they are), and samples that no flagged cube's support holds change nothing (they
  // need not be valid) — a walk asks for the rows with a pending pixel and gathers only their
  // samples.
  virtual void BrickNetRanges(Filter f, int edge, const T* samples, const std::uint8_t* rows, T* scratch, T* lo, T* hi) const = 0;

  // The shading of `count` pixels of an orthographic frame (FrameShader, shading.h; the same
  // for either T): pixel x with hit[x] = 1 from its stored normal normal[3x..3x+2] and t[x],
  // the bits ShadePixelRef gives, the others k.background (a cap, hit ≥ 2, is shaded by
  // its cut's normal instead: the caller's); rgb[x] receives it packed (r | g << 8 | b << 16).
  // Any normal and t give a colour (NaN and infinities included).
  virtual void ShadePixels(const PixelShading& k, const std::uint8_t* hit, const float* normal, const float* t, std::size_t count,
                           std::uint32_t* rgb) const = 0;
};

// Values of scratch BrickNetRanges needs: first the halved net's x points of every sample row
// (BrickXPointCount), then its x-y points of every sample slice.
constexpr std::size_t BrickXPointCount(int edge) {
  const auto e = static_cast<std::size_t>(edge), w = e + 2;
  return w * w * 4 * e;
}
constexpr std::size_t BrickScratchSize(int edge) {
  const auto e = static_cast<std::size_t>(edge), w = e + 2;
  return BrickXPointCount(edge) + w * e * 16 * e;
}

// The scalar reference: plain loops, the fallback and the oracle for every other kernel.
template <typename T>
std::unique_ptr<CubeKernel<T>> MakeScalarKernel();

// The kernels a frame computes with, one per precision (a float frame runs f, a double one d).
// The renderer receives them from its caller, as it receives its tile executor: core has the
// scalar reference (ScalarKernels); simd/ makes Highway kernels by name (pcube/kernel_registry.h).
struct Kernels {
  std::shared_ptr<const CubeKernel<float>> f;
  std::shared_ptr<const CubeKernel<double>> d;
};
Kernels ScalarKernels();

}  // namespace pcube
