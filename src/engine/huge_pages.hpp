#pragma once
// An allocator for the engine's big per-disk and per-cell arrays: blocks of 256 KiB and more are
// 2 MiB aligned, rounded up to whole 2 MiB pages and marked for transparent huge pages (Linux,
// madvise). Events touch disks in random order all over these arrays; with 4 KiB pages a
// million-disk system misses the TLB on nearly every access, with huge pages the whole state is
// covered by a few hundred entries. From 256 KiB rather than 2 MiB: in a 120,000-disk shock the
// queue's nodes (1.9 MB), its bucket heads (1 MB) and the grid's slot index and counts stayed on
// 4 KiB pages, and taking them to huge pages ran that realization 0.91x (6 pairs, whole process,
// pinned; 2026-12-25), the headline 0.94x, for 1.6 MB more resident memory (a later call of this
// and the tuner's change together against the build before both: 0.96x, 0.74-1.16, 8 pairs, on a
// host whose runs of one binary spread 40-69 s).
// Elsewhere (or when the kernel declines) it is an ordinary allocation.
#include <cstddef>
#include <cstdlib>
#include <memory>
#include <new>
#include <vector>
#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace hardshock {

template <class T>
struct HugePageAllocator {
  using value_type = T;
  static constexpr std::size_t kHuge = std::size_t{2} << 20;
  static constexpr std::size_t kMinHuge = std::size_t{256} << 10;
  // The one test of which allocations are huge-page blocks (allocate and deallocate agree).
  static constexpr bool huge(std::size_t bytes) { return bytes >= kMinHuge; }

  HugePageAllocator() = default;
  template <class U>
  HugePageAllocator(const HugePageAllocator<U>&) noexcept {}

  T* allocate(std::size_t n) {
    const std::size_t bytes = n * sizeof(T);
    if (!huge(bytes)) return std::allocator<T>{}.allocate(n);
    const std::size_t size = (bytes + kHuge - 1) / kHuge * kHuge;
    void* p = std::aligned_alloc(kHuge, size);
    if (!p) throw std::bad_alloc();
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    madvise(p, size, MADV_HUGEPAGE);
#endif
    return static_cast<T*>(p);
  }
  void deallocate(T* p, std::size_t n) noexcept {
    if (!huge(n * sizeof(T)))
      std::allocator<T>{}.deallocate(p, n);
    else
      std::free(p);
  }
  template <class U>
  bool operator==(const HugePageAllocator<U>&) const noexcept {
    return true;
  }
  template <class U>
  bool operator!=(const HugePageAllocator<U>&) const noexcept {
    return false;
  }
};

template <class T>
using HugeVector = std::vector<T, HugePageAllocator<T>>;

}  // namespace hardshock
