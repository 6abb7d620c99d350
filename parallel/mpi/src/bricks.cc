// The k-d split, visibility order, hit cutting and compositing of distributed frames (bricks.h).
#include "pcube/bricks.h"

#include <algorithm>
#include <cstring>

namespace pcube {

BrickSplit::BrickSplit(const IndexBox& cubes, int count) { Build(cubes, std::max(count, 1)); }

int BrickSplit::Build(const IndexBox& box, int count) {
  const auto size = box.size();
  int axis = 0;
  for (int a = 1; a < 3; ++a)
    if (size[a] > size[axis]) axis = a;
  Node node;
  if (count == 1 || size[axis] < 2) {
    node.brick = static_cast<int>(bricks_.size());
    bricks_.push_back(box);
    nodes_.push_back(node);
    return static_cast<int>(nodes_.size()) - 1;
  }
  const int low_count = count / 2;
  // The low side's cubes in the ratio of its bricks, at least one layer on each side.
  const std::int64_t cut = std::clamp<std::int64_t>(size[axis] * low_count / count, 1, size[axis] - 1);
  node.axis = axis;
  node.at = box.lo[axis] + cut;
  const int index = static_cast<int>(nodes_.size());
  nodes_.push_back(node);
  IndexBox low = box, high = box;
  low.hi[axis] = node.at;
  high.lo[axis] = node.at;
  const int l = Build(low, low_count);
  const int h = Build(high, count - low_count);
  nodes_[static_cast<std::size_t>(index)].low = l;
  nodes_[static_cast<std::size_t>(index)].high = h;
  return index;
}

std::vector<int> BrickSplit::VisibilityOrder(const View& view, double offset) const {
  std::vector<int> order;
  std::vector<int> stack{0};
  while (!stack.empty()) {
    const Node& n = nodes_[static_cast<std::size_t>(stack.back())];
    stack.pop_back();
    if (n.axis < 0) {
      order.push_back(n.brick);
      continue;
    }
    // The plane between the sides: the faces of cubes at-1 and at, in index coordinates.
    const double plane = static_cast<double>(n.at) + offset - 0.5;
    const bool low_first = view.perspective() ? view.origin[n.axis] < plane : view.dir[n.axis] >= 0;
    stack.push_back(low_first ? n.high : n.low);  // popped second
    stack.push_back(low_first ? n.low : n.high);
  }
  return order;
}

BrickHits CutHits(const Frame& f) {
  BrickHits h;
  int x0 = f.width, y0 = f.height, x1 = 0, y1 = 0;
  for (int y = 0; y < f.height; ++y)
    for (int x = 0; x < f.width; ++x)
      if (f.hit[static_cast<std::size_t>(y) * f.width + x]) {
        x0 = std::min(x0, x), x1 = std::max(x1, x + 1);
        y0 = std::min(y0, y), y1 = std::max(y1, y + 1);
      }
  if (x1 <= x0) return h;
  h.x0 = x0, h.y0 = y0, h.x1 = x1, h.y1 = y1;
  const auto n = static_cast<std::size_t>(h.pixels());
  h.hit.resize(n);
  h.t.resize(n);
  h.position.resize(3 * n);
  h.normal.resize(3 * n);
  std::size_t i = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x, ++i) {
      const std::size_t p = static_cast<std::size_t>(y) * f.width + x;
      h.hit[i] = f.hit[p];
      if (!f.hit[p]) continue;  // t, position and normal are defined only where hit (render.h)
      h.t[i] = f.t[p];
      for (int c = 0; c < 3; ++c) h.position[3 * i + c] = f.position[3 * p + c], h.normal[3 * i + c] = f.normal[3 * p + c];
    }
  return h;
}

namespace {
constexpr std::size_t kHeaderBytes = 4 * sizeof(std::int32_t);
constexpr std::size_t kPixelBytes = 1 + 7 * sizeof(float);
}  // namespace

std::vector<std::uint8_t> PackHits(const BrickHits& h) {
  const auto n = static_cast<std::size_t>(h.pixels());
  std::vector<std::uint8_t> b(kHeaderBytes + n * kPixelBytes);
  const std::int32_t rect[4] = {h.x0, h.y0, h.x1, h.y1};
  std::memcpy(b.data(), rect, sizeof rect);
  std::uint8_t* p = b.data() + kHeaderBytes;
  std::memcpy(p, h.hit.data(), n);
  std::memcpy(p + n, h.t.data(), 4 * n);
  std::memcpy(p + 5 * n, h.position.data(), 12 * n);
  std::memcpy(p + 17 * n, h.normal.data(), 12 * n);
  return b;
}

Result<BrickHits> UnpackHits(const std::uint8_t* bytes, std::size_t size, int width, int height) {
  if (size < kHeaderBytes) return Status::Error("brick hits: " + std::to_string(size) + " bytes hold no rectangle");
  std::int32_t r[4];
  std::memcpy(r, bytes, sizeof r);
  BrickHits h;
  const bool empty = r[0] == 0 && r[1] == 0 && r[2] == 0 && r[3] == 0;
  if (!empty && !(0 <= r[0] && r[0] < r[2] && r[2] <= width && 0 <= r[1] && r[1] < r[3] && r[3] <= height)) {
    return Status::Error("brick hits: the rectangle lies outside the frame");
  }
  h.x0 = r[0], h.y0 = r[1], h.x1 = r[2], h.y1 = r[3];
  const auto n = static_cast<std::size_t>(h.pixels());
  if (size != kHeaderBytes + n * kPixelBytes) return Status::Error("brick hits: the size does not match the rectangle");
  const std::uint8_t* p = bytes + kHeaderBytes;
  h.hit.assign(p, p + n);
  h.t.resize(n);
  h.position.resize(3 * n);
  h.normal.resize(3 * n);
  std::memcpy(h.t.data(), p + n, 4 * n);
  std::memcpy(h.position.data(), p + 5 * n, 12 * n);
  std::memcpy(h.normal.data(), p + 17 * n, 12 * n);
  return h;
}

void CompositeHits(const std::vector<const BrickHits*>& front_to_back, Frame* f) {
  const std::size_t pixels = static_cast<std::size_t>(f->width) * f->height;
  f->hit.assign(pixels, 0);
  f->t.resize(pixels);
  f->position.resize(3 * pixels);
  f->normal.resize(3 * pixels);
  for (const BrickHits* h : front_to_back) {
    std::size_t i = 0;
    for (int y = h->y0; y < h->y1; ++y)
      for (int x = h->x0; x < h->x1; ++x, ++i) {
        const std::size_t p = static_cast<std::size_t>(y) * f->width + x;
        if (f->hit[p] || !h->hit[i]) continue;  // an earlier brick's hit stands
        f->hit[p] = h->hit[i];
        f->t[p] = h->t[i];
        for (int c = 0; c < 3; ++c) f->position[3 * p + c] = h->position[3 * i + c], f->normal[3 * p + c] = h->normal[3 * i + c];
      }
  }
}

}  // namespace pcube
