// Ray-cube pairs queued across cubes (internal to the renderer).
//
// The walk meets about one or two pending pixels per cube, so a crossing kernel called per cube
// runs its vector lanes nearly empty. The pairs of consecutive cubes are queued instead, each
// cube's S_ijk kept with them, and their crossings found in one call per batch. Order makes this
// exact: the walk is front to back for every ray, so among a pixel's queued pairs the first one
// (in walk order) with a crossing holds the first crossing along the ray — the hit the per-cube
// walk would have written. Pairs queued behind it are discarded when the batch is written (the
// hit stage, hit_writing.h); pixels hit by an earlier batch are never queued.
//
// The batch's cubes keep their supports and S side by side, cube c in lane c (kernel.h's "in
// lanes"): with exact rays the crossing stage computes every cube's S in one kernel call and
// every pair's C in another, each pair reading its own cube's lane (crossing.h). So a batch
// holds at most kCubeLanes cubes (Full).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "pcube/filter.h"
#include "pcube/internal/debug_check.h"
#include "pcube/kernel.h"

namespace pcube {

// A column of a batch's pairs: values without a size of their own (PairBatch keeps it), grown
// by the batch, never shrunk.
template <typename V>
class Column {
 public:
  V& operator[](std::size_t i) { return values_[i]; }
  const V& operator[](std::size_t i) const { return values_[i]; }
  V* data() { return values_.get(); }
  const V* data() const { return values_.get(); }
  // Room for `capacity` values, the first `keep` kept.
  void Resize(std::size_t capacity, std::size_t keep) {
    auto grown = std::make_unique_for_overwrite<V[]>(capacity);
    std::copy_n(values_.get(), keep, grown.get());
    values_ = std::move(grown);
  }

 private:
  std::unique_ptr<V[]> values_;
};

template <typename T>
struct PairBatch {
  // One vector of the widest target's float lanes: the roots take the pairs this many at a time.
  static constexpr std::size_t kVectorPairs = 16;
  // The most pairs a batch takes before it is written (the cube that reaches it included).
  static constexpr std::size_t kFlushPairs = 3 * kVectorPairs;

  struct Cube {
    Cube() {}              // left unset: the batcher sets every member of the cube it queues
    std::int64_t i, j, k;  // cube index
    double tc;             // ray parameter of the cube centre's projection
  };
  std::vector<Cube> cubes;
  // Cube c's support minus iso and its S_ijk (eq. 1b) in lane c (kernel.h). Zero until written,
  // so that the lanes past the batch's cubes, which a kernel may compute too, hold finite values.
  alignas(64) T support[kLanesSize] = {};
  alignas(64) T s[kLanesSize] = {};
  // Per pair, in walk order, the first size() of each column (Column: one capacity for all, so
  // that queueing a pair checks it once):
  Column<std::int32_t> pixel;  // frame pixel
  Column<std::int32_t> cube;   // index into cubes: its lane
  Column<double> s0, s1;       // the ray's parameter interval in the cube, relative to tc
  Column<Segment<T>> segment;  // exact rays: the ray's segment in the cube (eq. 2)
  // C_n, kRayCoefficients a pair (crossings found per batch), and the first crossing in [0, 1] of
  // each pair's interval, < 0 for none: the first size() pairs' are the batch's. Grown, never
  // cleared (GrowTo), since the kernels write every value the batch reads.
  std::vector<T> c;
  std::vector<T> tau;

