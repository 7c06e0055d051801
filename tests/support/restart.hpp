// Test helper: a simulation rebuilt from what a checkpoint of another holds, stepped beside it.
#pragma once

#include <catch2/catch.hpp>

namespace lubdyn::test {

/// \brief Steps `a` and its restart `b` together and checks that time, velocities and positions
/// stay equal bit for bit.
template <class Sim>
void check_steps_alike(Sim& a, Sim& b, int steps) {
    for (int k = 0; k < steps; ++k) {
        a.step();
        b.step();
    }
    CHECK(a.time() == b.time());
    CHECK(a.velocity() == b.velocity());
    bool same = true;
    for (std::size_t i = 0; i < a.positions().size(); ++i) same = same && a.positions()[i] == b.positions()[i];
    CHECK(same);
}

}  // namespace lubdyn::test
