// std::thread tile executor: the backend of sanitizer builds. Debian's libtbb is not built with
// ThreadSanitizer, so TSan cannot see oneTBB's own synchronization and reports its task objects
// as races; with plain threads (whose start and join TSan intercepts) it checks what matters —
// pcube's frame buffers, scratch slots and statistics under real concurrency. Same contract as
// the oneTBB executor: tiles handed out by a shared counter, slot = the thread's index.
#include <atomic>
#include <thread>
#include <vector>

#include "thread_executor.h"

namespace pcube {
namespace {

class ThreadExecutor final : public TileExecutor {
 public:
  explicit ThreadExecutor(int threads) : threads_(threads) {}
  int Slots() const override { return threads_; }
  void Run(int tiles, const std::function<void(int, int)>& body) override {
    std::atomic<int> next{0};
    auto worker = [&](int slot) {
      for (int t = next.fetch_add(1); t < tiles; t = next.fetch_add(1)) body(t, slot);
    };
    std::vector<std::thread> pool;
    for (int slot = 1; slot < threads_; ++slot) pool.emplace_back(worker, slot);
    worker(0);
    for (auto& th : pool) th.join();
  }

 private:
  int threads_;
};

}  // namespace

std::unique_ptr<TileExecutor> MakeThreadExecutor(int threads) { return std::make_unique<ThreadExecutor>(threads); }

}  // namespace pcube
