#include "parallel.hpp"

#include <map>
#include <memory>
#include <mutex>

#include <tbb/info.h>

namespace gimbal::detail {

tbb::task_arena& arena_for(std::size_t threads) {
  // "At most n": more threads than the machine runs add nothing, and TBB warns on stderr (the
  // library never prints) when asked for more than it will create.
  const auto machine = static_cast<std::size_t>(tbb::info::default_concurrency());
  const std::size_t count = threads < machine ? threads : machine;
  static std::mutex mutex;
  static std::map<std::size_t, std::unique_ptr<tbb::task_arena>> arenas;
  const std::lock_guard<std::mutex> lock(mutex);
  auto& slot = arenas[count];
  if (!slot) slot = std::make_unique<tbb::task_arena>(static_cast<int>(count));
  return *slot;
}

}  // namespace gimbal::detail
