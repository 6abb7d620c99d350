// Tile scheduling with oneTBB: the only layer that includes TBB. A TbbExecutor runs the tiles
// of a frame as tasks on a task arena of the requested size.
#pragma once

#include <memory>

#include "pcube/render.h"

namespace pcube {

// Hardware threads available to this process (TBB's default concurrency).
int DefaultThreadCount();

// threads ≤ 0 means all cores. threads == 1 gives the serial executor (no TBB involved). While a
// oneTBB executor lives it caps oneTBB's workers process-wide at `threads` (tbb::global_control).
std::unique_ptr<TileExecutor> MakeTileExecutor(int threads);

}  // namespace pcube
