// Every Highway target compiled in and supported by this CPU, against the scalar reference, on
// random and adversarial inputs, in float and double. Bounds (ε = the type's epsilon):
//   S:         |ΔS_o|  ≤ 8ε · Σ_a |W_oa P_a|            (27-term sums in another order, FMA)
//   C from K:  |ΔC_n|  ≤ 8ε · Σ_ijk |S_ijk| K̄_ijkn      (K̄: the K table of |entry|, |delta|)
//   C exact:   |ΔC_n|  ≤ 32ε · Σ_ijk |S_ijk| K̄_ijkn     (contraction vs the reference's order)
//   crossing:  the same sample step n wherever |h(t_n)| and |h(t_{n-1})| exceed the rounding
//              band 16ε · Σ|C_n|; then |Δτ| ≤ 1e-3·Δt (float), 1e-9·Δt (double).
//   ∇h, h:     |Δ| ≤ 16ε · Σ|S_ijk| · 4 (|u| ≤ ½: each monomial and derivative is ≤ 2 in size).
//   exact τ:   the reference's bits for the pairs subdivided one at a time (its own compiled call).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>

#include "pcube/aligned.h"
#include "pcube/camera.h"
#include "pcube/internal/exact_roots.h"
#include "pcube/io.h"
#include "pcube/kernel.h"
#include "pcube/kernel_registry.h"
#include "pcube/render.h"
#include "pcube/internal/kernel_reference.h"
#include "pcube/internal/synthetic.h"
#include "test_util.h"

