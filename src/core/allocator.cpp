// Huge-page-backed allocation for large tables (see allocator.h).
#include <sunshift/core/allocator.h>

#include <cstdlib>

#include <sys/mman.h>

namespace sunshift::detail {
namespace {
constexpr std::size_t kHugePage = std::size_t(2) << 20;
}

void* large_allocate(std::size_t bytes) {
    if (bytes < kHugePage) return ::operator new(bytes);
    const std::size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
    void* p = std::aligned_alloc(kHugePage, rounded);
    if (!p) throw std::bad_alloc();
    ::madvise(p, rounded, MADV_HUGEPAGE);  // advice only: failure leaves normal pages
    return p;
}

void large_deallocate(void* p, std::size_t bytes) noexcept {
    if (bytes < kHugePage)
        ::operator delete(p);
    else
        std::free(p);
}

}  // namespace sunshift::detail
