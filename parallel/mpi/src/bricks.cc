// The k-d split, visibility order, hit cutting and compositing of distributed frames (bricks.h).
#include "pcube/bricks.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace pcube {

BrickSplit::BrickSplit(const IndexBox& cubes, int count, const Vec3& forward) { Build(cubes, std::max(count, 1), forward); }

int BrickSplit::Build(const IndexBox& box, int count, const Vec3& forward) {
  const auto size = box.size();
  const double norm = std::sqrt(forward[0] * forward[0] + forward[1] * forward[1] + forward[2] * forward[2]);
  int axis = -1;
  double best = -1;
  for (int a = 0; a < 3; ++a) {
    if (size[a] < 2) continue;  // a layer of cubes cannot be cut
    const double f = norm > 0 ? forward[a] / norm : 0;
    const double across = static_cast<double>(size[a]) * std::sqrt(std::max(0.0, 1 - f * f));
    if (across > best) axis = a, best = across;
  }
  Node node;
  if (count == 1 || axis < 0) {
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
  const int l = Build(low, low_count, forward);
  const int h = Build(high, count - low_count, forward);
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

namespace {
constexpr std::size_t kHeaderBytes = 4 * sizeof(std::int32_t);
constexpr std::size_t kPixelBytes = 1 + 7 * sizeof(float);

// Where the runs of packed hits of n pixels start: the flags, then t, position and normal.
template <typename Byte>
struct Runs {
  Byte *hit, *t, *position, *normal;
  Runs(Byte* packed, std::size_t n) : hit(packed + kHeaderBytes), t(hit + n), position(t + 4 * n), normal(position + 12 * n) {}
};

// The rectangle of packed hits and its pixel count.
std::size_t PackedRect(const std::uint8_t* bytes, std::int32_t r[4]) {
  std::memcpy(r, bytes, 4 * sizeof(std::int32_t));
  return static_cast<std::size_t>(r[2] - r[0]) * static_cast<std::size_t>(r[3] - r[1]);
}
}  // namespace

void PackHits(const Frame& f, std::vector<std::uint8_t>* bytes) {
  int x0 = f.width, y0 = f.height, x1 = 0, y1 = 0;
  for (int y = 0; y < f.height; ++y)
    for (int x = 0; x < f.width; ++x)
      if (f.hit[static_cast<std::size_t>(y) * f.width + x]) {
        x0 = std::min(x0, x), x1 = std::max(x1, x + 1);
        y0 = std::min(y0, y), y1 = std::max(y1, y + 1);
      }
  if (x1 <= x0) x0 = y0 = x1 = y1 = 0;
  const auto n = static_cast<std::size_t>(x1 - x0) * static_cast<std::size_t>(y1 - y0);
  bytes->resize(kHeaderBytes + n * kPixelBytes);
  const std::int32_t rect[4] = {x0, y0, x1, y1};
  std::memcpy(bytes->data(), rect, sizeof rect);
  const Runs<std::uint8_t> out(bytes->data(), n);
  constexpr float kZero[3] = {0, 0, 0};
  std::size_t i = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x, ++i) {
      const std::size_t p = static_cast<std::size_t>(y) * f.width + x;
      out.hit[i] = f.hit[p];
      // t, position and normal are defined only where hit (render.h): zeros elsewhere.
      std::memcpy(out.t + 4 * i, f.hit[p] ? &f.t[p] : kZero, 4);
      std::memcpy(out.position + 12 * i, f.hit[p] ? &f.position[3 * p] : kZero, 12);
      std::memcpy(out.normal + 12 * i, f.hit[p] ? &f.normal[3 * p] : kZero, 12);
    }
}

Status CheckPackedHits(const PackedHits& h, int width, int height) {
  if (h.size < kHeaderBytes) return Status::Error("brick hits: " + std::to_string(h.size) + " bytes hold no rectangle");
  std::int32_t r[4];
  const std::size_t n = PackedRect(h.bytes, r);
  const bool empty = r[0] == 0 && r[1] == 0 && r[2] == 0 && r[3] == 0;
  if (!empty && !(0 <= r[0] && r[0] < r[2] && r[2] <= width && 0 <= r[1] && r[1] < r[3] && r[3] <= height)) {
    return Status::Error("brick hits: the rectangle lies outside the frame");
  }
  if (h.size != kHeaderBytes + n * kPixelBytes) return Status::Error("brick hits: the size does not match the rectangle");
  return Status();
}

Status CompositeHits(const std::vector<PackedHits>& front_to_back, Frame* f) {
  for (const PackedHits& h : front_to_back) PCUBE_RETURN_IF_ERROR(CheckPackedHits(h, f->width, f->height));
  const std::size_t pixels = static_cast<std::size_t>(f->width) * f->height;
  f->hit.assign(pixels, 0);
  f->t.resize(pixels);
  f->position.resize(3 * pixels);
  f->normal.resize(3 * pixels);
  for (const PackedHits& h : front_to_back) {
    std::int32_t r[4];
    const Runs<const std::uint8_t> in(h.bytes, PackedRect(h.bytes, r));
    std::size_t i = 0;
    for (int y = r[1]; y < r[3]; ++y)
      for (int x = r[0]; x < r[2]; ++x, ++i) {
        const std::size_t p = static_cast<std::size_t>(y) * f->width + x;
        if (f->hit[p] || !in.hit[i]) continue;  // an earlier brick's hit stands
        f->hit[p] = in.hit[i];
        std::memcpy(&f->t[p], in.t + 4 * i, 4);
        std::memcpy(&f->position[3 * p], in.position + 12 * i, 12);
        std::memcpy(&f->normal[3 * p], in.normal + 12 * i, 12);
      }
  }
  return Status();
}

}  // namespace pcube
