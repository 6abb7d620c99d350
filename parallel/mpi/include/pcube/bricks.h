// Sort-last distribution of a frame (pcube_mpi): the grid's cubes cut into bricks by a k-d
// split, the bricks' visibility order for a view, each brick's hits packed (the rectangle of its
// frame that holds them), and the bricks' hits composited into one frame. No MPI here (the exchange is mpi_frame.h), so that
// the split and the composite are tested in one process.
//
// Why the composite is exact (core/include/pcube/brick.h): a brick's frame holds, per pixel,
// the first hit the whole grid's frame finds among the brick's cubes. Bricks are convex and
// disjoint, so every ray meets them in an order that the k-d tree gives for the whole view
// (at each split, the side the rays come from first), and all of an earlier brick's cubes
// along a ray lie before any of a later one's. The first brick in that order with a hit on a
// pixel so holds the smallest t, and the whole frame's hit: the same pixel bit for bit, even
// where a hit lies on the face two bricks share (there the two t may differ in the last bit,
// and the order, fixed by the view, picks the one the single-process walk picks).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "pcube/brick.h"
#include "pcube/camera.h"
#include "pcube/render.h"

namespace pcube {

// A k-d split of a box of cubes into `count` bricks balanced by cube count (not by the cubes
// that can hold an isovalue: the split is made before any sample is read, and does not change
// with the isovalue). Each node splits the axis of its box that spans the most of the image —
// its length times √(1 − f²), f the axis' component of the unit view direction `forward` (zero:
// no view, the longest axis), the first of equal ones — at the cube that gives its two sides cube
// counts in the ratio of the bricks they hold, ⌊n/2⌋ to ⌈n/2⌉. Bricks that cut the image share
// a frame's work; bricks stacked along the view would each walk all of it. A box too thin to
// split further along every axis holds fewer bricks (bricks().size() says how many there are).
class BrickSplit {
 public:
  BrickSplit(const IndexBox& cubes, int count, const Vec3& forward = {0, 0, 0});
  const std::vector<IndexBox>& bricks() const { return bricks_; }
  // The bricks' indices front to back for `view`: at each split, first the side every ray of the
  // view comes from (orthographic: the direction's sign on its axis; perspective: the eye's side
  // of the plane). `offset` is the filter's CubeCentreOffset (the planes lie at cube faces).
  std::vector<int> VisibilityOrder(const View& view, double offset) const;

 private:
  struct Node {
    int axis = -1;        // -1: a leaf, holding brick `brick`
    std::int64_t at = 0;  // split: cubes below `at` go to `low`
    int low = -1, high = -1, brick = -1;
  };
  int Build(const IndexBox& box, int count, const Vec3& forward);
  std::vector<IndexBox> bricks_;
  std::vector<Node> nodes_;
};

// A brick's hits as sent to rank 0: the bounding rectangle of its frame's hit pixels (4 int32:
// x0, y0, x1, y1, half-open; all zero when nothing was hit), then for each pixel of the
// rectangle, row by row, the hit flag, and then t, position and normal (7 floats; zeros where
// nothing was hit), little-endian as on every platform pcube runs on: 29 bytes a pixel. Written
// into *bytes, whose capacity is kept from frame to frame.
void PackHits(const Frame& frame, std::vector<std::uint8_t>* bytes);
// A brick's packed hits: where they lie, for a frame of width × height; fails for bytes that are
// not PackHits' of such a frame.
struct PackedHits {
  const std::uint8_t* bytes = nullptr;
  std::size_t size = 0;
};
Status CheckPackedHits(const PackedHits& hits, int width, int height);
// Composites the bricks' packed hits into `frame` (its size and view set; hit cleared here): per
// pixel the hit of the first of `front_to_back` that has one. Checks each first
// (CheckPackedHits). Shade it afterwards (ShadeFrame).
Status CompositeHits(const std::vector<PackedHits>& front_to_back, Frame* frame);

}  // namespace pcube
