#pragma once
// The host's memory latency as a benchmark sees it: the time of one dependent load (a pointer
// chase) through working sets of growing size. A rate of a large system means little without
// it: on this shared VM the same 120,000-disk shock (its positions alone 3.8 MB, touched at
// random) ran 4.4x the headline's time on 2026-12-24 and 4.35-7.72x on 2026-12-25 (46 pairs),
// when its time followed the latency through 16 MiB (correlation 0.80): 33.6 s where that was
// under 150 ns (the last-level cache serving part of it), 50.5 s where it was as slow as
// through 64 MiB (150-230 ns: the cache was not serving this VM). Printed by `make bench` and
// `bench_engine --memory` beside the rates.
#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <utility>
#include <vector>

#include "engine/huge_pages.hpp"
#include "engine/rng.hpp"

namespace hardshock::bench {

struct MemoryLatency {
  std::size_t bytes = 0;
  double ns_per_load = 0;
};

// One chase through `bytes` of 64-byte lines, every line visited once per lap in a random order
// (Sattolo's shuffle: one cycle through all lines), on huge pages like the engine's arrays so
// the TLB does not count. `loads` timed loads after one untimed lap.
inline MemoryLatency chase(std::size_t bytes, std::size_t loads, std::uint64_t seed = 1) {
  struct alignas(64) Line {
    std::uint64_t next;
    unsigned char pad[56];
  };
  const std::size_t n = std::max<std::size_t>(bytes / sizeof(Line), 2);
  HugeVector<Line> lines(n);
  std::vector<std::uint32_t> order(n);
  for (std::size_t k = 0; k < n; ++k) order[k] = static_cast<std::uint32_t>(k);
  Rng rng(seed);
  for (std::size_t k = n - 1; k > 0; --k) std::swap(order[k], order[rng.below(k)]);
  for (std::size_t k = 0; k < n; ++k) lines[order[k]].next = order[(k + 1) % n];
  std::uint64_t p = lines[0].next;
  std::size_t lap = 1;
  for (; p != 0; ++lap) p = lines[p].next;
  if (lap != n) throw std::logic_error("memory probe: the chase is not one cycle");
  const auto t0 = std::chrono::steady_clock::now();
  for (std::size_t k = 0; k < loads; ++k) p = lines[p].next;
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  asm volatile("" : : "r"(p));  // the chase's end is used: it cannot be dropped
  return {n * sizeof(Line), 1e9 * s / static_cast<double>(loads)};
}

// The latencies at 1, 4, 16 and 64 MiB (about 1.5 s on a host whose cache does not serve).
inline std::vector<MemoryLatency> probe_memory() {
  std::vector<MemoryLatency> out;
  for (const std::size_t mib : {1, 4, 16, 64}) out.push_back(chase(mib << 20, 2'000'000));
  return out;
}

}  // namespace hardshock::bench
