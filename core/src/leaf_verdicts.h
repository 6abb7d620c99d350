// The image-order walk's verdicts on the cubes of bricked leaves (internal to the renderer): for
// each leaf of ≤ 64 cubes that a frame's rays enter, one bit per cube whose control net may hold
// the isovalue, found once per frame (LeafBlock) instead of once per ray and shared by all
// tiles. A leaf's word is a pure function of the leaf and the isovalue, so tiles that find it at
// the same time store the same bits: relaxed atomics, with the flag published after the word.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>

namespace pcube {

class LeafVerdicts {
 public:
  // Every leaf unknown, for a frame over `leaves` leaves.
  void Reset(std::size_t leaves) {
    if (leaves > capacity_) {
      live_ = std::make_unique<std::atomic<std::uint64_t>[]>(leaves);
      known_ = std::make_unique<std::atomic<std::uint8_t>[]>(leaves);
      capacity_ = leaves;
    }
    for (std::size_t i = 0; i < leaves; ++i) known_[i].store(0, std::memory_order_relaxed);
  }
  bool Find(std::size_t leaf, std::uint64_t* live) const {
    if (known_[leaf].load(std::memory_order_acquire) == 0) return false;
    *live = live_[leaf].load(std::memory_order_relaxed);
    return true;
  }
  void Store(std::size_t leaf, std::uint64_t live) {
    live_[leaf].store(live, std::memory_order_relaxed);
    known_[leaf].store(1, std::memory_order_release);
  }
  std::size_t bytes() const { return capacity_ * (sizeof(std::uint64_t) + 1); }

 private:
  std::size_t capacity_ = 0;
  std::unique_ptr<std::atomic<std::uint64_t>[]> live_;
  std::unique_ptr<std::atomic<std::uint8_t>[]> known_;
};

}  // namespace pcube
