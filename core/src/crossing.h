// Crossing: the first crossing τ of each queued pair's ray with the isosurface (internal to the
// renderer). With exact roots (Bernstein subdivision) or the paper's sampling of C_n, the roots
// are found for the whole batch in one kernel call; before it, with C_n from the rays' segments
// (exact rays, the default), the batch's S in one call (its cubes as the vector lanes) and its
// pairs' C_n in another (each pair reading its cube's lane) — with exact roots the same call as
// the roots (ExactCrossingsInLanes: C_n stays in the kernel's lanes); with the quantized rays'
// K tables each cube forms its S and its pairs' C_n as it is queued. The direct crossing (eq. 1b sampled
// at the ray's points) and the Bernstein-bound skip need the cube's own S, so they run per cube
// and their batch is written after every cube. A cube's S is left in its lane of the batch for
// the hits' normals either way.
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

  // The part of the crossings done per cube (nothing where S and C wait for the batch): its n
  // pairs, the last ones of the slot's batch, from the batch's last cube's support, the pairs'
  // segments and the slot's per-cube K tables.
  void Cube(std::size_t n, Scratch<T>& sc, FrameStats& st) const {
    if (!in_lanes_) PerCube(n, sc, st);  // inline: on every cube's path, mostly nothing to do
  }
  // Whether the crossings wait for a full batch (Flush); otherwise Cube found them.
  bool Batched() const { return batched_; }
  // The batch's S and C_n where they wait for it, then the roots of its C_n (when Batched()).
  void Flush(PairBatch<T>& b) const;

 private:
  void PerCube(std::size_t n, Scratch<T>& sc, FrameStats& st) const;
  void BoundedSampledCrossings(const T* s, std::size_t n, Scratch<T>& sc, const Segment<T>* seg, T* tau, FrameStats& st) const;
  void Polynomials(const T* s, std::size_t n, const Scratch<T>& sc, const Segment<T>* seg, T* c) const;

  const FrameContext<T>& ctx_;
  bool bound_skip_ = false;  // sampled roots: the Bernstein bound decides pairs first
  bool batched_ = false;
  bool k_tables_ = false;  // quantized rays, polynomial crossing: C_n from the rays' K tables
  bool in_lanes_ = false;  // batched, C_n from segments: S and C_n per batch (Flush)
};

}  // namespace pcube
