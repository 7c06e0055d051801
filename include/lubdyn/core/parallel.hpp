/// \file
/// \brief Contiguous ranges of a pass on a few threads, for the header parts of a step (the
/// assembly's pass over the pairs); the compiled solvers thread themselves with OpenMP.
#pragma once

#include <algorithm>
#include <cstddef>
#include <exception>
#include <thread>
#include <vector>

namespace lubdyn {

/// \brief How many of `threads` a pass over `items` should start so that each takes at least
/// `min_per_thread` of them (at least one).
inline int threads_for(std::size_t items, std::size_t min_per_thread, int threads) {
    return static_cast<int>(std::clamp<std::size_t>(items / std::max<std::size_t>(min_per_thread, 1), 1,
                                                    static_cast<std::size_t>(std::max(threads, 1))));
}

/// \brief Splits [0, n) into `threads` contiguous ranges of near-equal length and calls
/// `f(begin, end, thread)` for each: range 0 on the calling thread, the others on threads of
/// their own, started for the pass and joined before it returns (a start costs some tens of
/// microseconds, which a pass worth threading dwarfs). Rethrows the exception of the lowest
/// range that threw, after all have ended. With `threads` ≤ 1, one call on the caller.
template <class F>
void parallel_ranges(std::size_t n, int threads, F&& f) {
    const std::size_t t = std::min(static_cast<std::size_t>(std::max(threads, 1)), std::max<std::size_t>(n, 1));
    if (t == 1) {
        f(std::size_t{0}, n, 0);
        return;
    }
    std::vector<std::exception_ptr> errors(t);
    auto run = [&](std::size_t k) {
        try {
            f(n * k / t, n * (k + 1) / t, static_cast<int>(k));
        } catch (...) {
            errors[k] = std::current_exception();
        }
    };
    {
        std::vector<std::jthread> others;
        others.reserve(t - 1);
        for (std::size_t k = 1; k < t; ++k) others.emplace_back(run, k);
        run(0);
    }  // joined here
    for (const auto& e : errors) {
        if (e) std::rethrow_exception(e);
    }
}

}  // namespace lubdyn
