// The verdicts on the cubes of bricked leaves (internal to the renderer), kept from frame to frame
// while the octree, the isovalue and the precision stay.
//
// A bricked leaf (octree.h) bounds its e³ cubes together; which of them can hold the isovalue
// is found from their own control nets (LeafBlock), which needs the leaf's (e + 2)³ samples and
// BrickNetRanges — work a frame would otherwise repeat for every leaf it enters. A cube's
// verdict is a pure function of its samples, the octree's code thresholds and iso (the nets are
// the values ControlNetRange gives, on every kernel: kernel.h), so it is found once and kept:
// frames that move the camera, the light or the image at the same isovalue — exploring a scan —
// reuse it; a new isovalue, octree or precision forgets it (Prepare).
//
// Kept for the leaves whose codes straddle the isovalue (lo_code ≤ iso_code ≤ hi_code), the
// only ones a walk enters away from the grid's faces and the clipping's cuts, and for those of
// the octree's outer layer above it (which the walks enter where the grid's faces cut the
// surface), up to a quarter of all leaves: a bit per leaf says which, a count per 64 leaves
// finds its slot, and a slot holds two words of a bit per cube (bit i + e·(j + e·k): "not
// below", the net's top above the cull threshold; "above", its bottom at or above the inside
// threshold) and the rows of cubes (bit j + e·k) whose bits are known.
// A walk finds only the rows it needs (the object-order walk's rows with pending pixels); tiles
// that find a row at the same time store the same bits, so the words take them by relaxed
// fetch_or and the rows are published after them (release / acquire).
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "pcube/internal/octree.h"

namespace pcube {

// The set bits of w: the baseline x86-64 has no popcnt instruction, where std::popcount is a
// library call (a table lookup per byte); this is a dozen register operations.
inline int CountBits(std::uint64_t w) {
  w = w - ((w >> 1) & 0x5555555555555555ull);
  w = (w & 0x3333333333333333ull) + ((w >> 2) & 0x3333333333333333ull);
  w = (w + (w >> 4)) & 0x0F0F0F0F0F0F0F0Full;
  return static_cast<int>((w * 0x0101010101010101ull) >> 56);
}

// A cube's own net range (of P − iso, in T) decided as the octree's codes decide a one-cube
// leaf: culled where hi_code < iso_code — for the range, hi ≤ cull_below, the largest code value
// under iso minus iso — and inside where lo_code > iso_code — lo ≥ inside_from. Each threshold
// is rounded to T as a sample of that value would be (GatherSupport: s − iso in double, then to
// T), so that a cube of samples at the code value, whose net is that very number, meets its
// threshold exactly: in float, 40000 − 40000.7 rounds to −0.69999999, above −0.70000000 in
// double, and every cube of a 16-bit plateau one code under iso would be kept. Both walks and the
// kept verdicts use these.
template <typename T>
struct NetThresholds {
  double cull_below = 0, inside_from = 0;
  NetThresholds(const MinMaxOctree& octree, double iso) {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    const std::uint32_t code = octree.IsoCode(iso);
    cull_below = code == 0 ? -kInf : code > 65535 ? kInf : static_cast<double>(static_cast<T>(octree.CodeValue(code - 1) - iso));
    inside_from = code >= 65535 ? kInf : static_cast<double>(static_cast<T>(octree.CodeValue(code + 1) - iso));
  }
};

// Whether frames over leaves of leaf_edge³ cubes keep verdicts (a word of ≤ 64 cube bits).
inline bool KeepsLeafVerdicts(int leaf_edge) { return leaf_edge > 1 && leaf_edge * leaf_edge * leaf_edge <= 64; }

class LeafVerdicts {
 public:
  static constexpr std::int64_t kNoSlot = -1;