namespace pcube {
namespace {

std::vector<KernelTarget> SupportedTargets() {
  std::vector<KernelTarget> out;
  for (const auto& t : KernelTargets())
    if (t.supported) out.push_back(t);
  return out;
}

template <typename T>
std::unique_ptr<CubeKernel<T>> Make(const KernelTarget& t) {
  auto kernel = MakeKernel<T>(t.name);  // a supported target: always made
  EXPECT_TRUE(kernel.ok()) << t.name;
  return kernel.ok() ? std::move(kernel).value() : nullptr;
}

template <typename T>
constexpr double Eps() {
  return std::numeric_limits<T>::epsilon();
}

// Supports of the kinds a renderer meets, including the awkward ones.
template <typename T>
std::vector<std::vector<T>> Supports(std::mt19937& rng) {
  std::vector<std::vector<T>> out;
  std::uniform_real_distribution<double> u16(0, 65535), u8(0, 255), unit(-1, 1);
  for (int i = 0; i < 40; ++i) {
    std::vector<T> p(kSupport);
    const int kind = i % 5;
    for (int a = 0; a < kSupport; ++a) {
      double v = 0;
      if (kind == 0) v = u16(rng) - 30000;                   // 16-bit minus an isovalue
      if (kind == 1) v = ((a % 2) ? 65535.0 : 0.0) - 32768;  // 0/65535 checkerboard
      if (kind == 2) v = 17;                                 // constant block
      if (kind == 3) v = std::round(u8(rng)) - 100;          // 8-bit, iso on sample values
      if (kind == 4) v = unit(rng);                          // float data near iso
      p[a] = static_cast<T>(v);
    }
    out.push_back(p);
  }
  return out;
}

// Segments through the cube: random, along axes, along edges and through corners.
template <typename T>
std::vector<Segment<T>> Segments(std::mt19937& rng, int count) {
  std::vector<Segment<T>> out;
  std::normal_distribution<double> n(0, 1);
  std::uniform_real_distribution<double> u(-0.7, 0.7);
  while (static_cast<int>(out.size()) < count) {
    double d[3] = {n(rng), n(rng), n(rng)}, q[3] = {u(rng), u(rng), u(rng)};
    const int kind = static_cast<int>(out.size()) % 6;
    if (kind == 1) d[0] = 1, d[1] = d[2] = 0;                       // along x
    if (kind == 2) d[2] = 1, d[0] = d[1] = 0, q[0] = q[1] = 0.5;    // along an edge
    if (kind == 3) d[0] = d[1] = d[2] = 1, q[0] = q[1] = q[2] = 0;  // diagonal through corners
    if (kind == 4) d[0] = 0, d[1] = 1, d[2] = 0, q[0] = -0.5;       // on a face
    double s0, s1;
    if (!CubeInterval(q, d, &s0, &s1)) continue;
    Segment<T> s;
    for (int i = 0; i < 3; ++i) s.entry[i] = static_cast<T>(q[i] + s0 * d[i]), s.delta[i] = static_cast<T>((s1 - s0) * d[i]);
    out.push_back(s);
  }
  return out;
}

class SimdKernel : public ::testing::TestWithParam<KernelTarget> {};

template <typename T>
void CheckCoefficients(const CubeKernel<T>& k) {
  std::mt19937 rng(40);
  for (Filter f : {Filter::kQuadratic, Filter::kTrilinear}) {
    for (const auto& p : Supports<T>(rng)) {
      T s_ref[kSupport], s_simd[kSupport];
      CubeCoefficientsRef(f, p.data(), s_ref);
      k.CubeCoefficients(f, p.data(), s_simd);
      double mag = 0;
      for (T v : p) mag += std::fabs(static_cast<double>(v));
      for (int o = 0; o < kSupport; ++o) EXPECT_NEAR(s_simd[o], s_ref[o], 8 * Eps<T>() * mag + 1e-30) << "o=" << o;
    }
  }
}

// A batch's cubes in lanes (kernel.h): each lane within the per-cube bound of the reference,
// and each lane's S the bits CubeCoefficients gives its support, whatever its lane, the batch's
// size and the other lanes hold (a cube's S must not depend on the batch it was queued in, nor
// on whether the crossing mode forms it per cube).
template <typename T>
void CheckCoefficientsInLanes(const CubeKernel<T>& k) {
  std::mt19937 rng(48);
  const auto supports = Supports<T>(rng);
  ASSERT_GE(supports.size(), static_cast<std::size_t>(kCubeLanes));
  for (Filter f : {Filter::kQuadratic, Filter::kTrilinear}) {
    for (std::size_t count : {std::size_t{1}, std::size_t{5}, std::size_t{kCubeLanes}}) {
      for (std::size_t shift = 0; shift < supports.size(); shift += 7) {
        std::vector<T> in(kLanesSize, T(0)), s(kLanesSize, T(0));
        for (std::size_t l = 0; l < count; ++l)
          for (int a = 0; a < kSupport; ++a) in[a * kCubeLanes + l] = supports[(l + shift) % supports.size()][a];
        k.CubeCoefficientsInLanes(f, in.data(), count, s.data());
        for (std::size_t l = 0; l < count; ++l) {
          const auto& p = supports[(l + shift) % supports.size()];
          T s_ref[kSupport], s_cube[kSupport];
          CubeCoefficientsRef(f, p.data(), s_ref);
          k.CubeCoefficients(f, p.data(), s_cube);
          double mag = 0;
          for (T v : p) mag += std::fabs(static_cast<double>(v));
          // The same support alone in the last lane of a full batch whose other lanes differ.
          std::vector<T> alone(kLanesSize, T(3)), s_alone(kLanesSize, T(0));
          for (int a = 0; a < kSupport; ++a) alone[a * kCubeLanes + kCubeLanes - 1] = p[a];
          k.CubeCoefficientsInLanes(f, alone.data(), kCubeLanes, s_alone.data());
          for (int o = 0; o < kSupport; ++o) {
            const T v = s[o * kCubeLanes + l];
            EXPECT_NEAR(v, s_ref[o], 8 * Eps<T>() * mag + 1e-30) << "lane " << l << " of " << count << ", o=" << o;
            EXPECT_EQ(v, s_alone[o * kCubeLanes + kCubeLanes - 1]) << "lane " << l << " of " << count << ", o=" << o;
            EXPECT_EQ(v, s_cube[o]) << "lane " << l << " of " << count << ", o=" << o;
          }
        }
      }
    }
  }
}

// S of the first kCubeLanes supports, in lanes (kernel.h).
template <typename T>
std::vector<T> CoefficientsInLanes(std::mt19937& rng) {
  const auto supports = Supports<T>(rng);
  std::vector<T> s(kLanesSize);
  for (int l = 0; l < kCubeLanes; ++l) {
    T one[kSupport];
    CubeCoefficientsRef(Filter::kQuadratic, supports[static_cast<std::size_t>(l)].data(), one);
    for (int a = 0; a < kSupport; ++a) s[a * kCubeLanes + l] = one[a];
  }
  return s;
}

// Ray r's lane of `count` in each pattern: one shared cube; consecutive lanes (the image-order
// walk), from lane 0 and past the row's end; scattered; and grouped by cube in lane order with
// one to three rays each (the object-order walk's pairs), from lane 0 and ending at the last
// lane, where a vector's window must not run past the row.
constexpr int kLanePatterns = 6;
std::int32_t LaneOf(int pattern, std::size_t r, std::size_t count) {
  const auto ri = static_cast<std::int32_t>(r), last = static_cast<std::int32_t>(count) - 1;
  return pattern == 0   ? 6
         : pattern == 1 ? ri % kCubeLanes
         : pattern == 2 ? (11 + ri) % kCubeLanes
         : pattern == 3 ? (ri * 7 + 3) % kCubeLanes
         : pattern == 4 ? std::min(ri * 2 / 3, kCubeLanes - 1)
                        : std::max(kCubeLanes - 1 - (last - ri) * 2 / 3, 0);
}

// Each ray in its own lane's cube: the bits RayPolynomialsFromSegments gives on that lane's S,
// for every lane pattern (LaneOf; in the consecutive lanes from lane 11, five of them in one
// vector of 16, a load would run past the row, and past S's end on the last one, which the
// address sanitizer sees: S is exactly kLanesSize values); counts around the vector width.
template <typename T>
void CheckRayPolynomialsInLanes(const CubeKernel<T>& k, std::size_t lanes) {
  std::mt19937 rng(49);
  const std::vector<T> s = CoefficientsInLanes<T>(rng);
  const std::size_t counts[] = {1, 5, lanes > 1 ? lanes - 1 : 1, lanes, lanes + 1, 3 * lanes + 1};
  for (int pattern = 0; pattern < kLanePatterns; ++pattern)
    for (std::size_t count : counts) {
      const auto segs = Segments<T>(rng, static_cast<int>(count));
      std::vector<std::int32_t> lane(count);
      for (std::size_t r = 0; r < count; ++r) lane[r] = LaneOf(pattern, r, count);
      std::vector<T> c(count * kRayCoefficients);
      k.RayPolynomialsInLanes(s.data(), lane.data(), segs.data(), count, c.data());
      for (std::size_t r = 0; r < count; ++r) {
        T own[kSupport], one[kRayCoefficients];
        for (int a = 0; a < kSupport; ++a) own[a] = s[a * kCubeLanes + lane[r]];
        k.RayPolynomialsFromSegments(own, &segs[r], 1, one);
        for (int n = 0; n < kRayCoefficients; ++n)
          EXPECT_EQ(c[r * kRayCoefficients + n], one[n]) << "pattern " << pattern << ", ray " << r << " of " << count << ", n=" << n;
      }
    }
}

// The crossings in one call are those of the two calls, bit for bit: pairs in their cubes'
// lanes (every lane pattern), batches across the kernel's blocks of 64, and every outcome met
// (entry hits, misses, crossings inside).
template <typename T>
void CheckExactCrossingsInLanes(const CubeKernel<T>& k, std::size_t lanes) {
  std::mt19937 rng(53);
  const std::vector<T> s = CoefficientsInLanes<T>(rng);
  const std::size_t counts[] = {1, 5, lanes > 1 ? lanes - 1 : 1, lanes, lanes + 1, 3 * lanes + 1, 64, 65, 150};
  int entries = 0, misses = 0, inside = 0;
  for (int pattern = 0; pattern < kLanePatterns; ++pattern)
    for (std::size_t count : counts) {
      const auto segs = Segments<T>(rng, static_cast<int>(count));
      std::vector<std::int32_t> lane(count);
      for (std::size_t r = 0; r < count; ++r) lane[r] = LaneOf(pattern, r, count);
      std::vector<T> c(count * kRayCoefficients), want(count), got(count);
      k.RayPolynomialsInLanes(s.data(), lane.data(), segs.data(), count, c.data());
      k.ExactFirstCrossings(c.data(), count, want.data());
      k.ExactCrossingsInLanes(s.data(), lane.data(), segs.data(), count, got.data());
      for (std::size_t r = 0; r < count; ++r) {
        EXPECT_EQ(std::memcmp(&got[r], &want[r], sizeof(T)), 0)
            << "pattern " << pattern << ", pair " << r << " of " << count << ": " << got[r] << " against " << want[r];
        if (want[r] == 0) ++entries;
        if (want[r] < 0) ++misses;
        if (want[r] > 0) ++inside;
      }
    }
  EXPECT_GT(entries, 0);
  EXPECT_GT(misses, 0);
  EXPECT_GT(inside, 0);
}

template <typename T>
void CheckRayPolynomials(const CubeKernel<T>& k, std::size_t lanes) {
  std::mt19937 rng(41);
  // Batch sizes around the vector width: 1, N-1, N, N+1, 3N+1.
  const std::size_t counts[] = {1, lanes > 1 ? lanes - 1 : 1, lanes, lanes + 1, 3 * lanes + 1};
  for (const auto& p : Supports<T>(rng)) {
    T s[kSupport];
    CubeCoefficientsRef(Filter::kQuadratic, p.data(), s);
    for (std::size_t count : counts) {
      const auto segs = Segments<T>(rng, static_cast<int>(count));
      AlignedVector<T> tables(count * kKTableSize);
      std::vector<const T*> kp(count);
      for (std::size_t r = 0; r < count; ++r) {
        RayKTable(segs[r], &tables[r * kKTableSize]);
        kp[r] = &tables[r * kKTableSize];
      }
      std::vector<T> c_ref(count * kRayCoefficients), c_k(count * kRayCoefficients), c_s(count * kRayCoefficients);
      k.RayPolynomialsFromK(s, kp.data(), count, c_k.data());
      k.RayPolynomialsFromSegments(s, segs.data(), count, c_s.data());
      for (std::size_t r = 0; r < count; ++r) {
        RayPolynomialFromKRef(s, kp[r], &c_ref[r * kRayCoefficients]);
        // Error scale: K itself sums mixed-sign products of the segment's coordinates, so the
        // magnitude is Σ |S_ijk| · K̄_ijkn with K̄ the table of |entry| and |delta|.
        Segment<double> abs_seg;
        for (int a = 0; a < 3; ++a)
          abs_seg.entry[a] = std::fabs(double(segs[r].entry[a])), abs_seg.delta[a] = std::fabs(double(segs[r].delta[a]));
        double kbar[kKTableSize];
        RayKTable(abs_seg, kbar);
        for (int n = 0; n < kRayCoefficients; ++n) {
          double mag = 0;
          for (int ijk = 0; ijk < kSupport; ++ijk) mag += std::fabs(double(s[ijk])) * KEntry(kbar, ijk, n);
          const double ref = c_ref[r * kRayCoefficients + n];
          EXPECT_NEAR(c_k[r * kRayCoefficients + n], ref, 8 * Eps<T>() * mag + 1e-30) << "K path n=" << n << " count=" << count;
          EXPECT_NEAR(c_s[r * kRayCoefficients + n], ref, 32 * Eps<T>() * mag + 1e-30)
              << "segment path n=" << n << " r=" << r << " count=" << count << " e=" << segs[r].entry[0] << "," << segs[r].entry[1]
              << "," << segs[r].entry[2] << " d=" << segs[r].delta[0] << "," << segs[r].delta[1] << "," << segs[r].delta[2];
        }
      }
    }
  }
}

template <typename T>
void CheckCrossings(const CubeKernel<T>& k, std::size_t lanes) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int steps : {1, 3, 16, 17, 64}) {
    const double dt = 1.0 / steps;
    std::vector<T> c;
    // Random polynomials, polynomials crossing exactly on a sample (h = t - t_n), entering
    // above, never reaching, tangent touches.
    for (int i = 0; i < 200; ++i) {
      T poly[kRayCoefficients];
      for (auto& x : poly) x = static_cast<T>(u(rng));
      if (i % 7 == 1) {  // root exactly at sample n
        for (auto& x : poly) x = 0;
        poly[1] = 1;
        poly[0] = -static_cast<T>(static_cast<double>(1 + i % steps) * dt);
      }
      if (i % 7 == 2) poly[0] = std::fabs(poly[0]);  // starts above
      if (i % 7 == 3) {                              // never reaches
        for (auto& x : poly) x = 0;
        poly[0] = T(-0.5);
      }
      if (i % 7 == 4) {  // tangent touch at t = 0.5: -(t-0.5)²
        for (auto& x : poly) x = 0;
        poly[0] = T(-0.25), poly[1] = T(1), poly[2] = T(-1);
      }
      c.insert(c.end(), poly, poly + kRayCoefficients);
    }
    const std::size_t count = c.size() / kRayCoefficients;
    std::vector<T> tau_ref(count), tau(count);
    std::vector<int> step_ref(count), step(count);
    MakeScalarKernel<T>()->FirstCrossings(c.data(), count, steps, tau_ref.data(), step_ref.data());
    k.FirstCrossings(c.data(), count, steps, tau.data(), step.data());
    int differing = 0;
    for (std::size_t r = 0; r < count; ++r) {
      const T* cr = &c[r * kRayCoefficients];
      double band = 0;
      for (int n = 0; n < kRayCoefficients; ++n) band += std::fabs(double(cr[n]));
      band *= 16 * Eps<T>();
      if (step[r] != step_ref[r]) {
        // Allowed only where h is within rounding of the isovalue at the earlier of the steps.
        const int n = std::min(step[r] < 0 ? 1 << 20 : step[r], step_ref[r] < 0 ? 1 << 20 : step_ref[r]);
        ASSERT_LE(n, steps) << "one kernel crossed, the other never did, r=" << r;
        const double t = n == steps ? 1.0 : n * dt;
        double h = 0;
        for (int m = kRayCoefficients - 1; m >= 0; --m) h = h * t + double(cr[m]);
        EXPECT_LE(std::fabs(h), band) << "step " << step[r] << " vs " << step_ref[r] << ", steps " << steps;
        ++differing;
        continue;
      }
      if (step[r] > 0) {
        EXPECT_NEAR(tau[r], tau_ref[r], (sizeof(T) == 4 ? 1e-3 : 1e-9) * dt) << "r=" << r;
      } else {
        EXPECT_EQ(tau[r], tau_ref[r]);
      }
    }
    EXPECT_LE(differing, static_cast<int>(count / 20));
    (void)lanes;
  }
}

