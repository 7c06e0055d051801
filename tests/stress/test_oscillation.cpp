// Oscillatory shear's strain history and the Fourier analysis of a cycle: against closed forms
// and against direct quadrature in the phase of the same signal.
#include <lubdyn/stress/oscillation.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <functional>
#include <numbers>

using namespace lubdyn;

namespace {

constexpr double pi = std::numbers::pi;

// The flow-frame values along a cycle as functions of the phase: η(θ) for the shear quantity,
// N(θ) for the normal one. Samples `per_quarter` uniform in accumulated strain per quarter, with
// two samples at each turning point: the values arriving (θ → π/2 from below) and leaving.
CycleHarmonics::Result sampled(const OscillatoryShear& flow, int per_quarter, const std::function<double(double, int)>& eta,
                               const std::function<double(double, int)>& normal) {
    CycleHarmonics cycle(flow, 1, 1);
    const double h = flow.amplitude / per_quarter;
    for (int k = 0; k <= 4 * per_quarter; ++k) {
        const double a = k * h, theta = flow.phase(a);
        const int leg = flow.direction(a, 1e-12);  // arriving at a turning point
        cycle.add(a, std::vector<double>{eta(theta, leg), normal(theta, leg)});
        if (flow.turns_at(a, 1e-12)) cycle.add(a, std::vector<double>{eta(theta, -leg), normal(theta, -leg)});
    }
    return cycle.result();
}

// (1/π)∫ f(θ) dθ over the cycle by the mid-point rule in θ, with the leg's direction from θ.
double by_phase(const std::function<double(double, int)>& f) {
    const int n = 400000;
    double sum = 0.0;
    for (int k = 0; k < n; ++k) {
        const double theta = 2.0 * pi * (k + 0.5) / n;
        const int leg = std::cos(theta) >= 0.0 ? 1 : -1;
        sum += f(theta, leg);
    }
    return sum * (2.0 * pi / n) / pi;
}

}  // namespace

TEST_CASE("oscillatory shear: the phase map, its inverse, the direction and the turning points", "[oscillation]") {
    const OscillatoryShear flow{.amplitude = 0.3};
    REQUIRE(flow.period() == Approx(1.2));
    for (double theta : {0.0, 0.4, 0.5 * pi, 2.0, 1.5 * pi, 5.0, 2.0 * pi}) {
        CHECK(flow.phase(flow.cycle_strain(theta)) == Approx(theta).margin(1e-12));
        // The signed strain γ₀ sin θ: forward, back through 0 to −γ₀, forward to 0.
        const double a = flow.cycle_strain(theta);
        const double signed_strain = a <= 0.3 ? a : (a <= 0.9 ? 0.6 - a : a - 1.2);
        CHECK(signed_strain == Approx(0.3 * std::sin(theta)).margin(1e-12));
    }
    CHECK(flow.direction(0.0, 1e-12) == 1);
    CHECK(flow.direction(0.3, 1e-12) == 1);  // arriving at +γ₀
    CHECK(flow.direction(0.31, 1e-12) == -1);
    CHECK(flow.direction(0.9, 1e-12) == -1);  // arriving at −γ₀
    CHECK(flow.direction(0.91, 1e-12) == 1);
    CHECK(flow.direction(1.2, 1e-12) == 1);
    CHECK(flow.direction(1.55, 1e-12) == -1);  // the second cycle
    CHECK(flow.turns_at(0.3, 1e-12));
    CHECK(flow.turns_at(0.9, 1e-12));
    CHECK(flow.turns_at(1.5, 1e-12));
    CHECK_FALSE(flow.turns_at(0.6, 1e-12));
    CHECK_FALSE(flow.turns_at(1.2, 1e-12));
    CHECK(flow.elapsed_phase(1.2, 1e-12) == Approx(2.0 * pi));
    CHECK(flow.elapsed_phase(1.5, 1e-12) == Approx(2.5 * pi));
    CHECK_THROWS_AS(OscillatoryShear{.amplitude = 0.0}.validate(), InvalidParameter);
}

TEST_CASE("a constant viscosity is a purely viscous cycle: G' = 0, G'' = eta, no higher harmonics", "[oscillation]") {
    const OscillatoryShear flow{.amplitude = 0.5};
    const auto r = sampled(flow, 5, [](double, int) { return 2.5; }, [](double, int) { return 1.5; });
    const auto& g = r.shear[0];
    CHECK(g[0] == Approx(0.0).margin(1e-12));  // G′₁
    CHECK(g[1] == Approx(2.5).epsilon(1e-12)); // G″₁ = ω η
    for (int n = 2; n < 6; ++n) CHECK(g[n] == Approx(0.0).margin(1e-12));
    // A constant N in the flow's frame is N|γ̇| in the lab: mean 2N/π, cos 2θ coefficient 4N/(3π).
    CHECK(r.normal[0][0] == Approx(2.0 * 1.5 / pi).epsilon(1e-12));
    CHECK(r.normal[0][1] == Approx(4.0 * 1.5 / (3.0 * pi)).epsilon(1e-12));
    CHECK(r.normal[0][2] == Approx(0.0).margin(1e-12));
    CHECK(r.samples == 4 * 5 + 1 + 2);
}

