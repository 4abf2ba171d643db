// The one parallel-for of ClearView, for every layer above the data types (segmentation filters,
// the body mask, render's brick maxima): [0, n) cut into contiguous ranges, a few per thread,
// worked by std::threads (one of them the caller) taking the next range as they finish. A range
// that throws stops the others after their current range, and the first exception is rethrown
// in the caller once every thread has ended: a bad_alloc in a worker is the caller's error, never
// std::terminate. Every item is computed by the same code whatever the split, so results do not
// depend on the number of threads (tests/unit/SegmentPrepTest.cpp checks them bit for bit).
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <system_error>
#include <thread>
#include <vector>

namespace clearview {

namespace detail {
inline std::atomic<int>& threadOverride() {
    static std::atomic<int> n{0};
    return n;
}
// The least work (voxels) worth a thread of its own: below it, starting and joining the thread
// (which waits for a core when the machine is busy) would cost more than the work saves.
inline std::atomic<std::size_t>& grain() {
    static std::atomic<std::size_t> n{std::size_t(1) << 17};
    return n;
}
}  // namespace detail

// The threads a loop may use: the hardware's cores, or what setWorkerThreads() set.
inline int workerThreads() {
    const int set = detail::threadOverride().load();
    if (set > 0)
        return set;
    return std::max(1, int(std::thread::hardware_concurrency()));
}

// For tests and benchmarks: 0 threads goes back to the hardware's cores; `grainVoxels` is the
// least work given a thread (tests set 1 to split even tiny fields).
inline void setWorkerThreads(int n, std::size_t grainVoxels = std::size_t(1) << 17) {
    detail::threadOverride().store(std::max(0, n));
    detail::grain().store(std::max<std::size_t>(1, grainVoxels));
}

// How many threads parallelFor() gives n items of `voxels` work together.
inline int threadsFor(int n, std::size_t voxels) {
    const std::size_t worth = std::max<std::size_t>(1, voxels / detail::grain().load());
    return int(
        std::min<std::size_t>(std::size_t(std::max(1, std::min(workerThreads(), n))), worth));
}

// Calls f(begin, end, worker) on disjoint ranges covering [0, n) on up to `threads` threads,
// `worker` in [0, threads) naming the thread (for scratch memory of its own); rethrows the first
// exception a range threw once all have ended. The ranges are handed out a few per thread, each to
// the next thread free: where items differ in cost (lines of a distance transform that meet the
// segment and lines that do not), no thread waits long for the others.
template <typename F>
void parallelRanges(int n, int threads, F&& f) {
    threads = std::max(1, std::min(threads, n));
    if (threads <= 1) {
        if (n > 0)
            f(0, n, 0);
        return;
    }
    constexpr int kRangesPerThread = 8;
    const int ranges = std::min(n, threads * kRangesPerThread);
    std::atomic<int> next{0};
    std::vector<std::exception_ptr> errors(static_cast<std::size_t>(threads));
    auto work = [&](int t) {
        try {
            for (int r; (r = next.fetch_add(1)) < ranges;)
                f(int(long(n) * r / ranges), int(long(n) * (r + 1) / ranges), t);
        } catch (...) {
            errors[std::size_t(t)] = std::current_exception();
            next.store(ranges);  // the others stop after their current range
        }
    };
    std::vector<std::thread> pool;
    pool.reserve(std::size_t(threads - 1));
    for (int t = 0; t + 1 < threads; ++t) {
        try {
            pool.emplace_back(work, t);
        } catch (const std::system_error&) {
            break;  // no thread to be had: the ranges go to the threads there are
        }
    }
    work(threads - 1);
    for (std::thread& th : pool)
        th.join();
    for (const std::exception_ptr& e : errors)
        if (e)
            std::rethrow_exception(e);
}

// Calls f(begin, end) on disjoint ranges covering [0, n), concurrently when the work (`voxels`,
// all items together) is worth it (threadsFor), as parallelRanges does.
template <typename F>
void parallelFor(int n, std::size_t voxels, F&& f) {
    parallelRanges(n, threadsFor(n, voxels), [&f](int begin, int end, int) { f(begin, end); });
}

}  // namespace clearview