// Exact first crossings: the kernel classifies in lanes and runs Newton in lanes over the pairs
// with one sign change, so batches of every size around the vector width mix all the paths:
// entry hits, hulls below iso, one crossing, several crossings and tangent touches (which take
// the scalar subdivision), roots at t = 0⁺ and t = 1, 16-bit magnitudes. Against the reference:
// the same decision (hit or not) wherever h's maximum on [0, 1] is not within rounding of iso,
// and crossings within 4·tol in t, or, where both are within rounding of a touch, h(τ) ≈ 0.
template <typename T>
void CheckExactCrossings(const CubeKernel<T>& k, std::size_t lanes) {
  std::mt19937 rng(44);
  std::uniform_real_distribution<double> u(-1, 1), root(0.01, 0.99);
  auto make = [&](int kind) {
    std::vector<T> p(kRayCoefficients, T(0));
    const double r = root(rng), scale = kind >= 10 ? 30000.0 : 1.0;
    switch (kind % 10) {
      case 0:
        for (auto& x : p) x = static_cast<T>(u(rng) * scale);
        break;
      case 1: p[0] = static_cast<T>(-r * scale), p[1] = static_cast<T>(scale); break;                  // one root at r
      case 2: p[0] = static_cast<T>(std::fabs(u(rng)) * scale), p[3] = static_cast<T>(u(rng)); break;  // enters above
      case 3: p[0] = static_cast<T>(-0.5 * scale), p[4] = static_cast<T>(0.1 * scale); break;          // never reaches
      case 4: p[0] = T(-0.25), p[1] = T(1), p[2] = T(-1); break;                                       // touch at 0.5
      case 5: {  // (t − 0.2)(0.6 − t)(1 + t²): crosses up at 0.2, down at 0.6
        const double q[3] = {-0.12, 0.8, -1.0};
        const double w[3] = {1, 0, 1};
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) p[i + j] += static_cast<T>(q[i] * w[j] * scale);
        break;
      }
      case 6: p[0] = static_cast<T>(-scale), p[1] = static_cast<T>(scale); break;  // root at t = 1
      case 7: p[0] = T(-0.5), p[6] = T(1); break;                                  // t⁶ = ½: a flat start
      case 8: p[0] = T(-1e-6), p[1] = T(1); break;                                 // root just after 0
      default:
        for (int i = 0; i < kRayCoefficients; ++i) p[i] = static_cast<T>((i == 0 ? -std::fabs(u(rng)) : u(rng)) * scale);
    }
    return p;
  };
  const double tol = static_cast<double>(ExactRootTolerance<T>::kT);
  const std::size_t counts[] = {1, 3, 4, 5, 8, 9, lanes > 1 ? lanes - 1 : 2, lanes, lanes + 1, 3 * lanes + 1, 64, 65, 130};
  int crossings = 0, subdivided = 0;
  for (std::size_t count : counts) {
    std::vector<T> c;
    for (std::size_t r = 0; r < count; ++r) {
      const auto p = make(static_cast<int>(rng() % 20));
      c.insert(c.end(), p.begin(), p.end());
    }
    std::vector<T> tau_ref(count), tau(count, T(-7));
    MakeScalarKernel<T>()->ExactFirstCrossings(c.data(), count, tau_ref.data());
    k.ExactFirstCrossings(c.data(), count, tau.data());
    for (std::size_t r = 0; r < count; ++r) {
      const T* cr = &c[r * kRayCoefficients];
      auto h = [&](double t) {
        double v = 0;
        for (int m = kRayCoefficients - 1; m >= 0; --m) v = v * t + static_cast<double>(cr[m]);
        return v;
      };
      double mag = 0, max_h = -1e300;
      for (int m = 0; m < kRayCoefficients; ++m) mag += std::fabs(static_cast<double>(cr[m]));
      for (int i = 0; i <= 4096; ++i) max_h = std::max(max_h, h(i / 4096.0));
      const double band = 64 * Eps<T>() * mag;
      ASSERT_TRUE(tau[r] == T(kNoCrossing) || (tau[r] >= 0 && tau[r] <= 1)) << "r=" << r << " count=" << count << " tau=" << tau[r];
      // A pair the kernel subdivides one at a time — no entry hit, h(1) below iso and the hull
      // reaching it (never Newton's), each clear of the rounding band — takes the reference's
      // own compiled call (ExactFirstCrossingOutOfLine): τ bit for bit.
      T bern[kRayCoefficients];
      MonomialToBernstein(cr, bern);
      const T hull_band = HullBand(cr);
      const T hull_top = *std::max_element(bern, bern + kRayCoefficients);
      const bool ends_below = -hull_band > bern[kRayDegree];
      const bool reaches = hull_top > hull_band;
      if (cr[0] < 0 && ends_below && reaches) {
        ++subdivided;
        EXPECT_EQ(std::memcmp(&tau[r], &tau_ref[r], sizeof(T)), 0)
            << "subdivided r=" << r << " count=" << count << " tau " << tau[r] << " vs " << tau_ref[r];
      }
      if ((tau[r] >= 0) != (tau_ref[r] >= 0)) {
        EXPECT_LE(std::fabs(max_h), band) << "only one kernel crossed, r=" << r << " count=" << count;
        continue;
      }
      if (tau[r] < 0) continue;
      ++crossings;
      const double dt = std::fabs(static_cast<double>(tau[r]) - static_cast<double>(tau_ref[r]));
      if (dt > 4 * tol) {
        EXPECT_LE(std::fabs(h(tau[r])), band) << "r=" << r << " count=" << count << " tau " << tau[r] << " vs " << tau_ref[r];
        EXPECT_LE(std::fabs(h(tau_ref[r])), band) << "r=" << r << " count=" << count;
      }
    }
  }
  EXPECT_GT(crossings, 100);
  EXPECT_GT(subdivided, 40);
}

