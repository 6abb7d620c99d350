// GatherSupport (filter.h) for the renderer's 8-bit volumes (internal to the renderer).
#pragma once

#include <cstdint>

#include "pcube/filter.h"
#include "pcube/volume.h"

namespace pcube {

// A cube's support as GatherSupport gives it straight into a batch's lane (kernel.h's "in
// lanes": value a at lane[a · kCubeLanes]), without a copy through the cube's own array.
template <typename T>
void GatherSupportInLane(const Volume& v, Filter f, std::int64_t ci, std::int64_t cj, std::int64_t ck, double iso, T* lane);
// Both for an 8-bit volume, each sample's P - iso looked up in `values` (its 256 values,
// FrameContext::byte_values) instead of converted.
template <typename T>
void GatherByteSupport(const Volume& v, Filter f, std::int64_t ci, std::int64_t cj, std::int64_t ck, const T* values, T* out);
template <typename T>
void GatherByteSupportInLane(const Volume& v, Filter f, std::int64_t ci, std::int64_t cj, std::int64_t ck, const T* values, T* lane);

}  // namespace pcube
