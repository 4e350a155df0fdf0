#pragma once
// One future event per disk, in a calendar queue (Paul 2007; Smallenburg 2022) of three tiers:
// - a sorted "current" block holding the events of the present bucket (a short sorted array
//   read from the front: a pop is an index increment),
// - the buckets of width w ahead of it within the present "span" (kFineBucketsLog2 buckets:
//   4096), each an unsorted intrusive doubly linked list,
// - beyond that span, one append-only array per span ("far" events), read once when the
//   calendar reaches that span: its entries go to the span's buckets then (from
//   kFarTierMinIds ids; with fewer, one span covers the whole window and this tier is empty),
// - an overflow list for events beyond the calendar window, redistributed when the window ends.
// Why the far tier: a disk's next event lands about n/8 buckets ahead, so a linked list there
// would touch a random bucket head and a random neighbour's node (each a cache miss for large
// n: at N = 10^6 such inserts were a fifth of the run). An append touches the span's tail and
// the disk's own node; a far event that is replaced before its span comes is not unlinked but
// left behind, stale, and dropped when its span is read (see load_span). The lists of the
// present span hold only the events of the next ~30,000 pops, whose nodes stay in cache.
// Insert, remove and update are O(1) outside the current block and O(k) inside it, for k
// events in the current bucket (k is about kEventsPerBucket; an insertion sort orders a loaded
// bucket).
// Events of equal time pop in id order, so the order never depends on the history of updates
// or on which tier an event waited in.
// The bucket width re-tunes itself to the event rate whenever the window wraps, so the
// queue stays O(1)-amortized as the gas heats, cools or compresses.
// Keys are event times (tau1, engine clock); ids are disk indices.
//
// Layout: one 16-byte node per id (key and both links, so an update touches one cache line of
// the id), the current block holds (key, id) pairs so ordering it never leaves its own memory,
// and where an id waits is encoded in its `prev` link (see below).
#include <cstdint>
#include <limits>
#include <vector>

#include "engine/huge_pages.hpp"

namespace hardshock {

class CalendarQueue {
 public:
  static constexpr double kNever = std::numeric_limits<double>::infinity();
  /// Mean events popped per bucket the width is tuned to. Eight rather than Paul's one or two:
  /// the sorted current block stays short (insertion is O(k)), fewer buckets means fewer empty
  /// ones to step over, and the prefetch walk ahead lands nearer the coming events (measured
  /// with bench_engine: +7% at N = 32,400, +12% at N = 10^6 over two; 16 is no better).
  /// In the wide channel (N = 120,000) `insert` waits on the bucket head it reads; neither
  /// fuller buckets (32: 1.060x the time, 0.95-1.15) nor emptier ones (4: 0.985x, 0.79-1.14)
  /// helped beyond the host's spread (the wide channel to 6 tau1, 4 pairs each, pinned,
  /// 2026-12-25; the pops are the same).
  static constexpr double kEventsPerBucket = 8.0;

  CalendarQueue() = default;
  /// Buckets per span: 2^12 (fewer when the calendar has fewer buckets in all; 2^8 measured 5%
  /// slower at N = 10^6, 2^10 1% slower, 2^14 the same).
  static constexpr int kFineBucketsLog2 = 12;
  /// The far tier pays only where the lists' random nodes miss every cache: from this many ids
  /// (whole process, pinned, against lists throughout, spans of 2^10: N = 10^6 at eta 0.1 1.05x,
  /// 400,000 1.02x, but a 120,000-disk shock 0.96x and the 30,000-disk headline 0.96x). Below
  /// it the whole window is one span: no far entries, the lists of old. Retried for the shock
  /// on a host whose last-level cache did not serve (a chase through 16 MiB as slow as through
  /// 64 MiB, ~180 ns), where every list touch goes to DRAM: spans of 2^10 took 1.014x (0.82-1.20,
  /// 5 pairs) and 0.984x (0.83-1.19, 10 pairs) the time of one span, and the bound at 2^16 ids
  /// (spans of 2^12) 0.98x (0.80-1.08, 5 pairs): no gain in setting it lower (2026-12-25).
  static constexpr std::size_t kFarTierMinIds = std::size_t{1} << 19;
  /// kFineBucketsLog2, or one span for the whole window below kFarTierMinIds ids.
  static constexpr int kAutoSpans = -1;
  /// n ids; first window starts at t0 with bucket width `width` (tau1). `fine_log2` sets the
  /// buckets per span (tests use small spans to exercise the far tier with few ids).
  void reset(std::size_t n, double t0, double width, int fine_log2 = kAutoSpans);
  int fine_log2() const { return fine_log_; }