template <typename T>
void CheckPoints(const CubeKernel<T>& k, std::size_t lanes) {
  std::mt19937 rng(43);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  for (const auto& p : Supports<T>(rng)) {
    T s[kSupport];
    CubeCoefficientsRef(Filter::kQuadratic, p.data(), s);
    double mag = 0;
    for (T v : s) mag += std::fabs(double(v));
    const std::size_t count = 3 * lanes + 1;
    std::vector<Point3<T>> pts(count);
    for (auto& pt : pts)
      for (auto& x : pt.v) x = static_cast<T>(u(rng));
    pts[0] = {{T(-0.5), T(0.5), T(-0.5)}};  // a corner
    std::vector<Point3<T>> g(count);
    std::vector<T> h(count);
    k.Gradients(s, pts.data(), count, g.data());
    k.Evaluate(s, pts.data(), count, h.data());
    for (std::size_t r = 0; r < count; ++r) {
      T gr[3];
      GradientRef(s, pts[r].v, gr);
      for (int a = 0; a < 3; ++a) EXPECT_NEAR(g[r].v[a], gr[a], 64 * Eps<T>() * mag + 1e-30);
      EXPECT_NEAR(h[r], EvaluateRef(s, pts[r].v), 64 * Eps<T>() * mag + 1e-30);
    }
  }
}

