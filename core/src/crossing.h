// Crossing: the first crossing τ of each queued pair's ray with the isosurface (internal to the
// renderer). With exact roots (Bernstein subdivision) or the paper's sampling of C_n, each cube
// turns its pairs into C_n and the roots are found for the whole batch in one kernel call; the
// direct crossing (eq. 1b sampled at the ray's points) and the Bernstein-bound skip need the
// cube's own S, so they run per cube and their batch is written after every cube.
#pragma once

#include <cstddef>

#include "pcube/render.h"
#include "frame_context.h"
#include "frame_scratch.h"

namespace pcube {

template <typename T>
class PairCrossings {
 public:
  explicit PairCrossings(const FrameContext<T>& ctx);

  // The part of the crossings that needs the cube: its n pairs, the last ones of the slot's
  // batch, from the batch's last cube's S and the rays in the slot's per-cube buffers.
  void Cube(std::size_t n, Scratch<T>& sc, FrameStats& st) const;
  // Whether the crossings wait for a full batch (Flush); otherwise Cube found them.
  bool Batched() const { return batched_; }
  // The roots of the batch's C_n (when Batched()).
  void Flush(PairBatch<T>& b) const;

 private:
  void BoundedSampledCrossings(const T* s, std::size_t n, Scratch<T>& sc, T* tau, FrameStats& st) const;
  void Polynomials(const T* s, std::size_t n, const Scratch<T>& sc, T* c) const;

  const FrameContext<T>& ctx_;
  bool bound_skip_ = false;  // sampled roots: the Bernstein bound decides pairs first
  bool batched_ = false;
};

}  // namespace pcube
