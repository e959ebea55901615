#pragma once
// Per-voxel values stored in pages of consecutive voxel addresses, allocated on the first write.
// Memory grows with the voxels that were ever written (in practice the explored volume), not with
// the map's bounding box: a page of kPageSize addresses covers kPageSize / nz columns of one
// x-slice (address layout of GridGeometry, z fastest). Unwritten voxels read a fill value.
//
//   PagedArray<float> log_odds;
//   log_odds.assign(grid.numVoxels(), kUnknownLogOdds);
//   float v = log_odds.get(a);      // never allocates
//   log_odds.ref(a) = 0.4f;          // allocates a's page if needed
//
// Not thread-safe for writes; concurrent get() calls are safe when no thread writes.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "stem/core/error.h"

namespace stem {

template <typename T>
class PagedArray {
 public:
  static constexpr int kPageBits = 10;
  static constexpr std::int64_t kPageSize = std::int64_t{1} << kPageBits;
  /// Writes the initial values of the addresses [first, first + count) into `out`.
  using PageInitializer = std::function<void(std::int64_t first, std::int64_t count, T* out)>;

  PagedArray() = default;

  /// `size` addresses that read `fill` until written; frees every page.
  void assign(std::int64_t size, T fill) { assign(size, fill, PageInitializer{}); }
  /// As assign(size, fill), but a page, when it is allocated, starts with the values of `init`
  /// instead of `fill`. Reads of unallocated pages still return `fill`, so `init` must agree with
  /// `fill` in what the callers read (for example both positive counts).
  void assign(std::int64_t size, T fill, PageInitializer init) {
    STEM_ASSERT(size >= 0, "negative PagedArray size");
    size_ = size;
    fill_ = fill;
    init_ = std::move(init);
    pages_.clear();
    pages_.resize(static_cast<std::size_t>((size + kPageSize - 1) >> kPageBits));
    allocated_pages_ = 0;
  }

  /// Number of addresses (0 before assign).
  std::int64_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  T fill() const { return fill_; }

  /// The value at address a (0 <= a < size()); `fill` when a's page was never written.
  T get(std::int64_t a) const {
    const T* page = pages_[static_cast<std::size_t>(a >> kPageBits)].get();
    return page != nullptr ? page[a & (kPageSize - 1)] : fill_;
  }
  /// Writable reference to address a (0 <= a < size()); allocates a's page on first use.
  /// The reference stays valid until the next assign().
  T& ref(std::int64_t a) {
    std::unique_ptr<T[]>& page = pages_[static_cast<std::size_t>(a >> kPageBits)];
    if (page == nullptr) allocate(a >> kPageBits);
    return page[a & (kPageSize - 1)];
  }
  /// True when a's page is allocated (its values may differ from `fill`).
  bool isAllocated(std::int64_t a) const {
    return pages_[static_cast<std::size_t>(a >> kPageBits)] != nullptr;
  }

  /// Calls f(first_address, count, T* values) for every allocated page, in address order.
  template <typename F>
  void forEachPage(F&& f) {
    for (std::size_t p = 0; p < pages_.size(); ++p) {
      if (pages_[p] != nullptr) {
        const std::int64_t first = static_cast<std::int64_t>(p) << kPageBits;
        f(first, std::min(kPageSize, size_ - first), pages_[p].get());
      }
    }
  }

  std::int64_t allocatedPages() const { return allocated_pages_; }
  /// Bytes held: the allocated pages and the page table.
  std::size_t memoryBytes() const {
    return static_cast<std::size_t>(allocated_pages_) * static_cast<std::size_t>(kPageSize) *
               sizeof(T) +
           pages_.capacity() * sizeof(std::unique_ptr<T[]>);
  }

 private:
  void allocate(std::int64_t page_index) {
    auto page = std::make_unique<T[]>(static_cast<std::size_t>(kPageSize));
    const std::int64_t first = page_index << kPageBits;
    const std::int64_t count = std::min(kPageSize, size_ - first);
    if (init_) {
      init_(first, count, page.get());
      std::fill(page.get() + count, page.get() + kPageSize, fill_);
    } else {
      std::fill(page.get(), page.get() + kPageSize, fill_);
    }
    pages_[static_cast<std::size_t>(page_index)] = std::move(page);
    ++allocated_pages_;
  }

  std::int64_t size_ = 0;
  T fill_{};
  PageInitializer init_;
  std::vector<std::unique_ptr<T[]>> pages_;
  std::int64_t allocated_pages_ = 0;
};

}  // namespace stem