// Each point in its own cube (a batch's hits): the gradient a one-point Gradients call on the
// same kernel gives, bit for bit (the same operations lane by lane), for counts that leave the
// last vector part full; so within Gradients' tolerance of the reference too.
template <typename T>
void CheckGradientsInLanes(const CubeKernel<T>& k, std::size_t lanes) {
  std::mt19937 rng(47);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  const auto supports = Supports<T>(rng);
  std::vector<T> s(kLanesSize);
  std::vector<std::array<T, kSupport>> cubes(kCubeLanes);
  for (int l = 0; l < kCubeLanes; ++l) {
    auto& cube = cubes[static_cast<std::size_t>(l)];
    CubeCoefficientsRef(Filter::kQuadratic, supports[static_cast<std::size_t>(l)].data(), cube.data());
    for (int a = 0; a < kSupport; ++a) s[a * kCubeLanes + l] = cube[static_cast<std::size_t>(a)];
  }
  for (std::size_t count : {std::size_t{1}, std::size_t{3}, lanes, 2 * lanes + 3, 5 * lanes + 1}) {
    std::vector<std::int32_t> lane(count);
    std::vector<Point3<T>> pts(count), g(count);
    for (std::size_t r = 0; r < count; ++r) {
      lane[r] = static_cast<std::int32_t>((r * 7 + 3) % kCubeLanes);
      for (auto& x : pts[r].v) x = static_cast<T>(u(rng));
    }
    k.GradientsInLanes(s.data(), lane.data(), pts.data(), count, g.data());
    for (std::size_t r = 0; r < count; ++r) {
      Point3<T> one;
      k.Gradients(cubes[static_cast<std::size_t>(lane[r])].data(), &pts[r], 1, &one);
      for (int a = 0; a < 3; ++a) EXPECT_EQ(g[r].v[a], one.v[a]) << "point " << r << " of " << count << ", axis " << a;
    }
  }
}

// First crossings of polynomials built from their roots, h(t) = σ·Π(t − r_i) with σ making
// h(0) < 0, so the answer is known without any root finder: the smallest root in [0, 1] (a
// double root there, a tangent touch, included), none when no root lies in [0, 1]. 2–6 roots:
// well separated, close pairs, a touch before a crossing, roots at the ends and just after 0,
// roots outside [0, 1], and the three alternating crossings (t−0.1)(t−0.5)(t−0.9), at
// magnitudes 1e-3 to 3e4. A root's position is known to 4·tol plus what rounding the
// coefficients to T moves it: 64ε·Σ|c_n| / |h'(r)|.
struct ConstructedRoots {
  std::vector<double> roots;
  double scale;
  bool touch;  // roots[0] == roots[1]: a tangent touch first, then roots[2] crosses
};

std::vector<ConstructedRoots> ConstructedCases(bool single, std::mt19937& rng) {
  std::uniform_real_distribution<double> in(0.03, 0.97), out(1.05, 2.0), neg(-1.0, -0.05);
  const double scales[] = {1.0, 1e-3, 3e4};
  const double pair = single ? 0.02 : 1e-4;
  std::vector<ConstructedRoots> cases;
  cases.push_back({{0.1, 0.5, 0.9}, 1.0, false});
  cases.push_back({{0.9, 0.5, 0.1}, 3e4, false});
  for (int i = 0; i < 240; ++i) {
    ConstructedRoots c{{}, scales[i % 3], false};
    const int count = 2 + static_cast<int>(rng() % 5);  // 2..6 roots
    switch (i % 8) {
      case 0:
      case 1: {  // simple roots, at least 0.06 apart
        while (static_cast<int>(c.roots.size()) < count) {
          const double r = in(rng);
          bool apart = true;
          for (double q : c.roots) apart &= std::fabs(q - r) >= 0.06;
          if (apart) c.roots.push_back(r);
        }
        break;
      }
      case 2: {  // a close pair first (above iso only between them), then others
        const double r = 0.05 + 0.5 * in(rng);
        c.roots = {r, r + pair};
        while (static_cast<int>(c.roots.size()) < count) c.roots.push_back(r + pair + 0.1 + 0.3 * in(rng));
        break;
      }
      case 3: {  // a tangent touch, then a crossing
        const double r = 0.1 + 0.4 * in(rng);
        c.roots = {r, r, r + 0.2 + 0.3 * in(rng)};
        c.touch = true;
        break;
      }
      case 4:  // a root at t = 0 exactly: enters at iso
        c.roots = {0.0};
        while (static_cast<int>(c.roots.size()) < count) c.roots.push_back(in(rng));
        break;
      case 5:  // the only root in [0, 1] is t = 1, every other time a touch there: the hull's top
               // is h(1) = 0 up to rounding, so only the rounding band keeps it
        c.roots = {1.0};
        if ((i / 8) % 2 == 0) c.roots.push_back(1.0), c.touch = true;
        while (static_cast<int>(c.roots.size()) < count) c.roots.push_back(c.roots.size() % 2 ? out(rng) : neg(rng));
        break;
      case 6:  // just after 0, and roots outside
        c.roots = {single ? 1e-4 : 1e-9, in(rng)};
        while (static_cast<int>(c.roots.size()) < count) c.roots.push_back(neg(rng));
        break;
      default:  // no root in [0, 1]
        while (static_cast<int>(c.roots.size()) < count) c.roots.push_back(c.roots.size() % 2 ? out(rng) : neg(rng));
    }
    cases.push_back(c);
  }
  return cases;
}

template <typename T>
void CheckConstructedFirstCrossings(const CubeKernel<T>& k, const std::string& label) {
  std::mt19937 rng(45);
  const auto cases = ConstructedCases(sizeof(T) == 4, rng);
  std::vector<T> c;
  std::vector<std::vector<double>> rounded;  // the coefficients as the kernel sees them
  for (const auto& cs : cases) {
    std::vector<double> m(kRayCoefficients, 0.0);  // Π(t − r_i), low coefficient first
    m[0] = 1;
    for (double r : cs.roots) {
      for (int n = kRayDegree; n >= 1; --n) m[n] = m[n - 1] - r * m[n];
      m[0] = -r * m[0];
    }
    double at0 = 1;  // sign of Π(0 − r_i), with r_i = 0 counted positive
    for (double r : cs.roots) at0 *= r > 0 ? -1 : 1;
    std::vector<double> back;
    for (double x : m) {
      c.push_back(static_cast<T>(-at0 * cs.scale * x));
      back.push_back(static_cast<double>(c.back()));
    }
    rounded.push_back(back);
  }
  std::vector<T> tau(cases.size(), T(-7));
  k.ExactFirstCrossings(c.data(), cases.size(), tau.data());
  const double tol = static_cast<double>(ExactRootTolerance<T>::kT);
  int crossings = 0;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const auto& cs = cases[i];
    const auto& q = rounded[i];
    std::vector<double> in_range;
    for (double r : cs.roots)
      if (r >= 0 && r <= 1) in_range.push_back(r);
    std::sort(in_range.begin(), in_range.end());
    double mag = 0;
    for (double x : q) mag += std::fabs(x);
    auto slope = [&](double t) {
      double d = 0;
      for (int n = kRayDegree; n >= 1; --n) d = d * t + n * q[n];
      return d;
    };
    auto where = [&](double r) { return tol * 4 + 64 * Eps<T>() * mag / std::max(std::fabs(slope(r)), 1e-300); };
    std::string roots;
    for (double r : cs.roots) roots += " " + std::to_string(r);
    const double got = static_cast<double>(tau[i]);
    if (in_range.empty()) {
      EXPECT_EQ(got, kNoCrossing) << label << " roots" << roots;
      continue;
    }
    ++crossings;
    const double first = in_range[0];
    if (first == 0) {
      EXPECT_EQ(got, 0.0) << label << " roots" << roots;
    } else if (first == 1 && got == kNoCrossing && !cs.touch) {
      // h(1) = 0 exactly only before rounding: none is right when the rounded h ends below iso.
      double h1 = 0;
      for (double x : q) h1 += x;
      EXPECT_LT(h1, 64 * Eps<T>() * mag) << label << " roots" << roots;
    } else if (cs.touch) {
      // At a touch h reaches iso only up to rounding, so the hit is where h comes within the
      // hull's rounding band 32ε·Σ|c| of iso: within √(64ε·Σ|c| / |h''|) of the touch.
      double curvature = 0;
      for (int n = kRayDegree; n >= 2; --n) curvature = curvature * first + n * (n - 1) * q[n];
      const double width = 4 * std::sqrt(64 * Eps<T>() * mag / std::max(std::fabs(curvature), 1e-300)) + 4 * tol;
      EXPECT_NEAR(got, first, width) << label << " roots" << roots << " (a touch)";
    } else {
      EXPECT_NEAR(got, first, where(first)) << label << " roots" << roots;
    }
  }
  EXPECT_GT(crossings, 150);
}

