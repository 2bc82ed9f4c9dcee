// What a game engine hands pelt: its heap (a counting allocator) and its job
// pool (worker threads that pelt's parallel loops run on). Nothing here is
// pelt's: an engine has these already and fills pelt::context with them.
#ifndef PELT_ENGINE_IRRLICHT_SERVICES_HPP
#define PELT_ENGINE_IRRLICHT_SERVICES_HPP

#include <pelt/core/context.hpp>

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <mutex>
#include <thread>
#include <vector>

namespace engine {

/// The engine's heap: malloc-backed, thread-safe counters of calls and bytes.
class heap {
public:
    pelt::allocator table() {
        pelt::allocator a;
        a.allocate = &heap::allocate;
        a.deallocate = &heap::deallocate;
        a.user = this;
        return a;
    }
    std::size_t allocations() const { return allocations_.load(); }
    std::size_t live_bytes() const { return live_.load(); }
    std::size_t peak_bytes() const { return peak_.load(); }

private:
    static void* allocate(std::size_t size, std::size_t alignment, void* user) {
        heap* h = static_cast<heap*>(user);
        const std::size_t a = alignment < alignof(std::max_align_t) ? alignof(std::max_align_t) : alignment;
        void* p = std::aligned_alloc(a, (size + a - 1) / a * a);
        if (!p) return nullptr;
        h->allocations_.fetch_add(1);
        const std::size_t now = h->live_.fetch_add(size) + size;
        std::size_t peak = h->peak_.load();
        while (now > peak && !h->peak_.compare_exchange_weak(peak, now)) {
        }
        return p;
    }
    static void deallocate(void* p, std::size_t size, std::size_t, void* user) {
        if (!p) return;
        static_cast<heap*>(user)->live_.fetch_sub(size);
        std::free(p);
    }

    std::atomic<std::size_t> allocations_{0}, live_{0}, peak_{0};
};

/// A small job pool: `workers` threads plus the caller claim chunks from an
/// atomic counter. It allocates only when it starts its threads, so pelt's
/// parallel loops run without touching any heap. A loop started from inside
/// a job runs inline (pelt's chunks do not depend on who runs them).
class job_pool {
public:
    explicit job_pool(unsigned workers) {
        for (unsigned i = 0; i < workers; ++i) threads_.emplace_back([this] { work(); });
    }
    ~job_pool() {
        {
            std::lock_guard<std::mutex> lock(mutex_);
            stop_ = true;
        }
        wake_.notify_all();
        for (std::thread& t : threads_) t.join();
    }
    job_pool(const job_pool&) = delete;
    job_pool& operator=(const job_pool&) = delete;

    pelt::job_system job_system() {
        pelt::job_system js;
        js.parallel_for = &job_pool::dispatch;
        js.user = this;
        return js;
    }
    std::size_t loops() const { return loops_.load(); }
    std::size_t chunks_on_workers() const { return worker_chunks_.load(); }
    unsigned workers() const { return static_cast<unsigned>(threads_.size()); }

private:
    static void dispatch(void* user, std::size_t chunks, void (*task)(void*, std::size_t), void* data) {
        static_cast<job_pool*>(user)->run(chunks, task, data);
    }

    static bool& inside_job() {
        static thread_local bool inside = false;
        return inside;
    }

    void run(std::size_t chunks, void (*task)(void*, std::size_t), void* data) {
        loops_.fetch_add(1);
        if (chunks <= 1 || threads_.empty() || inside_job() || chunks >= 0xFFFFFFFFu) {
            for (std::size_t c = 0; c < chunks; ++c) task(data, c);
            return;
        }
        std::lock_guard<std::mutex> one_loop(run_mutex_);  // one loop at a time from outside
        job j{task, data, chunks, 0};
        {
            std::lock_guard<std::mutex> lock(mutex_);
            j.generation = ++generation_;
            job_ = j;
            pending_.store(chunks);
            // The claim counter carries the loop's generation: a worker still
            // holding the previous loop cannot take a chunk of this one.
            next_.store(std::uint64_t(j.generation) << 32);
        }
        wake_.notify_all();
        inside_job() = true;
        claim(j, false);
        inside_job() = false;
        std::unique_lock<std::mutex> lock(mutex_);
        done_.wait(lock, [this] { return pending_.load() == 0; });
    }

    struct job {
        void (*task)(void*, std::size_t);
        void* data;
        std::size_t chunks;
        std::uint32_t generation;
    };

    void claim(const job& j, bool worker) {
        for (;;) {
            std::uint64_t v = next_.load();
            std::size_t c = 0;
            for (;;) {
                if (std::uint32_t(v >> 32) != j.generation) return;
                c = std::size_t(v & 0xFFFFFFFFu);
                if (c >= j.chunks) return;
                if (next_.compare_exchange_weak(v, v + 1)) break;
            }
            j.task(j.data, c);
            if (worker) worker_chunks_.fetch_add(1);
            if (pending_.fetch_sub(1) == 1) {
                std::lock_guard<std::mutex> lock(mutex_);
                done_.notify_all();
            }
        }
    }

    void work() {
        std::uint32_t seen = 0;
        inside_job() = true;
        for (;;) {
            job j;
            {
                std::unique_lock<std::mutex> lock(mutex_);
                wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
                if (stop_) return;
                seen = generation_;
                j = job_;
            }
            claim(j, true);
        }
    }

    std::vector<std::thread> threads_;
    std::mutex mutex_, run_mutex_;
    std::condition_variable wake_, done_;
    job job_{nullptr, nullptr, 0, 0};
    std::atomic<std::uint64_t> next_{0};
    std::atomic<std::size_t> pending_{0};
    std::uint32_t generation_ = 0;
    bool stop_ = false;
    std::atomic<std::size_t> loops_{0}, worker_chunks_{0};
};

}  // namespace engine

#endif  // PELT_ENGINE_IRRLICHT_SERVICES_HPP
