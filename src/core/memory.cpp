#include "core/memory.h"

#include <sys/mman.h>

#include <algorithm>
#include <mutex>
#include <vector>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#ifdef __GLIBC__  // (defined by the C headers above)
#include <malloc.h>
#endif

namespace vvis {

namespace {
constexpr size_t kHugePage = size_t(2) << 20;
constexpr size_t kLargeThreshold = size_t(1) << 20;
size_t round_up(size_t bytes) {
    return (bytes + kHugePage - 1) / kHugePage * kHugePage;
}

// Freed large blocks kept for reuse: a renderer allocates its image (4 MiB at 512^2, 16 MiB
// at 1024^2) every frame, and the shear-warp renderer rebuilds its encodings (tens of MiB)
// after every TF edit; a block fresh from the kernel costs its page faults and the kernel's
// zeroing each time (measured here on 2026-12-18: ~1.3 ms per MiB even on huge pages, 26 ms
// of a 34 ms rebuild of Marschner-Lobb's encoding; ~10 % of a 3 ms shear-warp frame). A
// request takes the smallest kept block that holds it and is at most twice its size (its
// true size is remembered, so it goes back whole); at most kCacheSlots blocks of at most
// kCacheBlock bytes and kCacheBytes in all are kept, the oldest given back first, and a
// block over kSmallBlock only while the cache stays within an eighth of the available
// memory (available_memory_bytes, which counts free swap; blocks up to kSmallBlock, such as
// images, skip that check, which reads /proc); larger blocks (volumes) go straight back.
// Off under AddressSanitizer, so that it still sees every use after free.
#if defined(__SANITIZE_ADDRESS__)
#define VVIS_BLOCK_CACHE 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define VVIS_BLOCK_CACHE 0
#endif
#endif
#ifndef VVIS_BLOCK_CACHE
#define VVIS_BLOCK_CACHE 1
#endif
constexpr int kCacheSlots = 8;
constexpr size_t kCacheBlock = size_t(256) << 20;
constexpr size_t kCacheBytes = size_t(512) << 20;
constexpr size_t kSmallBlock = size_t(32) << 20;  // kept without asking for the free memory
struct BlockCache {
    std::mutex mutex;
    void* block[kCacheSlots] = {};  // oldest first
    size_t size[kCacheSlots] = {};
    int count = 0;
    size_t bytes = 0;
    // Blocks handed out for a smaller request: their true size.
    std::vector<std::pair<void*, size_t>> oversized;
    void remove(int k) {  // caller holds the mutex
        bytes -= size[k];
        for (int i = k; i + 1 < count; ++i) block[i] = block[i + 1], size[i] = size[i + 1];
        --count;
        block[count] = nullptr, size[count] = 0;
    }
};
BlockCache& block_cache() {
    static BlockCache* cache = new BlockCache;  // never destroyed: usable until exit
    return *cache;
}
void* take_cached(size_t rounded) {
    if (!VVIS_BLOCK_CACHE) return nullptr;
    BlockCache& c = block_cache();
    std::lock_guard<std::mutex> lock(c.mutex);
    int best = -1;
    for (int k = c.count - 1; k >= 0; --k)
        if (c.size[k] >= rounded && c.size[k] / 2 <= rounded &&
            (best < 0 || c.size[k] < c.size[best]))
            best = k;
    if (best < 0) return nullptr;
    void* p = c.block[best];
    if (c.size[best] != rounded) c.oversized.emplace_back(p, c.size[best]);
    c.remove(best);
    return p;
}
// The true size of block p, allocated for `rounded` bytes.
size_t block_size(void* p, size_t rounded) {
    if (!VVIS_BLOCK_CACHE) return rounded;
    BlockCache& c = block_cache();
    std::lock_guard<std::mutex> lock(c.mutex);
    for (size_t i = 0; i < c.oversized.size(); ++i) {
        if (c.oversized[i].first == p) {
            const size_t size = c.oversized[i].second;
            c.oversized[i] = c.oversized.back();
            c.oversized.pop_back();
            return size;
        }
    }
    return rounded;
}
bool keep_cached(void* p, size_t size) {
    if (!VVIS_BLOCK_CACHE || size > kCacheBlock) return false;
    // Kept memory is not available to anything else: bounded by an eighth of what is.
    const uint64_t limit = size > kSmallBlock
                               ? std::min<uint64_t>(kCacheBytes, available_memory_bytes() / 8)
                               : uint64_t(kCacheBytes);
    if (size > limit) return false;
    std::vector<void*> evicted;
    {
        BlockCache& c = block_cache();
        std::lock_guard<std::mutex> lock(c.mutex);
        while (c.count > 0 && (c.count == kCacheSlots || c.bytes + size > limit)) {
            evicted.push_back(c.block[0]);
            c.remove(0);
        }
        c.block[c.count] = p, c.size[c.count] = size;
        ++c.count;
        c.bytes += size;
    }
    for (void* q : evicted) std::free(q);
    return true;
}
}  // namespace

void release_cached_blocks() {
    std::vector<void*> blocks;
    {
        BlockCache& c = block_cache();
        std::lock_guard<std::mutex> lock(c.mutex);
        while (c.count > 0) {
            blocks.push_back(c.block[0]);
            c.remove(0);
        }
    }
    for (void* q : blocks) std::free(q);
#ifdef __GLIBC__
    // And what the C heap holds free (glibc serves large requests from its heap once its
    // mmap threshold has grown): the next large allocation then gets fresh pages.
    malloc_trim(0);
#endif
}

void* allocate_large(size_t bytes) {
    if (bytes < kLargeThreshold) return ::operator new(bytes);
    if (bytes > size_t(-1) - kHugePage) throw std::bad_alloc();
    const size_t rounded = round_up(bytes);
    if (void* cached = take_cached(rounded)) return cached;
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

namespace {
constexpr size_t kArenaChunk = kHugePage;
}

ChunkArena::~ChunkArena() {
    for (const Chunk& c : chunks_) free_large(c.data, c.size);
}

void* ChunkArena::allocate(size_t bytes) {
    if (bytes > size_t(-1) - kArenaChunk) throw std::bad_alloc();
    std::lock_guard<std::mutex> lock(mutex_);
    chunks_.reserve(chunks_.size() + 1);  // so that no block is lost if this throws
    if (!VVIS_BLOCK_CACHE) {              // AddressSanitizer: a block of its own, of the exact size
        chunks_.push_back({static_cast<char*>(allocate_large(std::max<size_t>(bytes, 1))),
                           std::max<size_t>(bytes, 1)});
        used_ = chunks_.back().size;  // (never bumped into)
        return chunks_.back().data;
    }
    bytes = std::max<size_t>((bytes + 15) / 16 * 16, 16);
    if (chunks_.empty() || chunks_.back().size - used_ < bytes) {
        // A request over half a chunk gets a block of its own, kept before the last
        // chunk so that the last chunk's free room stays usable.
        if (bytes > kArenaChunk / 2) {
            const Chunk own{static_cast<char*>(allocate_large(bytes)), bytes};
            chunks_.insert(chunks_.empty() ? chunks_.end() : chunks_.end() - 1, own);
            if (chunks_.size() == 1) used_ = bytes;  // the only chunk: full
            return own.data;
        }
        chunks_.push_back({static_cast<char*>(allocate_large(kArenaChunk)), kArenaChunk});
        used_ = 0;
    }
    char* p = chunks_.back().data + used_;
    used_ += bytes;
    return p;
}

void ChunkArena::deallocate(void* p) {
    if (VVIS_BLOCK_CACHE || !p) return;
    std::lock_guard<std::mutex> lock(mutex_);
    for (size_t i = chunks_.size(); i-- > 0;) {
        if (chunks_[i].data == p) {
            free_large(chunks_[i].data, chunks_[i].size);
            chunks_.erase(chunks_.begin() + ptrdiff_t(i));
            return;
        }
    }
}

size_t ChunkArena::reserved_bytes() const {
    std::lock_guard<std::mutex> lock(mutex_);
    size_t n = 0;
    for (const Chunk& c : chunks_) n += c.size;
    return n;
}

void free_large(void* p, size_t bytes) {
    if (!p) return;
    if (bytes < kLargeThreshold) {
        ::operator delete(p);
        return;
    }
    if (!keep_cached(p, block_size(p, round_up(bytes)))) std::free(p);
}

}  // namespace vvis
