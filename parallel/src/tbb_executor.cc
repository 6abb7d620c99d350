// oneTBB tile executor: one task per tile in an arena of the requested concurrency; each task
// uses the scratch slot of its arena thread, so the hot path takes no locks.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include "pcube/parallel.h"
#include "thread_executor.h"

namespace pcube {
namespace {

class TbbExecutor final : public TileExecutor {
 public:
  // The global_control caps oneTBB's workers at `threads` while this executor lives (process-
  // wide, which a program embedding pcube alongside its own oneTBB work should know): without
  // the cap, oneTBB's workers beyond the arena's compete with it for the cores (the
  // Alternating/threads rows of pcube_bench measure the speedup).
  explicit TbbExecutor(int threads)
      : control_(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads)),
        arena_(threads),
        threads_(threads) {}
  int Slots() const override { return threads_; }
  void Run(int tiles, const std::function<void(int, int)>& body) override {
    arena_.execute([&] {
      tbb::parallel_for(
          tbb::blocked_range<int>(0, tiles, 1),
          [&](const tbb::blocked_range<int>& r) {
            const int slot = tbb::this_task_arena::current_thread_index();
            for (int t = r.begin(); t != r.end(); ++t) body(t, slot);
          },
          tbb::simple_partitioner());
    });
  }

 private:
  tbb::global_control control_;
  tbb::task_arena arena_;
  int threads_;
};

}  // namespace

int DefaultThreadCount() { return tbb::this_task_arena::max_concurrency(); }

std::unique_ptr<TileExecutor> MakeTileExecutor(int threads) {
  if (threads <= 0) threads = DefaultThreadCount();
  if (threads == 1) return MakeSerialExecutor();
#ifdef PCUBE_THREADS_BACKEND
  return MakeThreadExecutor(threads);  // sanitizer builds: see thread_executor.cc
#else
  return std::make_unique<TbbExecutor>(threads);
#endif
}

}  // namespace pcube
