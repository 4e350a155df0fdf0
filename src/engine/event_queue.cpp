#include "engine/event_queue.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hardshock {

void CalendarQueue::reset(std::size_t n, double t0, double width, int fine_log2) {
  node_.assign(n, Node{kNever, kNone, kNone});
  // Twice as many buckets as ids (a power of two): at kEventsPerBucket events popped per bucket
  // the window spans about 16 events per id, so predictions rarely land in the overflow (fewer
  // buckets measured slower at N = 10^6).
  std::size_t nb = 16;
  int log_nb = 4;
  while (nb < 2 * n) {
    nb *= 2;
    ++log_nb;
  }
  nb_ = static_cast<double>(nb);
  if (fine_log2 == kAutoSpans) fine_log2 = n >= kFarTierMinIds ? kFineBucketsLog2 : log_nb;
  fine_log_ = std::clamp(fine_log2, 0, log_nb);
  fine_mask_ = (std::int32_t{1} << fine_log_) - 1;
  bucket_head_.assign(std::size_t{1} << fine_log_, kNone);
  spans_.assign(nb >> fine_log_, Span{});
  clear_far();
  span_ = 0;
  cur_.clear();
  lo_ = 0;
  overflow_head_ = kNone;
  count_ = 0;
  t0_ = t0;
  width_ = width > 0 && std::isfinite(width) ? width : 1.0;
  inv_width_ = 1.0 / width_;
  current_ = 0;
  current_end_ = 1.0;
  popped_in_window_ = 0;
  last_top_ = -1;
  walk_bucket_ = 0;
  walk_id_ = -1;
}

void CalendarQueue::unlink(std::int32_t id) {
  Node& n = node_[id];
  const std::int32_t p = n.prev, nx = n.next;
  if (p >= 0)
    node_[p].next = nx;
  else if (p == kOverflowHead)
    overflow_head_ = nx;
  else
    head_of(kBucketHead - p) = nx;
  if (nx >= 0) node_[nx].prev = p;  // a new head inherits the head code
}

// The current block is sorted by (time, id), a unique key, so an id is found by binary search
// from its time and no position needs to be stored per id; inserts and erases move the entries
// on the shorter side (a memmove of a few 16-byte entries).
void CalendarQueue::cur_insert(std::int32_t id, double t) {
  Node& n = node_[id];
  n.prev = kHeap;
  n.next = kNone;
  const Entry e{t, id};
  const auto first = cur_.begin() + static_cast<std::ptrdiff_t>(lo_);
  const auto it = std::lower_bound(first, cur_.end(), e);
  if (it == first && lo_ > 0) {
    cur_[--lo_] = e;  // before everything: the free slot in front
    return;
  }
  cur_.insert(it, e);
}

void CalendarQueue::cur_erase(std::int32_t id) {
  if (cur_[lo_].id == id) {  // the usual case: the top leaves
    if (++lo_ == cur_.size()) {
      cur_.clear();
      lo_ = 0;
    }
    return;
  }
  const Entry e{node_[id].time, id};
  const auto first = cur_.begin() + static_cast<std::ptrdiff_t>(lo_);
  const auto it = std::lower_bound(first, cur_.end(), e);
  if (it - first <= cur_.end() - it - 1) {
    std::move_backward(first, it, it + 1);  // close the gap from the front
    ++lo_;
  } else {
    cur_.erase(it);
  }
  if (lo_ == cur_.size()) {
    cur_.clear();
    lo_ = 0;
  }
}

void CalendarQueue::insert(std::int32_t id, double t) {
  const double k = bucket_key(t);
  Node& n = node_[id];
  n.time = t;
  if (k < current_end_) {
    cur_insert(id, t);
    return;
  }
  if (!(k < nb_)) {
    push_front(overflow_head_, id, kOverflowHead);
    return;
  }
  const auto b = static_cast<std::int32_t>(k);
  if ((b >> fine_log_) != span_) {  // a later span: append, touching nothing of other ids
    n.prev = kFar;
    n.next = kNone;
    append_far(b >> fine_log_, {t, id});
    return;
  }
  push_front(head_of(b), id, kBucketHead - b);
}

void CalendarQueue::remove(std::int32_t id) {
  Node& n = node_[id];
  if (n.prev == kNone) return;
  if (n.prev == kHeap)
    cur_erase(id);
  else if (n.prev != kFar)  // a far entry is left behind, stale (see load_span)
    unlink(id);
  n.prev = kNone;
  n.next = kNone;
  n.time = kNever;
  --count_;
}

