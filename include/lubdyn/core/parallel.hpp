/// \file
/// \brief Contiguous ranges of a pass on a few threads, for the header parts of a step (the
/// assembly's pass over the pairs). OpenMP: the lubdyn target carries it to its users.
#pragma once

#include <algorithm>
#include <cstddef>
#include <exception>
#include <vector>

namespace lubdyn {

/// \brief How many of `threads` a pass over `items` should start so that each takes at least
/// `min_per_thread` of them (at least one).
inline int threads_for(std::size_t items, std::size_t min_per_thread, int threads) {
    return static_cast<int>(std::clamp<std::size_t>(items / std::max<std::size_t>(min_per_thread, 1), 1,
                                                    static_cast<std::size_t>(std::max(threads, 1))));
}

/// \brief Splits [0, n) into `threads` contiguous ranges of near-equal length and calls
/// `f(begin, end, range)` for each, range 0 … threads − 1, on an OpenMP team of that many
/// threads (the same pool as the compiled solvers', so that its threads, which spin for a while
/// after each region, are not joined by a second set), and returns when all are done. Rethrows
/// the exception of the lowest range that threw, after all have ended. With `threads` ≤ 1, one
/// call on the caller.
template <class F>
void parallel_ranges(std::size_t n, int threads, F&& f) {
    const std::size_t t = std::min(static_cast<std::size_t>(std::max(threads, 1)), std::max<std::size_t>(n, 1));
    if (t == 1) {
        f(std::size_t{0}, n, 0);
        return;
    }
    std::vector<std::exception_ptr> errors(t);
    const auto ranges = static_cast<std::ptrdiff_t>(t);
#pragma omp parallel for num_threads(static_cast<int>(t)) schedule(static, 1)
    for (std::ptrdiff_t k = 0; k < ranges; ++k) {
        const auto r = static_cast<std::size_t>(k);
        try {
            f(n * r / t, n * (r + 1) / t, static_cast<int>(k));
        } catch (...) {
            errors[r] = std::current_exception();
        }
    }
    for (const auto& e : errors) {
        if (e) std::rethrow_exception(e);
    }
}

}  // namespace lubdyn
