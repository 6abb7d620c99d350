// Clipping: the region a frame keeps (internal to the renderer), in index space — the clip box,
// the positive sides of the clip planes and, for a perspective camera, the depths t ≥ near. It
// is convex, so each ray keeps one interval of t, and a box of the octree is either outside it,
// inside it away from every cutting surface, or cut.
#pragma once

#include <array>
#include <cstdint>

#include "pcube/camera.h"
#include "pcube/filter.h"

namespace pcube {

// An axis-aligned box in index coordinates.
struct Box {
  Vec3 lo{}, hi{};
};
// The filter's domain of a grid of `dims` samples (filter.h's DomainLow/DomainHigh per axis).
Box DomainBox(Filter filter, const std::array<std::int64_t, 3>& dims);

// What the frame keeps of the domain. Cuts() is false where nothing is cut off it (no clipping,
// and a perspective eye in front of it all with the near depth at or before its nearest point):
// every test below is then passed, and the stages skip them.
class KeptRegion {
 public:
  KeptRegion(const View& view, const Box& domain);
  bool Cuts() const { return cuts_; }
  // The ray o + t·d's kept t, narrowed into [*t0, *t1]; false when nothing is left.
  bool Narrow(const Vec3& o, const Vec3& d, double* t0, double* t1) const;
  // Whether no point of the box is kept.
  bool Outside(const Box& b) const;
  // Whether a cutting surface (a face of the clip box, a plane, the near plane) reaches the box:
  // rays may then start inside it, so a box wholly above the isovalue must still be walked.
  bool Touches(const Box& b) const;

  // Where the ray o + t·d enters the kept part of the domain, and through which
  // surface: 2 + axis for a face of the domain or the clip box ⊥ that axis, 5 the near plane,
  // 6 + i clip plane i (Frame::hit's cap values); *scale turns a distance in t into one in
  // voxels along the surface's normal.
  void Entry(const Vec3& o, const Vec3& d, double* t, int* surface, double* scale) const;

 private:
  const View& view_;
  Box domain_;
  bool cuts_ = false;
  bool has_box_ = false;  // a clip box was given (else its slabs are skipped)
  // Perspective: the depth t of an index point p is forward_index_·p + depth_offset_.
  Vec3 forward_index_{};
  double depth_offset_ = 0;
};

}  // namespace pcube
