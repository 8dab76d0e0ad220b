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
#include <mutex>
#include <new>
#include <type_traits>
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

// Bump allocation of many small arrays that live and die together (the shear-warp
// encodings' per-slice runs and row starts) from 2 MiB chunks of allocate_large, that is
// from huge pages and from the freed blocks kept for reuse. From the C heap instead, a cold
// build faulted those arrays in 4 KiB page by page (~12 us a page on these machines: ~1 ms
// of the bundled sample's 3.3 ms axis). Nothing is freed before the arena dies, except
// under AddressSanitizer, where every request is a block of its own (exact size, freed by
// deallocate) so that it still sees each array's bounds and uses after free. Thread-safe
// (a mutex: the encodings' builds allocate twice per slice), so that the threads of a
// build share chunks instead of taking one each.
class ChunkArena {
  public:
    ChunkArena() = default;
    ChunkArena(const ChunkArena&) = delete;
    ChunkArena& operator=(const ChunkArena&) = delete;
    ~ChunkArena();
    void* allocate(size_t bytes);  // aligned to 16 bytes
    void deallocate(void* p);      // (under AddressSanitizer only: else nothing)
    size_t reserved_bytes() const;

  private:
    struct Chunk {
        char* data;
        size_t size;
    };
    mutable std::mutex mutex_;
    std::vector<Chunk> chunks_;
    size_t used_ = 0;  // in the last chunk
};

// std::vector's allocator over a ChunkArena (deallocate does nothing but under
// AddressSanitizer: the arena frees all at once); without an arena (default-constructed) it is the
// ordinary heap. It travels with a vector's move and swap, so a vector moved from an arena-backed
// one keeps using that arena; a copy goes to the heap (it must not outlive the arena or share it
// across threads).
template <class T>
struct ArenaAllocator {
    using value_type = T;
    using propagate_on_container_move_assignment = std::true_type;
    using propagate_on_container_swap = std::true_type;
    ArenaAllocator select_on_container_copy_construction() const { return ArenaAllocator(); }
    ChunkArena* arena = nullptr;
    ArenaAllocator() = default;
    explicit ArenaAllocator(ChunkArena* a) noexcept : arena(a) {}
    template <class U>
    ArenaAllocator(const ArenaAllocator<U>& o) noexcept : arena(o.arena) {}
    T* allocate(size_t n) {
        if (n > size_t(-1) / sizeof(T)) throw std::bad_alloc();
        static_assert(alignof(T) <= 16, "the arena aligns to 16 bytes");
        return static_cast<T*>(arena ? arena->allocate(n * sizeof(T))
                                     : ::operator new(n * sizeof(T)));
    }
    void deallocate(T* p, size_t) noexcept {
        if (arena)
            arena->deallocate(p);
        else
            ::operator delete(p);
    }
    template <class U>
    bool operator==(const ArenaAllocator<U>& o) const noexcept {
        return arena == o.arena;
    }
    template <class U>
    bool operator!=(const ArenaAllocator<U>& o) const noexcept {
        return arena != o.arena;
    }
};

template <class T>
using ArenaVector = std::vector<T, ArenaAllocator<T>>;

}  // namespace vvis
