// LargeAllocator: an allocator for big tables (LUTs, whole images) that asks the kernel for
// transparent huge pages.
//
// Touching fresh memory costs one page fault per 4 KiB page; on virtual machines that is
// slow enough to dominate loading a 26 MB LUT cache (measured: 34 ms to zero 12.6 MB). With
// MADV_HUGEPAGE a fault maps 2 MiB at once. Blocks under 2 MiB use the ordinary allocator.
#pragma once

#include <cstddef>
#include <new>
#include <utility>
#include <vector>

namespace sunshift {

namespace detail {
void* large_allocate(std::size_t bytes);
void large_deallocate(void* p, std::size_t bytes) noexcept;
}  // namespace detail

template <class T>
struct LargeAllocator {
    using value_type = T;
    LargeAllocator() noexcept = default;
    template <class U>
    LargeAllocator(const LargeAllocator<U>&) noexcept {}
    T* allocate(std::size_t n) { return static_cast<T*>(detail::large_allocate(n * sizeof(T))); }
    void deallocate(T* p, std::size_t n) noexcept { detail::large_deallocate(p, n * sizeof(T)); }
    /// Default-initialise: resize() leaves floats unset (assign(n, v) still writes v), so a
    /// buffer a parallel kernel fills completely is first touched by that kernel's threads
    /// instead of by one thread zeroing it.
    template <class U>
    void construct(U* p) noexcept {
        ::new (static_cast<void*>(p)) U;
    }
    template <class U, class... Args>
    void construct(U* p, Args&&... args) {
        ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }
    template <class U>
    bool operator==(const LargeAllocator<U>&) const noexcept { return true; }
};

/// A float table backed by LargeAllocator.
using LargeFloatVector = std::vector<float, LargeAllocator<float>>;

}  // namespace sunshift
