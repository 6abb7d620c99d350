// Clipping: the region a frame keeps (internal to the renderer), in index space — the clip box,
// the positive sides of the clip planes and, for a perspective camera, the depths t ≥ near. It
// is convex, so each ray keeps one interval of t, and a box of the octree is either outside it,
// inside it away from every cutting surface, or cut.
#pragma once

#include "pcube/camera.h"

namespace pcube {

// An axis-aligned box in index coordinates.
struct Box {
  Vec3 lo{}, hi{};
};

// What the frame keeps; Cuts() is false for an orthographic frame without clipping (every test
// below is then trivially passed, and the walk skips them).
class KeptRegion {
 public:
  explicit KeptRegion(const View& view);
  bool Cuts() const { return cuts_; }
  // The ray o + t·d's kept t, narrowed into [*t0, *t1]; false when nothing is left.
  bool Narrow(const Vec3& o, const Vec3& d, double* t0, double* t1) const;
  // Whether no point of the box is kept.
  bool Outside(const Box& b) const;
  // Whether a cutting surface (a face of the clip box, a plane, the near plane) reaches the box:
  // rays may then start inside it, so a box wholly above the isovalue must still be walked.
  bool Touches(const Box& b) const;

  // Where the ray o + t·d enters the kept part of the domain box `domain`, and through which
  // surface: 2 + axis for a face of the domain or the clip box ⊥ that axis, 5 the near plane,
  // 6 + i clip plane i (Frame::hit's cap values); *scale turns a distance in t into one in
  // voxels along the surface's normal.
  void Entry(const Vec3& o, const Vec3& d, const Box& domain, double* t, int* surface, double* scale) const;

 private:
  const View& view_;
  bool cuts_ = false;
  // Perspective: the depth t of an index point p is forward_index_·p + depth_offset_.
  Vec3 forward_index_{};
  double depth_offset_ = 0;
};

}  // namespace pcube