TEST(ScalarKernel, ExactFirstCrossingsOfConstructedPolynomials) {
  CheckConstructedFirstCrossings<float>(*MakeScalarKernel<float>(), "scalar float");
  CheckConstructedFirstCrossings<double>(*MakeScalarKernel<double>(), "scalar double");
}

TEST_P(SimdKernel, ExactFirstCrossingsOfConstructedPolynomials) {
  CheckConstructedFirstCrossings<float>(*Make<float>(GetParam()), GetParam().name + " float");
  CheckConstructedFirstCrossings<double>(*Make<double>(GetParam()), GetParam().name + " double");
}

std::size_t LanesOf(const KernelTarget& t, std::size_t bytes) {
  // Vector width in bytes of the x86 targets (1 lane on the scalar ones).
  std::size_t width = 16;
  if (t.name == "avx3" || t.name == "avx3_dl") width = 64;
  if (t.name == "avx2") width = 32;
  if (t.name == "hwy_scalar") width = bytes;
  return width / bytes;
}

TEST_P(SimdKernel, CubeCoefficientsMatchTheReference) {
  CheckCoefficients<float>(*Make<float>(GetParam()));
  CheckCoefficients<double>(*Make<double>(GetParam()));
}

TEST_P(SimdKernel, RayPolynomialsMatchTheReference) {
  CheckRayPolynomials<float>(*Make<float>(GetParam()), LanesOf(GetParam(), 4));
  CheckRayPolynomials<double>(*Make<double>(GetParam()), LanesOf(GetParam(), 8));
}

TEST_P(SimdKernel, FirstCrossingsTakeTheSameStep) {
  CheckCrossings<float>(*Make<float>(GetParam()), LanesOf(GetParam(), 4));
  CheckCrossings<double>(*Make<double>(GetParam()), LanesOf(GetParam(), 8));
}

TEST_P(SimdKernel, ExactFirstCrossingsMatchTheReference) {
  CheckExactCrossings<float>(*Make<float>(GetParam()), LanesOf(GetParam(), 4));
  CheckExactCrossings<double>(*Make<double>(GetParam()), LanesOf(GetParam(), 8));
}

TEST_P(SimdKernel, GradientsAndValuesMatchTheReference) {
  CheckPoints<float>(*Make<float>(GetParam()), LanesOf(GetParam(), 4));
  CheckPoints<double>(*Make<double>(GetParam()), LanesOf(GetParam(), 8));
}

TEST_P(SimdKernel, GradientsInLanesAreEachPointsOwnGradient) {
  CheckGradientsInLanes<float>(*Make<float>(GetParam()), LanesOf(GetParam(), 4));
  CheckGradientsInLanes<double>(*Make<double>(GetParam()), LanesOf(GetParam(), 8));
}

TEST(ScalarKernel, GradientsInLanesAreEachPointsOwnGradient) {
  CheckGradientsInLanes<float>(*MakeScalarKernel<float>(), 1);
  CheckGradientsInLanes<double>(*MakeScalarKernel<double>(), 1);
}

TEST_P(SimdKernel, CoefficientsInLanesMatchTheReferenceLaneByLane) {
  CheckCoefficientsInLanes<float>(*Make<float>(GetParam()));
  CheckCoefficientsInLanes<double>(*Make<double>(GetParam()));
}

TEST(ScalarKernel, CoefficientsInLanesMatchTheReferenceLaneByLane) {
  CheckCoefficientsInLanes<float>(*MakeScalarKernel<float>());
  CheckCoefficientsInLanes<double>(*MakeScalarKernel<double>());
}

TEST_P(SimdKernel, RayPolynomialsInLanesAreEachRaysOwnCubes) {
  CheckRayPolynomialsInLanes<float>(*Make<float>(GetParam()), LanesOf(GetParam(), 4));
  CheckRayPolynomialsInLanes<double>(*Make<double>(GetParam()), LanesOf(GetParam(), 8));
}

TEST(ScalarKernel, RayPolynomialsInLanesAreEachRaysOwnCubes) {
  CheckRayPolynomialsInLanes<float>(*MakeScalarKernel<float>(), 1);
  CheckRayPolynomialsInLanes<double>(*MakeScalarKernel<double>(), 1);
}

TEST_P(SimdKernel, ExactCrossingsInLanesAreThoseOfItsTwoCalls) {
  CheckExactCrossingsInLanes<float>(*Make<float>(GetParam()), LanesOf(GetParam(), 4));
  CheckExactCrossingsInLanes<double>(*Make<double>(GetParam()), LanesOf(GetParam(), 8));
}

TEST(ScalarKernel, ExactCrossingsInLanesAreThoseOfItsTwoCalls) {
  CheckExactCrossingsInLanes<float>(*MakeScalarKernel<float>(), 1);
  CheckExactCrossingsInLanes<double>(*MakeScalarKernel<double>(), 1);
}

