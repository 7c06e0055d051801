/// \file
/// \brief A pair of particle indices with a stable identity.
#pragma once

#include <compare>
#include <cstdint>

namespace lubdyn {

/// \brief Particles i < j. The key (i, j) is the pair's identity: it does not change when the
/// neighbour list is rebuilt, so per-pair history (contact springs) can be keyed on it.
struct Pair {
    std::uint32_t i = 0;
    std::uint32_t j = 0;

    /// \brief One integer that orders pairs as (i, j) lexicographically.
    constexpr std::uint64_t key() const { return (std::uint64_t{i} << 32) | j; }
    friend constexpr auto operator<=>(const Pair&, const Pair&) = default;
};

}  // namespace lubdyn
