// Allocation of large buffers (voxels, gradients, images).
//
// On these machines the first touch of ordinary 4 KiB pages costs ~3 ms per MiB (a 32 MiB
// volume spends ~95 ms in page faults alone); transparent huge pages cut that to ~0.1 ms
// per MiB. LargeAllocator asks for them (madvise MADV_HUGEPAGE, 2 MiB aligned) for buffers
// of 1 MiB and more, and otherwise behaves like std::allocator. A few freed blocks (up to
// 256 MiB each, 512 MiB and an eighth of the available memory in all; none under
// AddressSanitizer) are kept and handed out again for requests they hold (up to twice the
// size), so a buffer allocated every frame (a renderer's image) or rebuilt after every TF
// edit (the shear-warp encodings) does not pay its page faults each time. Elements are
// default-initialised on resize (no zero fill for trivial types without initialisers);
// callers that need zeros say so.
#pragma once

#include <cstddef>
#include <cstdint>
#include <new>
#include <utility>
#include <vector>

namespace vvis {

void* allocate_large(size_t bytes);
void free_large(void* p, size_t bytes);
// Gives the freed blocks kept for reuse, and the C heap's free memory (malloc_trim), back
// to the system (benches measuring a cold allocation call it first).
void release_cached_blocks();

// Bytes a new allocation can still get without swapping the machine to death or being
// killed: MemAvailable + SwapFree (/proc/meminfo), capped by the cgroup v2 limit
// (memory.max - memory.current) where one is set; UINT64_MAX where neither is known.
// Readers compare the bytes a header asks for with it before allocating
// (io::check_memory), so a lying header is an error message, not the OOM killer.
uint64_t available_memory_bytes();

template <class T>
struct LargeAllocator {
    using value_type = T;
    LargeAllocator() = default;
    template <class U>
    LargeAllocator(const LargeAllocator<U>&) noexcept {}

    T* allocate(size_t n) {
        if (n > size_t(-1) / sizeof(T)) throw std::bad_alloc();
        return static_cast<T*>(allocate_large(n * sizeof(T)));
    }
    void deallocate(T* p, size_t n) noexcept { free_large(p, n * sizeof(T)); }

    template <class U>
    void construct(U* p) noexcept(noexcept(::new (static_cast<void*>(p)) U)) {
        ::new (static_cast<void*>(p)) U;
    }
    template <class U, class... Args>
    void construct(U* p, Args&&... args) {
        ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }
    template <class U>
    bool operator==(const LargeAllocator<U>&) const noexcept {
        return true;
    }
    template <class U>
    bool operator!=(const LargeAllocator<U>&) const noexcept {
        return false;
    }
};

template <class T>
using LargeVector = std::vector<T, LargeAllocator<T>>;

}  // namespace vvis