// A brick's net ranges against the reference, every brick size and filter: integer samples
// (minus a half-integer isovalue) make every point exact, so the ranges must be equal; real
// samples may differ by the rounding of one point (a contracted multiply-add).
template <typename T>
void CheckBrickNetRanges(const CubeKernel<T>& kernel) {
  const auto reference = MakeScalarKernel<T>();
  std::mt19937 rng(91);
  std::uniform_int_distribution<int> sample(0, 255);
  std::uniform_real_distribution<double> real(-3, 3);
  for (Filter f : {Filter::kQuadratic, Filter::kTrilinear})
    for (int edge : {2, 4, 8})
      for (bool integral : {true, false}) {
        const int w = edge + SupportWidth(f) - 1;
        std::vector<T> samples(static_cast<std::size_t>(w * w * w)), scratch(BrickScratchSize(edge));
        for (T& v : samples) v = integral ? static_cast<T>(sample(rng) - 100.5) : static_cast<T>(real(rng));
        const std::size_t cubes = static_cast<std::size_t>(edge * edge * edge);
        std::vector<T> lo(cubes), hi(cubes), ref_lo(cubes), ref_hi(cubes);
        kernel.BrickNetRanges(f, edge, samples.data(), nullptr, scratch.data(), lo.data(), hi.data());
        reference->BrickNetRanges(f, edge, samples.data(), nullptr, scratch.data(), ref_lo.data(), ref_hi.data());
        const double tol = integral ? 0.0 : 8 * static_cast<double>(std::numeric_limits<T>::epsilon()) * 3;
        for (std::size_t c = 0; c < cubes; ++c) {
          ASSERT_NEAR(lo[c], ref_lo[c], tol) << FilterName(f) << " edge " << edge << " cube " << c;
          ASSERT_NEAR(hi[c], ref_hi[c], tol) << FilterName(f) << " edge " << edge << " cube " << c;
          ASSERT_LE(lo[c], hi[c]);
        }
      }
}

// Asked for some rows only, a kernel gives those rows' cubes the ranges it gives them asked for
// all, leaves the other cubes' lo/hi alone and reads no sample outside the flagged supports
// (those are NaN here: one read would spread into a flagged range).
template <typename T>
void CheckBrickNetRangesOfSomeRows(const CubeKernel<T>& kernel) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> real(-3, 3);
  std::bernoulli_distribution flag(0.3);
  const T kUntouched = T(1e30);
  for (Filter f : {Filter::kQuadratic, Filter::kTrilinear})
    for (int edge : {2, 4, 8})
      for (int trial = 0; trial < 4; ++trial) {
        const int n = SupportWidth(f), w = edge + n - 1;
        std::vector<T> samples(static_cast<std::size_t>(w * w * w)), scratch(BrickScratchSize(edge));
        for (T& v : samples) v = static_cast<T>(real(rng));
        std::vector<std::uint8_t> rows(static_cast<std::size_t>(edge));  // bit j of rows[k]: row (j, k)
        auto flagged = [&](int j, int k) { return ((rows[static_cast<std::size_t>(k)] >> j) & 1) != 0; };
        for (int k = 0; k < edge; ++k)
          for (int j = 0; j < edge; ++j)
            if (flag(rng))
              rows[static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(rows[static_cast<std::size_t>(k)] | (1u << j));
        rows[static_cast<std::size_t>(trial % edge)] |= static_cast<std::uint8_t>(1u << (trial % edge));
        const std::size_t cubes = static_cast<std::size_t>(edge * edge * edge);
        std::vector<T> all_lo(cubes), all_hi(cubes), lo(cubes, kUntouched), hi(cubes, kUntouched);
        kernel.BrickNetRanges(f, edge, samples.data(), nullptr, scratch.data(), all_lo.data(), all_hi.data());
        // Samples in no flagged cube's support: sample row (y, z) with x any.
        for (int z = 0; z < w; ++z)
          for (int y = 0; y < w; ++y) {
            bool held = false;
            for (int k = std::max(0, z - n + 1); k <= std::min(edge - 1, z); ++k)
              for (int j = std::max(0, y - n + 1); j <= std::min(edge - 1, y); ++j) held |= flagged(j, k);
            if (!held)
              for (int x = 0; x < w; ++x) samples[static_cast<std::size_t>(x + w * (y + w * z))] = std::numeric_limits<T>::quiet_NaN();
          }
        // A fresh scratch: what the full call left there must not stand in for skipped work.
        std::fill(scratch.begin(), scratch.end(), std::numeric_limits<T>::quiet_NaN());
        kernel.BrickNetRanges(f, edge, samples.data(), rows.data(), scratch.data(), lo.data(), hi.data());
        for (int k = 0; k < edge; ++k)
          for (int j = 0; j < edge; ++j)
            for (int i = 0; i < edge; ++i) {
              const std::size_t c = static_cast<std::size_t>(i + edge * (j + edge * k));
              ASSERT_EQ(lo[c], flagged(j, k) ? all_lo[c] : kUntouched) << FilterName(f) << " edge " << edge << " cube " << c;
              ASSERT_EQ(hi[c], flagged(j, k) ? all_hi[c] : kUntouched) << FilterName(f) << " edge " << edge << " cube " << c;
            }
      }
}

TEST(ScalarKernel, BrickNetRangesOfSomeRows) {
  CheckBrickNetRangesOfSomeRows<float>(*MakeScalarKernel<float>());
  CheckBrickNetRangesOfSomeRows<double>(*MakeScalarKernel<double>());
}

TEST_P(SimdKernel, BrickNetRangesOfSomeRows) {
  CheckBrickNetRangesOfSomeRows<float>(*Make<float>(GetParam()));
  CheckBrickNetRangesOfSomeRows<double>(*Make<double>(GetParam()));
}

TEST_P(SimdKernel, BrickNetRangesMatchTheReference) {
  CheckBrickNetRanges<float>(*Make<float>(GetParam()));
  CheckBrickNetRanges<double>(*Make<double>(GetParam()));
}