  // Before a frame over `octree` at `iso` (the frame's effective isovalue) in a precision of
  // real_bytes: keeps what is known when all three are those of the frames before, otherwise
  // forgets it and gives a slot to each leaf whose codes straddle iso or lie above it at the
  // octree's faces.
  void Prepare(const MinMaxOctree& octree, double iso, int real_bytes) {
    if (octree_ == &octree && iso_ == iso && real_bytes_ == real_bytes) return;
    octree_ = &octree, iso_ = iso, real_bytes_ = real_bytes;
    const std::uint32_t iso_code = octree.IsoCode(iso);
    const std::size_t leaves = octree.LeafSlots();
    marks_.assign((leaves + 63) / 64, 0);
    rank_.assign(marks_.size(), 0);
    std::size_t slots = 0;
    for (std::size_t leaf = 0; leaf < leaves; ++leaf) {
      std::uint32_t lo, hi;
      octree.LeafCodes(leaf, &lo, &hi);
      const bool straddles = lo <= iso_code && iso_code <= hi;
      marks_[leaf / 64] |= static_cast<std::uint64_t>(straddles) << (leaf % 64);
    }
    // The leaves above iso in the octree's outer layer, where the grid's faces may cut the
    // surface: a walk enters those that touch the domain's faces in every frame.
    const auto& d = octree.LevelDims(0);
    for (std::int64_t z = 0; z < d[2]; ++z)
      for (std::int64_t y = 0; y < d[1]; ++y) {
        // On a y or z face every x, otherwise the first and the last.
        const bool face = z == 0 || y == 0 || z == d[2] - 1 || y == d[1] - 1;
        const std::int64_t step = face || d[0] == 1 ? 1 : d[0] - 1;
        for (std::int64_t x = 0; x < d[0]; x += step) {
          const auto leaf = static_cast<std::size_t>(octree.LeafSlot(x, y, z));
          std::uint32_t lo, hi;
          octree.LeafCodes(leaf, &lo, &hi);
          if (lo > iso_code && lo <= hi) marks_[leaf / 64] |= std::uint64_t{1} << (leaf % 64);
        }
      }
    for (std::size_t w = 0; w < marks_.size(); ++w) {
      rank_[w] = slots;
      slots += static_cast<std::size_t>(CountBits(marks_[w]));
    }
    marked_ = slots;
    slots = std::min(slots, MaxSlots(leaves));
    if (slots > capacity_) {
      not_below_ = std::make_unique<std::atomic<std::uint64_t>[]>(slots);
      above_ = std::make_unique<std::atomic<std::uint64_t>[]>(slots);
      rows_ = std::make_unique<std::atomic<std::uint16_t>[]>(slots);
      capacity_ = slots;
    }
    slots_ = slots;
    for (std::size_t i = 0; i < slots; ++i) {
      not_below_[i].store(0, std::memory_order_relaxed);
      above_[i].store(0, std::memory_order_relaxed);
      rows_[i].store(0, std::memory_order_relaxed);
    }
  }
  // The slot of the leaf stored at octree.LeafSlot(x, y, z), or kNoSlot.
  std::int64_t Slot(std::size_t leaf) const {
    const std::uint64_t word = marks_[leaf / 64], bit = std::uint64_t{1} << (leaf % 64);
    if ((word & bit) == 0) return kNoSlot;
    const std::uint64_t slot = rank_[leaf / 64] + static_cast<std::uint64_t>(CountBits(word & (bit - 1)));
    return slot < slots_ ? static_cast<std::int64_t>(slot) : kNoSlot;
  }
  // The leaves Prepare marked (codes straddling iso, or above it in the outer layer), slots or
  // not: about the surface's area in leaves.
  std::size_t marked() const { return marked_; }
  // At most a quarter of the leaves get a slot (a volume of noise may straddle iso everywhere);
  // the others' verdicts are found whenever a walk needs them.
  static std::size_t MaxSlots(std::size_t leaves) { return (leaves + 3) / 4; }
  // The most a frame over `leaves` leaves keeps (EstimateFrameMemory).
  static std::uint64_t MaxBytes(std::uint64_t leaves) {
    return (leaves + 63) / 64 * 2 * sizeof(std::uint64_t) + MaxSlots(static_cast<std::size_t>(leaves)) * kSlotBytes;
  }
  // The rows whose bits are known; read before the words.
  std::uint32_t KnownRows(std::int64_t slot) const { return rows_[static_cast<std::size_t>(slot)].load(std::memory_order_acquire); }
  std::uint64_t NotBelow(std::int64_t slot) const {
    return not_below_[static_cast<std::size_t>(slot)].load(std::memory_order_relaxed);
  }
  std::uint64_t Above(std::int64_t slot) const { return above_[static_cast<std::size_t>(slot)].load(std::memory_order_relaxed); }
  // The bits of `rows` (those of other rows' cubes clear).
  void Store(std::int64_t slot, std::uint32_t rows, std::uint64_t not_below, std::uint64_t above) {
    const auto s = static_cast<std::size_t>(slot);
    not_below_[s].fetch_or(not_below, std::memory_order_relaxed);
    above_[s].fetch_or(above, std::memory_order_relaxed);
    rows_[s].fetch_or(static_cast<std::uint16_t>(rows), std::memory_order_release);
  }
  std::size_t bytes() const { return (marks_.capacity() + rank_.capacity()) * sizeof(std::uint64_t) + capacity_ * kSlotBytes; }
  static constexpr std::size_t kSlotBytes = 2 * sizeof(std::uint64_t) + sizeof(std::uint16_t);

 private:
  const MinMaxOctree* octree_ = nullptr;
  double iso_ = 0;
  int real_bytes_ = 0;
  std::vector<std::uint64_t> marks_;  // a bit per leaf: whether it has a slot
  std::vector<std::uint64_t> rank_;   // slots before each word of marks_
  std::size_t slots_ = 0, capacity_ = 0, marked_ = 0;
  std::unique_ptr<std::atomic<std::uint64_t>[]> not_below_, above_;
  std::unique_ptr<std::atomic<std::uint16_t>[]> rows_;
};

}  // namespace pcube
