// A small persistent thread pool behind pelt's job-system hook. pelt itself
// never starts threads; an application (this one) hands it a job system.
// Chunks are claimed from an atomic counter; the caller works too.
#ifndef PELT_CREATURE_THREAD_POOL_HPP
#define PELT_CREATURE_THREAD_POOL_HPP

#include <pelt/core/jobs.hpp>

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <mutex>
#include <thread>
#include <vector>

namespace creature {

class thread_pool {
public:
    explicit thread_pool(unsigned workers) {
        for (unsigned i = 0; i < workers; ++i) threads_.emplace_back([this] { work(); });
    }
    ~thread_pool() {
        {
            std::lock_guard<std::mutex> lock(mutex_);
            stop_ = true;
        }
        wake_.notify_all();
        for (std::thread& t : threads_) t.join();
    }
    thread_pool(const thread_pool&) = delete;
    thread_pool& operator=(const thread_pool&) = delete;

    pelt::job_system job_system() {
        pelt::job_system js;
        if (!threads_.empty()) {
            js.parallel_for = &thread_pool::dispatch;
            js.user = this;
        }
        return js;
    }
    std::size_t size() const { return threads_.size() + 1; }

private:
    static void dispatch(void* user, std::size_t chunks, void (*task)(void*, std::size_t), void* data) {
        static_cast<thread_pool*>(user)->run(chunks, task, data);
    }

    void run(std::size_t chunks, void (*task)(void*, std::size_t), void* data) {
        if (chunks <= 1) {
            for (std::size_t c = 0; c < chunks; ++c) task(data, c);
            return;
        }
        {
            std::lock_guard<std::mutex> lock(mutex_);
            task_ = task;
            data_ = data;
            chunks_ = chunks;
            next_.store(0);
            done_ = 0;
            ++generation_;
        }
        wake_.notify_all();
        const std::size_t mine = drain();
        std::unique_lock<std::mutex> lock(mutex_);
        done_ += mine;
        finished_.wait(lock, [&] { return done_ == chunks_; });
        task_ = nullptr;
    }

    std::size_t drain() {
        std::size_t n = 0;
        for (;;) {
            const std::size_t c = next_.fetch_add(1);
            if (c >= chunks_) break;
            task_(data_, c);
            ++n;
        }
        return n;
    }

    void work() {
        std::size_t seen = 0;
        for (;;) {
            {
                std::unique_lock<std::mutex> lock(mutex_);
                wake_.wait(lock, [&] { return stop_ || (generation_ != seen && task_ != nullptr); });
                if (stop_) return;
                seen = generation_;
            }
            const std::size_t n = drain();
            {
                std::lock_guard<std::mutex> lock(mutex_);
                done_ += n;
                if (done_ == chunks_) finished_.notify_all();
            }
        }
    }

    std::vector<std::thread> threads_;
    std::mutex mutex_;
    std::condition_variable wake_, finished_;
    bool stop_ = false;
    std::size_t generation_ = 0;
    void (*task_)(void*, std::size_t) = nullptr;
    void* data_ = nullptr;
    std::size_t chunks_ = 0, done_ = 0;
    std::atomic<std::size_t> next_{0};
};

}  // namespace creature

#endif  // PELT_CREATURE_THREAD_POOL_HPP