  /// Sets (or replaces) the event time of id. kNever removes it from the calendar.
  void update(std::int32_t id, double time);
  void remove(std::int32_t id);
  /// Id with the smallest time, or -1 if empty. Advances the calendar as needed.
  std::int32_t top() {
    if (lo_ < cur_.size()) {
      const std::int32_t id = cur_[lo_].id;
      if (id != last_top_) {
        ++popped_in_window_;
        last_top_ = id;
      }
      return id;
    }
    return top_slow();
  }
  /// The id next in line after the top (a prefetch hint; -1 if not known yet).
  /// The id k places behind the top in the current block (-1 if the block is shorter): the
  /// events about to come, for prefetching.
  std::int32_t peek(std::size_t k) const {
    const std::size_t q = lo_ + k;
    return q < cur_.size() ? cur_[q].id : -1;
  }
  const void* node_address(std::int32_t id) const { return &node_[id]; }
  /// One step of a walk through the bucket lists ahead of the current block, for prefetching:
  /// prefetches the node it reaches and returns its id (an event a few pops away), or -1. The
  /// walk is only a hint: lists change under it, so it may wander, but it never dereferences
  /// anything but valid ids.
  std::int32_t walk_ahead();
  /// Starts the walk over from the bucket after the current block.
  void restart_walk() {
    walk_bucket_ = current_;
    walk_id_ = -1;
  }
  std::int32_t runner_up() const {
    // Branch-free: the top itself when there is no runner-up (a harmless hint).
    const std::size_t n = cur_.size();
    const std::size_t q = lo_ + 1 < n ? lo_ + 1 : lo_;
    return q < n ? cur_[q].id : -1;
  }
  double time(std::int32_t id) const { return node_[id].time; }
  double top_time() {
    const std::int32_t id = top();
    return id < 0 ? kNever : node_[id].time;
  }
  /// Shifts every key by -dt (clock rebasing); order is preserved.
  void shift(double dt);
  /// Renames ids: the key of old id i moves to new id new_of_old[i] (same keys, same buckets).
  void permute(const std::vector<std::int32_t>& new_of_old);
  std::size_t size() const { return count_; }
  double bucket_width() const { return width_; }
  std::size_t bytes_per_id() const { return sizeof(Node); }
  std::size_t bucket_bytes() const {
    return bucket_head_.capacity() * sizeof(std::int32_t) + cur_.capacity() * sizeof(Entry) +
           chunks_.capacity() * sizeof(Chunk) + spans_.capacity() * sizeof(Span);
  }
  /// Far entries held (live and stale), for tests and tuning.
  std::size_t far_entries() const {
    std::size_t k = 0;
    for (const Span& sp : spans_)
      for (std::int32_t c = sp.head; c >= 0; c = chunks_[static_cast<std::size_t>(c)].next)
        k += chunks_[static_cast<std::size_t>(c)].fill;
    return k;
  }

 private:
  // prev_ encoding: >= 0 the previous id in a list; kNone not queued; kHeap in the current
  // block; kOverflowHead first in the overflow list; kFar in a far span's entries; <=
  // kBucketHead first in bucket b of the
  // present span (kBucketHead - b, b the bucket's index in the window). Links after the head
  // inherit nothing: only the head says where the list is, and unlinking the head passes the
  // code on to its successor.
  static constexpr std::int32_t kNone = -1;
  static constexpr std::int32_t kHeap = -2;
  static constexpr std::int32_t kOverflowHead = -3;
  static constexpr std::int32_t kFar = -4;
  static constexpr std::int32_t kBucketHead = -5;

  struct Node {
    double time;
    std::int32_t next, prev;
  };
  struct Entry {
    double time;
    std::int32_t id;
    bool operator<(const Entry& o) const { return time < o.time || (time == o.time && id < o.id); }
  };
  struct Far {
    double time;
    std::int32_t id;
  };
  // A span's far entries: a list of fixed-size chunks from one pool (chunks freed when their
  // span is read are the next ones taken, still in cache). Not one growing array per span:
  // the span next in line holds ~10,000 entries when it is read and a span far ahead a few, so
  // per-span arrays kept the largest size every span ever had (20x the entries at N = 10^6).
  static constexpr int kChunkEntries = 64;
  struct Chunk {
    Far entry[kChunkEntries];
    std::int32_t next;  // the span's next chunk, or the free list's
    std::int32_t fill;
  };
  struct Span {
    std::int32_t head = -1, tail = -1;
  };
  void append_far(std::int32_t span, const Far& e);
  void clear_far();

  std::int32_t top_slow();
  void insert(std::int32_t id, double t);
  void unlink(std::int32_t id);
  void cur_insert(std::int32_t id, double t);
  void cur_erase(std::int32_t id);
  bool load_next_bucket();
  void load_span(std::int32_t span);
  void new_window();
  std::int32_t& head_of(std::int32_t b) { return bucket_head_[b & fine_mask_]; }
  // Puts id first in the list that starts at `head`; `code` is its node's prev code there.
  void push_front(std::int32_t& head, std::int32_t id, std::int32_t code) {
    Node& n = node_[id];
    n.prev = code;
    n.next = head;
    if (head >= 0) node_[head].prev = id;
    head = id;
  }
  double bucket_key(double t) const { return (t - t0_) * inv_width_; }

  HugeVector<Node> node_;
  HugeVector<std::int32_t> bucket_head_;  // the present span's buckets: bucket b at b & fine_mask_
  std::vector<Span> spans_;               // per span of the window: its far entries' chunks
  std::vector<Chunk> chunks_;
  std::int32_t free_chunk_ = -1;
  int fine_log_ = kFineBucketsLog2;
  std::int32_t fine_mask_ = 0;
  std::int32_t span_ = 0;   // the present span (current_ >> fine_log_)
  std::vector<Entry> cur_;  // the current block: entries [lo_, end) live, sorted
  std::size_t lo_ = 0;
  std::int32_t overflow_head_ = kNone;
  std::size_t count_ = 0;
  double t0_ = 0.0;     // window start
  double width_ = 1.0;  // bucket width
  double inv_width_ = 1.0;
  double nb_ = 16;            // number of buckets, as a double for the range test
  std::int32_t current_ = 0;  // index of the bucket held in the current block
  double current_end_ = 1.0;  // bucket_key below which an event belongs to the current block
  std::uint64_t popped_in_window_ = 0;           // for re-tuning the width
  std::int32_t walk_bucket_ = 0, walk_id_ = -1;  // walk_ahead() position
  std::int32_t last_top_ = -1;
};

}  // namespace hardshock
