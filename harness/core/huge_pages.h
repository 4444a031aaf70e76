// Vectors for large tables filled once, in memory advised to transparent huge pages.
//
// Why: on the CI machine kind (a VM, THP mode "madvise") the first touch of fresh memory is a
// page fault per 4 KiB, and those faults were most of the cost of a small run's set-up
// (harness/vulkan/compute.cpp measures 22-50 ms for a fresh 8 MiB buffer against 2.5-4.5 ms
// refilled). The judges' tables made ahead (PrepareFn) are tens of MB, written while the
// Vulkan loader maps its libraries on another thread: 4 KiB faults there contend with it for
// the address space's lock. One 2 MiB fault instead of 512 takes most of that away. Advice
// only: without THP the memory is ordinary.
#pragma once

#include <sys/mman.h>

#include <cstddef>
#include <cstdlib>
#include <memory>
#include <new>
#include <type_traits>
#include <vector>

namespace sc {

inline constexpr size_t kHugePage = size_t(2) << 20;

template <class T>
struct HugePageAllocator {
  using value_type = T;
  HugePageAllocator() = default;
  template <class U>
  HugePageAllocator(const HugePageAllocator<U>&) {}  // NOLINT: rebinding, as allocators do

  T* allocate(size_t n) {
    const size_t bytes = n * sizeof(T);
    if (bytes < kHugePage) return std::allocator<T>().allocate(n);
    const size_t rounded = (bytes + kHugePage - 1) & ~(kHugePage - 1);
    void* p = std::aligned_alloc(kHugePage, rounded);
    if (!p) throw std::bad_alloc();
    (void)madvise(p, rounded, MADV_HUGEPAGE);
    return static_cast<T*>(p);
  }
  void deallocate(T* p, size_t n) {
    if (n * sizeof(T) < kHugePage) std::allocator<T>().deallocate(p, n);
    else std::free(p);
  }
  template <class U>
  bool operator==(const HugePageAllocator<U>&) const { return true; }
};

template <class T>
using HugePageVector = std::vector<T, HugePageAllocator<T>>;

// n values of a trivially copyable T in the same memory, left uninitialised: a page is touched
// only when a value on it is written, so a table that is filled only part of the way (the
// work ahead stops when the device is ready) costs only as far as it got.
template <class T>
class HugePageArray {
  static_assert(std::is_trivially_copyable_v<T>);

 public:
  explicit HugePageArray(size_t n) : n_(n), p_(n ? HugePageAllocator<T>().allocate(n) : nullptr) {}
  ~HugePageArray() {
    if (p_) HugePageAllocator<T>().deallocate(p_, n_);
  }
  HugePageArray(const HugePageArray&) = delete;
  HugePageArray& operator=(const HugePageArray&) = delete;
  T& operator[](size_t i) { return p_[i]; }
  const T& operator[](size_t i) const { return p_[i]; }
  size_t size() const { return n_; }

 private:
  size_t n_;
  T* p_;
};

}  // namespace sc
