// Internal: splitting a batch over threads on a fixed grid. The body is the serial kernel on a
// subrange (as in oneTBB's seismic example); chunk boundaries do not depend on the thread count.
// Every kernel is also lane-independent, so results are bit-identical for any split.
#pragma once

#include <cstddef>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "gimbal/exec.hpp"

namespace gimbal::detail {

// Elements per chunk: a multiple of every target's vector width, large enough that a chunk costs
// much more than scheduling it.
inline constexpr std::size_t chunk_elements = 8192;

// A task arena with at most `threads` threads, made once per distinct count and kept.
tbb::task_arena& arena_for(std::size_t threads);

// Calls body(begin, end) over [0, n): serially below `serial_below` elements or with one thread,
// otherwise in parallel over chunks of `chunk_elements`. Exceptions from body reach the caller.
template <class Body>
void for_each_chunk(std::size_t n, const exec& options, std::size_t serial_below, const Body& body) {
  if (n == 0) return;
  if (options.threads == 1 || n < serial_below || n <= chunk_elements) {
    body(std::size_t{0}, n);
    return;
  }
  const std::size_t chunks = (n + chunk_elements - 1) / chunk_elements;
  auto run = [&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, chunks, 1), [&](const tbb::blocked_range<std::size_t>& r) {
      const std::size_t begin = r.begin() * chunk_elements;
      const std::size_t end = r.end() * chunk_elements < n ? r.end() * chunk_elements : n;
      body(begin, end);
    });
  };
  if (options.threads == 0) run();
  else arena_for(options.threads).execute(run);
}

}  // namespace gimbal::detail