// A frame's pixels shaded by the kernel and by the scalar reference (ShadePixelRef), bit for
// bit: random stored normals (any length, some zero, NaN or infinite), depths inside and
// outside the view's range (some NaN), hit flags 0, 1 and caps, row lengths that leave every
// kind of tail, unit and non-unit spacing, two views and shininesses.
template <typename T>
void CheckShadePixels(const CubeKernel<T>& k, const std::string& what) {
  std::mt19937 rng(71);
  std::normal_distribution<double> nd(0, 1);
  std::uniform_real_distribution<double> u(0, 1);
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  int shaded = 0, specular = 0;
  for (const auto& spacing : {std::array<double, 3>{1, 1, 1}, std::array<double, 3>{0.7, 1.3, 2.5}}) {
    const Volume v({9, 11, 7}, SampleType::kFloat32, spacing);
    CameraParams cam;
    cam.dir = spacing[0] == 1 ? Vec3{0.2, 1, -0.3} : Vec3{-1, 0.4, 0.6};
    auto view = MakeView(v, cam);
    ASSERT_TRUE(view.ok()) << view.status().message();
    ShadingParams p;
    p.shininess = spacing[0] == 1 ? 24 : 2;  // 2: a highlight wide enough to reach surfaces the light is behind
    const FrameShader shader(p, view.value());
    const PixelShading& ps = shader.pixels();
    // Short rows for every tail, then long ones.
    std::vector<std::size_t> counts = {0, 1, 2, 3, 5, 7, 8, 9, 15, 16, 17, 31, 64, 67};
    counts.insert(counts.end(), 8, 4096);
    for (std::size_t count : counts) {
      std::vector<std::uint8_t> hit(count);
      std::vector<float> normal(3 * count), t(count);
      for (std::size_t x = 0; x < count; ++x) {
        const double kind = u(rng);
        hit[x] = static_cast<std::uint8_t>(kind < 0.2 ? 0 : kind < 0.9 ? 1 : 2 + static_cast<int>(u(rng) * 5));
        const double scale = u(rng) < 0.1 ? 0.0 : std::exp(4 * nd(rng));
        for (int a = 0; a < 3; ++a) normal[3 * x + a] = static_cast<float>(scale * nd(rng));
        if (u(rng) < 0.03) normal[3 * x + static_cast<int>(u(rng) * 3)] = static_cast<float>(u(rng) < 0.5 ? nan : -inf);
        t[x] = static_cast<float>(view->t_near + (1.4 * u(rng) - 0.2) * (view->t_far - view->t_near));
        if (u(rng) < 0.02) t[x] = static_cast<float>(nan);
      }
      std::vector<std::uint32_t> got(count + 1, 0xDEADBEEFu);
      k.ShadePixels(ps, hit.data(), normal.data(), t.data(), count, got.data());
      for (std::size_t x = 0; x < count; ++x) {
        const std::uint32_t want = hit[x] == 1 ? ShadePixelRef(ps, &normal[3 * x], t[x]) : ps.background;
        ASSERT_EQ(got[x], want) << what << ": pixel " << x << " of " << count << ", hit " << int(hit[x]) << ", normal "
                                << normal[3 * x] << " " << normal[3 * x + 1] << " " << normal[3 * x + 2] << ", t " << t[x];
        shaded += hit[x] == 1;
        specular += hit[x] == 1 && (want & 0xFF) > 240;
      }
      EXPECT_EQ(got[count], 0xDEADBEEFu) << what << ": wrote past the row";
    }
  }
  EXPECT_GT(shaded, 300);
  EXPECT_GT(specular, 0) << "some pixels must reach the specular highlight for the check to see the power table";
}

TEST_P(SimdKernel, ShadePixelsMatchTheReferenceBitForBit) {
  CheckShadePixels<float>(*Make<float>(GetParam()), GetParam().name + " float");
  CheckShadePixels<double>(*Make<double>(GetParam()), GetParam().name + " double");
}

TEST(ScalarKernel, ShadePixelsAreTheReferences) { CheckShadePixels<float>(*MakeScalarKernel<float>(), "scalar float"); }

TEST_P(SimdKernel, NameSaysTheTarget) {
  auto k = MakeKernel<float>(GetParam().name);
  ASSERT_TRUE(k.ok()) << k.status().message();
  std::string expect = "simd:" + GetParam().name;
  for (char& ch : expect) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  std::string got = k.value()->Name();
  for (char& ch : got) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  if (GetParam().name != "hwy_scalar") {
    EXPECT_EQ(got, expect);
  }
}

INSTANTIATE_TEST_SUITE_P(Targets, SimdKernel, ::testing::ValuesIn(SupportedTargets()),
                         [](const ::testing::TestParamInfo<KernelTarget>& param) { return param.param.name; });

TEST(KernelRegistry, NamesAndErrors) {
  EXPECT_EQ(MakeKernel<float>("scalar").value()->Name(), "scalar");
  EXPECT_TRUE(MakeKernel<double>("auto").ok());
  auto bad = MakeKernel<float>("avx9000");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("unknown kernel 'avx9000'"), std::string::npos);
  for (const auto& t : KernelTargets()) {
    auto k = MakeKernel<float>(t.name);
    EXPECT_EQ(k.ok(), t.supported) << t.name;
    if (!t.supported) {
      EXPECT_NE(k.status().message().find("does not support"), std::string::npos);
    }
  }
}

// Whole frames: every supported target against the scalar kernel. Hit coverage agrees except
// where the crossing is within rounding of the isovalue (at most 0.05% of the hit pixels), and
// hit positions agree within 1e-4 voxel wherever both kernels cross at the same sample step
// (where the step differs, which only rounding at a sample can cause, by at most that step).
void CompareFrames(const Volume& v, RenderOptions o, const std::string& label) {
  Renderer r(v);
  auto ref = r.Render(o, ScalarKernels());
  ASSERT_TRUE(ref.ok()) << ref.status().message();
  for (const auto& t : SupportedTargets()) {
    auto f = r.Render(o, KernelsNamed(t.name));
    ASSERT_TRUE(f.ok());
    const test::FrameDiff d = test::DiffFrames(ref.value(), f.value(), 1e-4);
    EXPECT_LE(d.coverage, d.hits / 2000 + 1) << label << " " << t.name;
    EXPECT_LE(d.far, d.hits / 2000 + 1) << label << " " << t.name << " worst " << d.worst;
    EXPECT_LT(d.worst, 0.1) << label << " " << t.name;
  }
}

TEST(SimdFrames, MarschnerLobbMatchesScalar) {
  RenderOptions o;
  o.iso = 0.5;
  o.camera.width = o.camera.height = 256;
  o.camera.elevation_deg = 30;
  o.camera.azimuth_deg = 20;
  o.rays = RayMode::kQuantized;
  const Volume ml = MakeMarschnerLobb(41);
  CompareFrames(ml, o, "ml quantized");
  o.rays = RayMode::kExact;
  CompareFrames(ml, o, "ml exact");
}

TEST(SimdFrames, CtHeadMatchesScalar) {
  const char* env = std::getenv("PCUBE_DATA");
  const std::string path = std::string(env ? env : PCUBE_DEFAULT_DATA) + "/unc-cthead/unc-cthead.nrrd";
  auto head = ReadVolumeFile(path);
  if (!head.ok() && head.status().message().find("file not found") != std::string::npos) {
    GTEST_SKIP() << "real dataset not found: " << path << " (set PCUBE_DATA to its folder)";
  }
  ASSERT_TRUE(head.ok()) << head.status().message();  // any other read error is a failure
  RenderOptions o;
  o.iso = 500;
  o.camera.dir = {0, 1, 0};
  o.camera.up = {0, 0, -1};
  o.camera.width = o.camera.height = 192;
  CompareFrames(head.value(), o, "ct head");
}

}  // namespace
}  // namespace pcube
