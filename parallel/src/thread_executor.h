// Internal: the std::thread executor (see thread_executor.cc).
#pragma once

#include <memory>

#include "pcube/render.h"

namespace pcube {
std::unique_ptr<TileExecutor> MakeThreadExecutor(int threads);
}  // namespace pcube