  std::size_t size() const { return size_; }
  // Whether the batch is to be written now, its last cube having queued `last_pairs` pairs. The
  // batch's kernel calls cost by the vector: S one vector of kCubeLanes cubes however many it
  // holds, the roots one per kVectorPairs pairs. So it waits until its cubes fill the S lanes
  // (where cubes have about one pending pixel each, as many pairs), or its pairs three vectors
  // (cubes with two or three pairs each: written at one vector, S would run half its lanes
  // idle) — no longer, since every pair queued behind a hit not yet written costs its C_n and
  // roots for nothing, and a ray meets about two cubes before its hit. A cube whose pairs alone
  // fill a vector (cubes larger than pixels) is written at once: the cube behind it shares most
  // of its pixels.
  bool Full(std::size_t last_pairs) const {
    return cubes.size() >= static_cast<std::size_t>(kCubeLanes) || size() >= kFlushPairs || last_pairs >= kVectorPairs;
  }
  // Queues a pair: its pixel, its cube (an index into cubes) and its interval; with its ray's
  // segment, or without one (the quantized rays' K tables: the crossing reads no segment).
  void Add(std::int32_t at_pixel, std::int32_t of_cube, double from, double to, const Segment<T>& ray) {
    const std::size_t r = Slot();
    Set(r, at_pixel, of_cube, from, to);
    segment[r] = ray;
  }
  void Add(std::int32_t at_pixel, std::int32_t of_cube, double from, double to) { Set(Slot(), at_pixel, of_cube, from, to); }
  // Room for n more pairs, for AddIf.
  void Reserve(std::size_t n) {
    if (size_ + n > capacity_) [[unlikely]]
      Grow(size_ + n);
  }
  // Add where `keep`, the values written into the next place either way (and overwritten by
  // the next pair where not kept): a caller deciding many pairs adds them without a branch on
  // each. Reserve first.
  void AddIf(bool keep, std::int32_t at_pixel, std::int32_t of_cube, double from, double to, const Segment<T>& ray) {
    PCUBE_DCHECK(size_ < capacity_);
    Set(size_, at_pixel, of_cube, from, to);
    segment[size_] = ray;
    size_ += keep ? 1 : 0;
  }
  void Clear() {
    cubes.clear();
    size_ = 0;
  }
  // The support of the last cube queued into its lane.
  void SetSupport(const T* p) {
    T* lane = SupportLane();
    for (int a = 0; a < kSupport; ++a) lane[a * kCubeLanes] = p[a];
  }
  // The last cube's lane: its support's value a at [a · kCubeLanes].
  T* SupportLane() {
    const std::size_t l = cubes.size() - 1;
    PCUBE_DCHECK(l < static_cast<std::size_t>(kCubeLanes));
    return support + l;
  }
  // S of cube `lane` (one cube's layout) into its lane; its support out of its lane.
  void SetCoefficients(std::size_t lane, const T* cube_s) {
    for (int a = 0; a < kSupport; ++a) s[a * kCubeLanes + lane] = cube_s[a];
  }
  void SupportOf(std::size_t lane, T* p) const {
    for (int a = 0; a < kSupport; ++a) p[a] = support[a * kCubeLanes + lane];
  }
  // v holds at least n values (a vector's resize would zero every value it adds, per cube).
  static void GrowTo(std::vector<T>& v, std::size_t n) {
    if (v.size() < n) v.resize(std::max(n, 2 * v.size()));
  }

 private:
  // The next pair's place in the columns.
  std::size_t Slot() {
    if (size_ == capacity_) [[unlikely]]
      Grow(size_ + 1);
    return size_++;
  }
  // Room for at least `needed` pairs, the first size() kept.
  void Grow(std::size_t needed) {
    capacity_ = std::max({needed, 4 * kFlushPairs, 2 * capacity_});
    pixel.Resize(capacity_, size_), cube.Resize(capacity_, size_), s0.Resize(capacity_, size_), s1.Resize(capacity_, size_);
    segment.Resize(capacity_, size_);
  }
  void Set(std::size_t r, std::int32_t at_pixel, std::int32_t of_cube, double from, double to) {
    pixel[r] = at_pixel, cube[r] = of_cube, s0[r] = from, s1[r] = to;
  }
  std::size_t size_ = 0, capacity_ = 0;
};

}  // namespace pcube