void CalendarQueue::update(std::int32_t id, double t) {
  Node& n = node_[id];
  if (n.prev == kHeap) {
    cur_erase(id);
    --count_;
  } else if (n.prev == kFar) {
    --count_;  // its entry stays behind, stale (see load_span)
  } else if (n.prev != kNone) {
    unlink(id);
    --count_;
  }
  if (t == kNever) {
    n.prev = kNone;
    n.next = kNone;
    n.time = kNever;
    return;
  }
  insert(id, t);
  ++count_;
}

bool CalendarQueue::load_next_bucket() {
  ++current_;
  current_end_ = current_ + 1.0;
  if (current_ >= static_cast<std::int32_t>(spans_.size()) << fine_log_) return false;
  if ((current_ & fine_mask_) == 0) load_span(current_ >> fine_log_);
  std::int32_t& head = head_of(current_);
  std::int32_t id = head;
  if (id == kNone) return true;
  head = kNone;
  // The block is empty when a bucket is loaded (top() found nothing).
  cur_.clear();
  lo_ = 0;
  while (id != kNone) {
    const Node& n = node_[id];
    cur_.push_back({n.time, id});
    id = n.next;
  }
  if (cur_.size() <= 16) {
    for (std::size_t q = 1; q < cur_.size(); ++q) {
      const Entry e = cur_[q];
      std::size_t r = q;
      for (; r > 0 && e < cur_[r - 1]; --r) cur_[r] = cur_[r - 1];
      cur_[r] = e;
    }
  } else {
    std::sort(cur_.begin(), cur_.end());
  }
  for (const Entry& e : cur_) {
    Node& n = node_[e.id];
    n.prev = kHeap;
    n.next = kNone;
  }
  return true;
}

// The calendar enters span `span`: its far entries that are still their disk's event go to the
// span's buckets, the others (replaced meanwhile) are dropped. An entry is live when its node
// still waits in the far tier at the entry's time. Two entries can pass that test only when
// the event moved away and came back to the very same time, so into the same bucket: the first
// links the node (which then no longer waits far) and the second is dropped. The nodes are read
// in entry order, prefetched a few entries ahead.
void CalendarQueue::load_span(std::int32_t span) {
  span_ = span;
  Span& sp = spans_[static_cast<std::size_t>(span)];
  constexpr std::int32_t kAhead = 8;
  for (std::int32_t c = sp.head; c >= 0;) {
    Chunk& ch = chunks_[static_cast<std::size_t>(c)];
    if (ch.next >= 0) __builtin_prefetch(&chunks_[static_cast<std::size_t>(ch.next)]);
    for (std::int32_t q = 0; q < ch.fill; ++q) {
      if (q + kAhead < ch.fill) __builtin_prefetch(&node_[ch.entry[q + kAhead].id]);
      const Far& e = ch.entry[q];
      Node& n = node_[e.id];
      if (n.prev != kFar || n.time != e.time) continue;
      const auto b = static_cast<std::int32_t>(bucket_key(e.time));
      if ((b >> fine_log_) != span) throw std::logic_error("CalendarQueue: far entry off its span");
      push_front(head_of(b), e.id, kBucketHead - b);
    }
    const std::int32_t next = ch.next;
    ch.next = free_chunk_;  // back to the pool
    free_chunk_ = c;
    c = next;
  }
  sp = Span{};
}

void CalendarQueue::append_far(std::int32_t span, const Far& e) {
  Span& sp = spans_[static_cast<std::size_t>(span)];
  if (sp.tail < 0 || chunks_[static_cast<std::size_t>(sp.tail)].fill == kChunkEntries) {
    std::int32_t c = free_chunk_;
    if (c >= 0) {
      free_chunk_ = chunks_[static_cast<std::size_t>(c)].next;
    } else {
      c = static_cast<std::int32_t>(chunks_.size());
      chunks_.emplace_back();
    }
    Chunk& ch = chunks_[static_cast<std::size_t>(c)];
    ch.next = -1;
    ch.fill = 0;
    if (sp.tail >= 0)
      chunks_[static_cast<std::size_t>(sp.tail)].next = c;
    else
      sp.head = c;
    sp.tail = c;
  }
  Chunk& ch = chunks_[static_cast<std::size_t>(sp.tail)];
  ch.entry[ch.fill++] = e;
}

// Every chunk back to the pool (the spans are empty).
void CalendarQueue::clear_far() {
  free_chunk_ = -1;
  for (std::size_t c = chunks_.size(); c-- > 0;) {
    chunks_[c].next = free_chunk_;
    free_chunk_ = static_cast<std::int32_t>(c);
  }
}

