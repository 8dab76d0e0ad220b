#include "core/memory.h"

#include <sys/mman.h>

#include <cstdlib>

namespace vvis {

namespace {
constexpr size_t kHugePage = size_t(2) << 20;
constexpr size_t kLargeThreshold = size_t(1) << 20;
size_t round_up(size_t bytes) {
    return (bytes + kHugePage - 1) / kHugePage * kHugePage;
}
}  // namespace

void* allocate_large(size_t bytes) {
    if (bytes < kLargeThreshold) return ::operator new(bytes);
    if (bytes > size_t(-1) - kHugePage) throw std::bad_alloc();
    const size_t rounded = round_up(bytes);
    void* p = std::aligned_alloc(kHugePage, rounded);
    if (!p) throw std::bad_alloc();
    // Advice only: without transparent huge pages this fails harmlessly.
    (void)::madvise(p, rounded, MADV_HUGEPAGE);
    return p;
}

void free_large(void* p, size_t bytes) {
    if (!p) return;
    if (bytes < kLargeThreshold) {
        ::operator delete(p);
        return;
    }
    std::free(p);
}

}  // namespace vvis
