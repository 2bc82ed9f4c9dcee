#include "pelt/core/context.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <numeric>

namespace {

struct counting_heap {
    std::size_t allocations = 0, deallocations = 0, live_bytes = 0;
    static void* allocate(std::size_t size, std::size_t alignment, void* user) {
        auto* h = static_cast<counting_heap*>(user);
        ++h->allocations;
        h->live_bytes += size;
        return std::aligned_alloc(alignment < sizeof(void*) ? sizeof(void*) : alignment,
                                  (size + alignment - 1) / alignment * alignment);
    }
    static void deallocate(void* p, std::size_t size, std::size_t, void* user) {
        auto* h = static_cast<counting_heap*>(user);
        ++h->deallocations;
        h->live_bytes -= size;
        std::free(p);
    }
};

// A job system that runs chunks in reverse order, to show the result does not
// depend on the order chunks run in.
struct reverse_jobs {
    std::size_t calls = 0;
    static void run(void* user, std::size_t chunks, void (*task)(void*, std::size_t), void* data) {
        static_cast<reverse_jobs*>(user)->calls++;
        for (std::size_t c = chunks; c-- > 0;) task(data, c);
    }
};

}  // namespace

TEST(context, vectors_allocate_through_the_hook) {
    counting_heap heap;
    pelt::allocator table{&counting_heap::allocate, &counting_heap::deallocate, &heap};
    pelt::context ctx;
    ctx.alloc = &table;
    {
        auto v = ctx.make_vector<double>(1000, 1.5);
        EXPECT_EQ(v.size(), 1000u);
        EXPECT_GE(heap.allocations, 1u);
        EXPECT_GE(heap.live_bytes, 1000 * sizeof(double));
    }
    EXPECT_EQ(heap.allocations, heap.deallocations);
    EXPECT_EQ(heap.live_bytes, 0u);
}

TEST(context, parallel_for_covers_range_once_with_and_without_jobs) {
    for (int with_jobs = 0; with_jobs < 2; ++with_jobs) {
        reverse_jobs jobs;
        pelt::context ctx;
        if (with_jobs) ctx.jobs = pelt::job_system{&reverse_jobs::run, &jobs};
        std::vector<int> hits(1003, 0);
        pelt::parallel_for(ctx, hits.size(), 64, [&](std::size_t b, std::size_t e) {
            EXPECT_LE(e - b, 64u);
            for (std::size_t i = b; i < e; ++i) hits[i]++;
        });
        for (int h : hits) ASSERT_EQ(h, 1);
        EXPECT_EQ(jobs.calls, with_jobs ? 1u : 0u);
    }
}

TEST(context, parallel_for_empty_range_does_nothing) {
    int calls = 0;
    pelt::parallel_for(pelt::default_context(), 0, 16, [&](std::size_t, std::size_t) { ++calls; });
    EXPECT_EQ(calls, 0);
}
