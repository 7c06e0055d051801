// Must not compile: a contact law without next_state() is rejected by the ContactLaw concept.
#include <lubdyn/simulation/simulation.hpp>

struct NoHistoryUpdate {
    struct State {
        friend bool operator==(const State&, const State&) = default;
    };
    static constexpr bool tracks_history = false;
    void validate() const {}
    lubdyn::ContactForce force(const lubdyn::PairGeometry&, const State&) const { return {}; }
};

int main() {
    lubdyn::Simulation<3, lubdyn::SqueezeOnly, NoHistoryUpdate, lubdyn::Euler, lubdyn::MaxDisplacement>* s = nullptr;
    return s != nullptr;
}
