// pelt/core/context.hpp - what the engine hands to every heavy pelt call.
//
// A context names the allocator and the job system to use. It is a plain
// struct of pointers, cheap to copy; pelt keeps no global state besides the
// assertion handler.
#ifndef PELT_CORE_CONTEXT_HPP
#define PELT_CORE_CONTEXT_HPP

#include "pelt/core/config.hpp"
#include "pelt/core/jobs.hpp"
#include "pelt/core/memory.hpp"

#include <algorithm>
#include <cstddef>

PELT_NAMESPACE_BEGIN

struct context {
    const allocator* alloc = &default_allocator();
    job_system jobs{};

    template <class T>
    allocator_ref<T> allocator_for() const noexcept {
        return allocator_ref<T>(*alloc);
    }
    /// An empty pelt::vector that allocates through this context.
    template <class T>
    vector<T> make_vector() const {
        return vector<T>(allocator_for<T>());
    }
    template <class T>
    vector<T> make_vector(std::size_t n, const T& value = T()) const {
        return vector<T>(n, value, allocator_for<T>());
    }
};

/// A default context: global operator new, no job system.
inline const context& default_context() noexcept {
    static const context instance{};
    return instance;
}

/// Call body(begin, end) over [0, count) in chunks of `grain` items, through
/// the context's job system if it has one. Chunk boundaries depend only on
/// count and grain, so a deterministic body gives deterministic results.
template <class Body>
void parallel_for(const context& ctx, std::size_t count, std::size_t grain, Body&& body) {
    if (count == 0) return;
    if (grain == 0) grain = 1;
    const std::size_t chunks = (count + grain - 1) / grain;
    if (!ctx.jobs.parallel_for || chunks == 1) {
        for (std::size_t c = 0; c < chunks; ++c) body(c * grain, std::min(count, (c + 1) * grain));
        return;
    }
    struct payload {
        Body* body;
        std::size_t count;
        std::size_t grain;
    } data{&body, count, grain};
    ctx.jobs.parallel_for(
        ctx.jobs.user, chunks,
        [](void* task_data, std::size_t chunk) {
            auto* p = static_cast<payload*>(task_data);
            const std::size_t begin = chunk * p->grain;
            const std::size_t end = std::min(p->count, begin + p->grain);
            (*p->body)(begin, end);
        },
        &data);
}

PELT_NAMESPACE_END

#endif  // PELT_CORE_CONTEXT_HPP
