// The one parallel loop of the library: jobs 0 … count − 1 on up to
// `workers` threads (the caller's among them), each thread taking the next
// job until none is left or stop() holds. A job's exception is rethrown on
// the caller's thread once every thread has joined; if no thread can be
// had, the caller runs the rest itself. Which thread runs a job is not
// fixed, so jobs must not depend on it: every user of this loop produces
// the same result on any number of threads.
#pragma once
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
#include <system_error>
#include <thread>
#include <vector>

namespace gtri {

inline void parallel_jobs(size_t count, size_t workers, const std::function<void(size_t)>& job,
                          const std::function<bool()>& stop = nullptr) {
    std::atomic<size_t> next{0};
    std::mutex failure_mutex;
    std::exception_ptr failure;
    auto worker = [&] {
        try {
            for (size_t i; !(stop && stop()) && (i = next.fetch_add(1)) < count;) job(i);
        } catch (...) {
            std::lock_guard<std::mutex> lock(failure_mutex);
            if (!failure) failure = std::current_exception();
            next = count;  // the others stop taking jobs
        }
    };
    std::vector<std::thread> pool;
    for (size_t t = 1; t < std::min(workers, count); ++t) {
        try {
            pool.emplace_back(worker);
        } catch (const std::system_error&) {  // no more threads to be had: fewer workers
            break;
        }
    }
    worker();
    for (std::thread& t : pool) t.join();
    if (failure) std::rethrow_exception(failure);
}

}  // namespace gtri
