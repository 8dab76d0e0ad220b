// core/memory.h: the large-block allocator's reuse of freed blocks (a TF edit's rebuilt
// shear-warp encodings, a renderer's image each frame) and its bounds.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <utility>
#include <vector>

#include "core/memory.h"

namespace vvis {
namespace {

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kBlockCache = false;  // off under AddressSanitizer (memory.cpp)
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kBlockCache = false;
#else
constexpr bool kBlockCache = true;
#endif
#else
constexpr bool kBlockCache = true;
#endif

constexpr size_t kMiB = size_t(1) << 20;

TEST(Memory, AFreedBlockServesTheNextRequestItHolds) {
    if (!kBlockCache) GTEST_SKIP() << "the block cache is off under AddressSanitizer";
    release_cached_blocks();
    void* a = allocate_large(20 * kMiB);
    std::memset(a, 1, 20 * kMiB);
    free_large(a, 20 * kMiB);
    // Smaller, but more than half: the same block (no fresh pages to fault in).
    void* b = allocate_large(18 * kMiB);
    EXPECT_EQ(b, a);
    std::memset(b, 2, 18 * kMiB);
    // Its whole size is remembered: freed as an 18 MiB buffer, it still holds 20 MiB.
    free_large(b, 18 * kMiB);
    void* c = allocate_large(20 * kMiB);
    EXPECT_EQ(c, a);
    std::memset(c, 3, 20 * kMiB);
    // A request of less than half the block does not take it (nor one larger than it).
    free_large(c, 20 * kMiB);
    void* small = allocate_large(4 * kMiB);
    void* large = allocate_large(24 * kMiB);
    EXPECT_NE(small, a);
    EXPECT_NE(large, a);
    std::memset(small, 4, 4 * kMiB);
    std::memset(large, 5, 24 * kMiB);
    void* again = allocate_large(12 * kMiB);  // the kept 20 MiB block
    EXPECT_EQ(again, a);
    free_large(again, 12 * kMiB);
    free_large(small, 4 * kMiB);
    free_large(large, 24 * kMiB);
    release_cached_blocks();
}

TEST(Memory, TheSmallestBlockThatHoldsARequestIsTaken) {
    if (!kBlockCache) GTEST_SKIP() << "the block cache is off under AddressSanitizer";
    release_cached_blocks();
    void* big = allocate_large(30 * kMiB);
    void* mid = allocate_large(16 * kMiB);
    free_large(big, 30 * kMiB);
    free_large(mid, 16 * kMiB);
    void* p = allocate_large(15 * kMiB);
    EXPECT_EQ(p, mid);
    void* q = allocate_large(15 * kMiB);
    EXPECT_EQ(q, big);
    free_large(p, 15 * kMiB);
    free_large(q, 15 * kMiB);
    release_cached_blocks();
}

TEST(Memory, LargeVectorsReuseAndStayUsable) {
    release_cached_blocks();
    for (int round = 0; round < 6; ++round) {
        // Sizes that move up and down by less than half, as encodings after TF edits.
        const size_t n = size_t(3 + round % 3) * kMiB;
        LargeVector<uint32_t> v(n, uint32_t(round));
        for (size_t i = 0; i < n; i += 4096) ASSERT_EQ(v[i], uint32_t(round));
        v.back() = 7;
        ASSERT_EQ(v.back(), 7u);
    }
    release_cached_blocks();
}

// ChunkArena: every request 16-byte aligned and apart from the others (patterns written into
// each survive all later requests), a request over half a chunk included.
TEST(Memory, ArenaRequestsAreAlignedAndApart) {
    ChunkArena arena;
    std::vector<std::pair<unsigned char*, size_t>> blocks;
    size_t total = 0;
    for (int k = 0; k < 3000; ++k) {
        const size_t bytes = k == 1234 ? 3 * kMiB / 2 : size_t(k * 37 % 2900);
        auto* p = static_cast<unsigned char*>(arena.allocate(bytes));
        ASSERT_EQ(reinterpret_cast<uintptr_t>(p) % 16, 0u) << k;
        std::memset(p, k & 255, bytes);
        blocks.emplace_back(p, bytes);
        total += bytes;
    }
    int64_t wrong = 0;
    for (size_t k = 0; k < blocks.size(); ++k)
        for (size_t i = 0; i < blocks[k].second; ++i) wrong += blocks[k].first[i] != (k & 255);
    EXPECT_EQ(wrong, 0);
    // The requests rounded up to 16 bytes, plus at most one partly used chunk and the block
    // of its own (under AddressSanitizer: the requests exactly).
    EXPECT_GE(arena.reserved_bytes(), total);
    EXPECT_LE(arena.reserved_bytes(), total + 16 * blocks.size() + 4 * kMiB);
}

// ArenaVector: grows in its arena, keeps the arena when moved, is copied to the heap, and
// without an arena is an ordinary vector on the heap.
TEST(Memory, ArenaVectorsGrowMoveAndFallBackToTheHeap) {
    ChunkArena arena;
    ArenaVector<int64_t> a{ArenaAllocator<int64_t>(&arena)};
    for (int64_t i = 0; i < 100000; ++i) a.push_back(i * 3);
    ArenaVector<int64_t> b;
    b = std::move(a);
    EXPECT_EQ(b.get_allocator().arena, &arena);
    ASSERT_EQ(b.size(), 100000u);
    for (int64_t i = 0; i < 100000; i += 997) ASSERT_EQ(b[size_t(i)], i * 3);
    const ArenaVector<int64_t> copy = b;  // a copy lives on the heap
    EXPECT_EQ(copy.get_allocator().arena, nullptr);
    EXPECT_EQ(copy, b);
    ArenaVector<int32_t> heap(1000, 5);
    EXPECT_EQ(heap.get_allocator().arena, nullptr);
    heap.resize(50000, 6);
    EXPECT_EQ(heap[999], 5);
    EXPECT_EQ(heap.back(), 6);
}

}  // namespace
}  // namespace vvis
