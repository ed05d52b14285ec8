#include "parallel.hpp"

#include <map>
#include <memory>
#include <mutex>

namespace gimbal::detail {

tbb::task_arena& arena_for(std::size_t threads) {
  static std::mutex mutex;
  static std::map<std::size_t, std::unique_ptr<tbb::task_arena>> arenas;
  const std::lock_guard<std::mutex> lock(mutex);
  auto& slot = arenas[threads];
  if (!slot) {
    const int max_threads = threads > 4096 ? 4096 : static_cast<int>(threads);
    slot = std::make_unique<tbb::task_arena>(max_threads);
  }
  return *slot;
}

}  // namespace gimbal::detail
