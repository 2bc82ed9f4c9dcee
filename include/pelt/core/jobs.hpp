// pelt/core/jobs.hpp - the job-system hook.
//
// pelt never starts a thread. Heavy loops call `pelt::parallel_for(ctx, ...)`,
// which hands the range to the engine's job system when the context has one
// and runs it inline otherwise. Work is split into fixed chunks that do not
// depend on the number of workers, so results are the same with or without a
// job system.
#ifndef PELT_CORE_JOBS_HPP
#define PELT_CORE_JOBS_HPP

#include "pelt/core/config.hpp"

#include <cstddef>

PELT_NAMESPACE_BEGIN

struct job_system {
    /// Run task(task_data, chunk) for every chunk in [0, chunk_count), in any
    /// order, possibly concurrently, and return when all have finished.
    /// Null means "run sequentially on the calling thread".
    void (*parallel_for)(void* user, std::size_t chunk_count, void (*task)(void* task_data, std::size_t chunk),
                         void* task_data) = nullptr;
    void* user = nullptr;
};

PELT_NAMESPACE_END

#endif  // PELT_CORE_JOBS_HPP