TEST_CASE("a viscosity that lags the strain stores energy: G' = 4d/(3 pi) for eta = c + s d gamma/gamma0", "[oscillation]") {
    // Linear in the strain on each leg (s = ±1 its direction), so linear interpolation in the
    // accumulated strain is exact; it jumps from c + d to c − d where the flow turns at +γ₀.
    const OscillatoryShear flow{.amplitude = 0.2};
    const double c = 3.0, d = 0.7;
    auto eta = [&](double theta, int leg) { return c + leg * d * std::sin(theta); };
    const auto r = sampled(flow, 3, eta, [](double, int) { return 0.0; });
    CHECK(r.shear[0][0] == Approx(4.0 * d / (3.0 * pi)).epsilon(1e-12));
    CHECK(r.shear[0][1] == Approx(c).epsilon(1e-12));
    CHECK(r.shear[0][2] == Approx(by_phase([&](double t, int leg) { return eta(t, leg) * std::cos(t) * std::sin(3 * t); })).margin(1e-9));
}

TEST_CASE("a nonlinear cycle's harmonics converge to direct quadrature in the phase at second order", "[oscillation]") {
    const OscillatoryShear flow{.amplitude = 1.0};
    // A smooth function of the strain on each leg, not linear: interpolation error ∝ h².
    auto eta = [](double theta, int leg) {
        const double g = std::sin(theta);
        return 2.0 + 0.5 * g * g + leg * (0.3 * g + 0.2 * g * g * g) + 0.1 * std::exp(-leg * g);
    };
    auto normal = [](double theta, int leg) { return -1.0 + 0.4 * std::sin(theta) * leg + 0.3 * std::pow(std::sin(theta), 2); };
    using Weight = double (*)(double);
    const Weight shear_weights[6] = {[](double t) { return std::sin(t); },     [](double t) { return std::cos(t); },
                                     [](double t) { return std::sin(3 * t); }, [](double t) { return std::cos(3 * t); },
                                     [](double t) { return std::sin(5 * t); }, [](double t) { return std::cos(5 * t); }};
    double exact[6], exact_normal[3];
    for (int n = 0; n < 6; ++n) exact[n] = by_phase([&](double t, int leg) { return eta(t, leg) * std::cos(t) * shear_weights[n](t); });
    exact_normal[0] = 0.5 * by_phase([&](double t, int leg) { return normal(t, leg) * std::abs(std::cos(t)); });
    exact_normal[1] = by_phase([&](double t, int leg) { return normal(t, leg) * std::abs(std::cos(t)) * std::cos(2 * t); });
    exact_normal[2] = by_phase([&](double t, int leg) { return normal(t, leg) * std::abs(std::cos(t)) * std::sin(2 * t); });
    double previous = 0.0;
    for (int per_quarter : {8, 16, 32}) {
        const auto r = sampled(flow, per_quarter, eta, normal);
        double error = 0.0;
        for (int n = 0; n < 6; ++n) error = std::max(error, std::abs(r.shear[0][n] - exact[n]));
        for (int n = 0; n < 3; ++n) error = std::max(error, std::abs(r.normal[0][n] - exact_normal[n]));
        INFO("samples per quarter " << per_quarter << ": largest error " << error);
        CHECK(error < 2e-3);
        if (previous > 0.0) CHECK(previous / error > 3.5);  // second order
        previous = error;
    }
}

TEST_CASE("a cycle's samples round trip through its state, and bad samples are refused", "[oscillation]") {
    const OscillatoryShear flow{.amplitude = 0.1};
    CycleHarmonics cycle(flow, 2, 1);
    cycle.add(0.0, std::vector<double>{1.0, 2.0, 3.0});
    cycle.add(0.05, std::vector<double>{1.5, 2.5, 3.5});
    CycleHarmonics copy(flow, 2, 1);
    copy.restore(cycle.state());
    CHECK(copy.state() == cycle.state());
    CHECK_THROWS_AS(cycle.add(0.04, std::vector<double>{1.0, 2.0, 3.0}), InvalidParameter);  // backwards
    CHECK_THROWS_AS(cycle.add(0.06, std::vector<double>{1.0, 2.0}), InvalidParameter);      // a value short
    CHECK_THROWS_AS(cycle.result(), InvalidParameter);                                       // not a whole cycle
    CHECK_THROWS_AS(copy.restore(std::vector<double>{2.0, 0.0}), InvalidParameter);
}
