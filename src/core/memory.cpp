#include "core/memory.h"

#include <sys/mman.h>

#include <algorithm>

#include <cstdint>
#include <cstdio>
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

namespace {
// The number in the first line of a small file, or UINT64_MAX ("max", missing, unreadable).
uint64_t read_number(const char* path) {
    std::FILE* f = std::fopen(path, "r");
    if (!f) return UINT64_MAX;
    unsigned long long v = 0;
    const bool ok = std::fscanf(f, "%llu", &v) == 1;
    std::fclose(f);
    return ok ? uint64_t(v) : UINT64_MAX;
}
}  // namespace

uint64_t available_memory_bytes() {
    uint64_t available = UINT64_MAX;
    if (std::FILE* f = std::fopen("/proc/meminfo", "r")) {
        char line[256];
        uint64_t mem_kib = 0, swap_kib = 0;
        bool have_mem = false;
        while (std::fgets(line, sizeof line, f)) {
            unsigned long long kib = 0;
            if (std::sscanf(line, "MemAvailable: %llu kB", &kib) == 1) {
                mem_kib = kib;
                have_mem = true;
            } else if (std::sscanf(line, "SwapFree: %llu kB", &kib) == 1) {
                swap_kib = kib;
            }
        }
        std::fclose(f);
        if (have_mem) available = (mem_kib + swap_kib) * 1024;
    }
    const uint64_t limit = read_number("/sys/fs/cgroup/memory.max");
    const uint64_t used = read_number("/sys/fs/cgroup/memory.current");
    if (limit != UINT64_MAX && used != UINT64_MAX)
        available = std::min(available, limit > used ? limit - used : 0);
    return available;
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
