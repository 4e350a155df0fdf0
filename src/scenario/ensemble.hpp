#pragma once
// Runs independent realizations on a pool of threads. Results come back in realization order,
// so everything reduced from them is bit-identical whatever the number of threads; partial
// ensembles (job-array parts, MPI ranks) keep their per-realization lists in index order.
#include <algorithm>
#include <atomic>
#include <cstdint>
#include <exception>
#include <mutex>
#include <numeric>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "observe/progress.hpp"

namespace hardshock {

/// Runs one(k) for k in [first, end) on `jobs` threads and hands each result to `fold` in
/// realization order as soon as all earlier ones are folded, so only the out-of-order window is
/// held in memory. The first exception stops the pool and is rethrown.
template <class Result, class F, class Fold>
void run_ensemble_ordered(std::int64_t first, std::int64_t end, unsigned jobs, F&& one,
                          Fold&& fold) {
  const std::int64_t count = end - first;
  std::vector<std::optional<Result>> pending(static_cast<std::size_t>(count));
  std::int64_t next_fold = 0;
  std::atomic<std::int64_t> next{0};
  std::exception_ptr error;
  std::mutex m;
  auto worker = [&] {
    for (;;) {
      const std::int64_t k = next.fetch_add(1);
      if (k >= count) return;
      try {
        Result r = one(first + k);
        ProgressBoard::instance().realization_done();
        std::lock_guard lock(m);
        pending[static_cast<std::size_t>(k)] = std::move(r);
        while (next_fold < count && pending[static_cast<std::size_t>(next_fold)]) {
          fold(std::move(*pending[static_cast<std::size_t>(next_fold)]));
          pending[static_cast<std::size_t>(next_fold)].reset();
          ++next_fold;
        }
      } catch (...) {
        std::lock_guard lock(m);
        if (!error) error = std::current_exception();
        next = count;
      }
    }
  };
  const unsigned n = std::max(
      1u, std::min<unsigned>(jobs, static_cast<unsigned>(std::max<std::int64_t>(1, count))));
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < n; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

/// Merging the per-realization lists of two partial ensembles: the order that sorts the indices
/// `mine` followed by `theirs` (which it becomes); throws std::runtime_error for an index in both.
inline std::vector<std::size_t> merge_index(std::vector<std::int64_t>& mine,
                                            const std::vector<std::int64_t>& theirs) {
  std::vector<std::int64_t> all = mine;
  all.insert(all.end(), theirs.begin(), theirs.end());
  std::vector<std::size_t> order(all.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return all[a] < all[b]; });
  for (std::size_t q = 1; q < order.size(); ++q)
    if (all[order[q]] == all[order[q - 1]])
      throw std::runtime_error("merge: realization " + std::to_string(all[order[q]]) +
                               " appears twice");
  mine.clear();
  for (std::size_t q : order) mine.push_back(all[q]);
  return order;
}

/// One per-realization list of a merge: `mine` followed by `theirs`, in merge_index's order.
template <class T>
void merge_in_order(std::vector<T>& mine, std::vector<T>&& theirs,
                    const std::vector<std::size_t>& order) {
  std::vector<T> cat = std::move(mine);
  cat.insert(cat.end(), std::make_move_iterator(theirs.begin()),
             std::make_move_iterator(theirs.end()));
  mine.clear();
  for (std::size_t q : order) mine.push_back(std::move(cat[q]));
}

}  // namespace hardshock