void CalendarQueue::new_window() {
  // Every bucket is consumed; only the overflow remains. Re-tune the width to the measured
  // event rate (about kEventsPerBucket popped per bucket), start the window at the earliest event.
  const double span = nb_ * width_;
  if (popped_in_window_ > 0) {
    width_ = std::clamp(kEventsPerBucket * span / static_cast<double>(popped_in_window_),
                        width_ / 64, width_ * 64);
  } else {
    width_ *= 4;  // an empty window: events are sparse, widen
  }
  inv_width_ = 1.0 / width_;
  popped_in_window_ = 0;
  double tmin = kNever;
  for (std::int32_t id = overflow_head_; id != kNone; id = node_[id].next)
    tmin = std::min(tmin, node_[id].time);
  t0_ = tmin;
  current_ = 0;
  current_end_ = 1.0;
  span_ = 0;  // every span's buckets and far entries were read on the way here
  walk_bucket_ = 0;
  walk_id_ = -1;
  std::int32_t id = overflow_head_;
  overflow_head_ = kNone;
  while (id != kNone) {
    const std::int32_t nxt = node_[id].next;
    insert(id, node_[id].time);
    id = nxt;
  }
}

std::int32_t CalendarQueue::top_slow() {
  if (count_ == 0) return -1;
  while (lo_ == cur_.size()) {
    if (!load_next_bucket()) new_window();
  }
  const std::int32_t id = cur_[lo_].id;
  if (id != last_top_) {
    ++popped_in_window_;
    last_top_ = id;
  }
  return id;
}

std::int32_t CalendarQueue::walk_ahead() {
  if (walk_id_ >= 0) walk_id_ = node_[walk_id_].next;  // prefetched by the previous step
  if (walk_id_ < 0) {
    // On to the next bucket (at least one past the current block), within the present span.
    const std::int32_t end = (span_ + 1) << fine_log_;
    walk_bucket_ = std::max(walk_bucket_ + 1, current_ + 1);
    if (walk_bucket_ >= end) {
      walk_bucket_ = end;
      return -1;
    }
    if (walk_bucket_ + 8 < end) __builtin_prefetch(&head_of(walk_bucket_ + 8));
    walk_id_ = head_of(walk_bucket_);
    if (walk_id_ < 0) return -1;
  }
  __builtin_prefetch(&node_[walk_id_]);
  return walk_id_;
}

void CalendarQueue::shift(double dt) {
  // Rebuild rather than shift in place, so bucket membership is recomputed from the new keys
  // and no rounding at a bucket edge can put an event in the wrong bucket.
  std::vector<double> keys(node_.size());
  for (std::size_t id = 0; id < keys.size(); ++id)
    keys[id] = node_[id].prev == kNone ? kNever : node_[id].time;
  const double width = width_;
  const std::uint64_t popped = popped_in_window_;
  reset(node_.size(), t0_ + current_ * width - dt, width, fine_log_);
  popped_in_window_ = popped;
  for (std::size_t id = 0; id < keys.size(); ++id)
    if (keys[id] != kNever) update(static_cast<std::int32_t>(id), keys[id] - dt);
}

void CalendarQueue::permute(const std::vector<std::int32_t>& new_of_old) {
  // Relabel in place: same keys, same buckets, links renamed. Only the order of equal keys in
  // the current block can change (it is by id), so that block is re-sorted.
  auto map = [&](std::int32_t id) { return id >= 0 ? new_of_old[id] : id; };
  HugeVector<Node> node(node_.size());
  for (std::size_t id = 0; id < node_.size(); ++id) {
    Node n = node_[id];
    n.next = map(n.next);
    n.prev = map(n.prev);
    node[new_of_old[id]] = n;
  }
  node_.swap(node);
  for (std::int32_t& h : bucket_head_) h = map(h);
  for (const Span& sp : spans_)  // stale entries too: they stay with their disk's node
    for (std::int32_t c = sp.head; c >= 0; c = chunks_[static_cast<std::size_t>(c)].next) {
      Chunk& ch = chunks_[static_cast<std::size_t>(c)];
      for (std::int32_t q = 0; q < ch.fill; ++q) ch.entry[q].id = new_of_old[ch.entry[q].id];
    }
  overflow_head_ = map(overflow_head_);
  for (auto it = cur_.begin() + static_cast<std::ptrdiff_t>(lo_); it != cur_.end(); ++it)
    it->id = map(it->id);
  std::sort(cur_.begin() + static_cast<std::ptrdiff_t>(lo_), cur_.end());
  last_top_ = -1;
  walk_id_ = -1;
}

}  // namespace hardshock
