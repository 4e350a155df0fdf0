#pragma once
// The host's memory latency as a benchmark sees it: the time of one dependent load (a pointer
// chase) through working sets of growing size. A rate of a large system means little without
// it: on this shared VM the same 120,000-disk shock (its positions alone 3.8 MB, touched at
// random) ran 4.4x the headline's time on 2026-12-24 and 4.35-7.72x on 2026-12-25 (46 pairs),
// when its time followed the latency through 16 MiB (correlation 0.80): 33.6 s where that was
// under 150 ns (the last-level cache serving part of it), 50.5 s where it was as slow as
// through 64 MiB (150-230 ns: the cache was not serving this VM). Printed by `make bench` and
// `bench_engine --memory` beside the rates, with a second line: independent chases at once
// (probe_parallelism), how many misses the core keeps in flight.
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

// `bytes` of 64-byte lines linked in one random cycle through all of them (Sattolo's shuffle),
// on huge pages like the engine's arrays so the TLB does not count; `order` is the cycle's
// sequence of lines, and the untimed lap that checks it ends at line 0, order[end].
struct alignas(64) ChaseLine {
  std::uint64_t next;
  unsigned char pad[56];
};
struct ChaseCycle {
  HugeVector<ChaseLine> lines;
  std::vector<std::uint32_t> order;
  std::size_t end = 0;
};
inline ChaseCycle chase_cycle(std::size_t bytes, std::uint64_t seed) {
  const std::size_t n = std::max<std::size_t>(bytes / sizeof(ChaseLine), 2);
  ChaseCycle c{HugeVector<ChaseLine>(n), std::vector<std::uint32_t>(n)};
  for (std::size_t k = 0; k < n; ++k) c.order[k] = static_cast<std::uint32_t>(k);
  Rng rng(seed);
  for (std::size_t k = n - 1; k > 0; --k) std::swap(c.order[k], c.order[rng.below(k)]);
  for (std::size_t k = 0; k < n; ++k) {
    c.lines[c.order[k]].next = c.order[(k + 1) % n];
    if (c.order[k] == 0) c.end = k;
  }
  std::uint64_t p = c.lines[0].next;
  std::size_t lap = 1;
  for (; p != 0; ++lap) p = c.lines[p].next;
  if (lap != n) throw std::logic_error("memory probe: the chase is not one cycle");
  return c;
}

// K chases at once through the cycle, started K equal arcs apart (they never meet), the first
// where the untimed lap ended (so the first timed loads go to the lines it touched longest
// ago): `loads` timed loads in all. Returns the time per load; with K = 1 that is the latency,
// with more it shows how many misses the core keeps in flight.
template <std::size_t K>
double chase_ns_per_load(const ChaseCycle& c, std::size_t loads) {
  const std::size_t n = c.lines.size();
  std::uint64_t p[K];
  for (std::size_t k = 0; k < K; ++k) p[k] = c.order[(c.end + k * n / K) % n];
  const auto t0 = std::chrono::steady_clock::now();
  for (std::size_t r = 0; r < loads / K; ++r)
    for (std::size_t k = 0; k < K; ++k) p[k] = c.lines[p[k]].next;
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (std::size_t k = 0; k < K; ++k) asm volatile("" : : "r"(p[k]));  // the ends are used
  return 1e9 * s / static_cast<double>(loads / K * K);
}

// One chase through `bytes`: the latency of a dependent load there.
inline MemoryLatency chase(std::size_t bytes, std::size_t loads, std::uint64_t seed = 1) {
  const ChaseCycle c = chase_cycle(bytes, seed);
  return {c.lines.size() * sizeof(ChaseLine), chase_ns_per_load<1>(c, loads)};
}

// The latencies at 1, 4, 16 and 64 MiB (about 1.5 s on a host whose cache does not serve).
inline std::vector<MemoryLatency> probe_memory() {
  std::vector<MemoryLatency> out;
  for (const std::size_t mib : {1, 4, 16, 64}) out.push_back(chase(mib << 20, 2'000'000));
  return out;
}

// Misses in flight: 1, 4, 8, 16 and 32 independent chases through 64 MiB (beyond any cache this VM
// gets), the time per load of each (about 0.8 s). The one chase is timed again here, on the
// same cycle as the others, so the ratios are of one cycle's numbers. An event of a large system
// issues some 40 prefetches and loads to lines beyond the L2; where 16 chases take a sixteenth of
// one chase's time per load, the core keeps them all in flight.
struct MemoryParallelism {
  std::size_t chases = 0;
  double ns_per_load = 0;
};
inline std::vector<MemoryParallelism> probe_parallelism() {
  const ChaseCycle c = chase_cycle(std::size_t{64} << 20, 2);
  const std::size_t loads = 2'000'000;
  return {{1, chase_ns_per_load<1>(c, loads)},
          {4, chase_ns_per_load<4>(c, loads)},
          {8, chase_ns_per_load<8>(c, loads)},
          {16, chase_ns_per_load<16>(c, loads)},
          {32, chase_ns_per_load<32>(c, loads)}};
}

}  // namespace hardshock::bench
