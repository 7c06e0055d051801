#include <lubdyn/stress/averaging.hpp>
#include <lubdyn/stress/jamming_fit.hpp>

#include <catch2/catch.hpp>

#include <random>

using namespace lubdyn;

TEST_CASE("averaging: blocking error of a correlated series matches its known value", "[stress]") {
    // AR(1) with unit variance: the variance of the mean of n samples is (1/n)(1 + ρ)/(1 − ρ)
    // for n ≫ correlation time.
    const double rho = 0.9;
    const std::size_t n = 1 << 17;
    const double exact = std::sqrt((1.0 + rho) / (1.0 - rho) / static_cast<double>(n));
    int within = 0;
    for (std::uint64_t seed = 1; seed <= 10; ++seed) {
        std::mt19937_64 rng(seed);
        std::normal_distribution<double> g;
        std::vector<double> x(n);
        double v = g(rng);
        for (auto& xi : x) {
            v = rho * v + std::sqrt(1.0 - rho * rho) * g(rng);
            xi = v;
        }
        const auto r = blocking_mean(x);
        INFO("estimate " << r.error << " exact " << exact << " blocks " << r.blocks);
        if (std::abs(r.error - exact) < 2.0 * r.error_of_error()) ++within;
        CHECK(r.blocks >= 64);
        CHECK(std::abs(r.mean) < 5.0 * exact);
    }
    CHECK(within >= 8);  // 2σ: expect about 9.5 of 10
    // A naive (uncorrelated) error would be √19 ≈ 4.4 times too small; blocking is not.
    std::vector<double> white(1000, 0.0);
    CHECK(std::isnan(blocking_mean(std::vector<double>(5, 1.0)).error));
    CHECK(blocking_mean(white).error == 0.0);
}

TEST_CASE("averaging: steady window and dt weighting", "[stress]") {
    SteadyAverager avg(1, 1.0, 0.5);
    const double before[] = {100.0};
    avg.add(0.5, 0.5, before);  // before the window: ignored
    const double a[] = {1.0}, b[] = {4.0};
    avg.add(1.0, 0.25, a);
    avg.add(1.25, 0.75, b);  // weights 1 : 3
    CHECK(avg.result(0).mean == Approx(3.25));
    CHECK(avg.covered() == Approx(1.0));
    CHECK_THROWS_AS(SteadyAverager(1, 0.0, 0.0), InvalidParameter);
}

TEST_CASE("jamming fit recovers known parameters from noisy synthetic data", "[stress]") {
    const double c = 1.3, phi_j = 0.585, lambda = 2.1;
    std::mt19937_64 rng(7);
    std::normal_distribution<double> noise(0.0, 0.03);
    std::vector<double> phi, eta, err;
    for (double p = 0.45; p < 0.571; p += 0.01) {
        phi.push_back(p);
        const double exact = c * std::pow(phi_j - p, -lambda);
        eta.push_back(exact * (1.0 + noise(rng)));
        err.push_back(0.03 * exact);
    }
    const JammingFit f = fit_jamming(phi, eta, err);
    INFO("c = " << f.c << " ± " << f.c_error << ", phi_J = " << f.phi_j << " ± " << f.phi_j_error << ", lambda = "
                << f.lambda << " ± " << f.lambda_error << ", chi2 = " << f.reduced_chi2);
    CHECK(std::abs(f.phi_j - phi_j) < 3.0 * f.phi_j_error);
    CHECK(std::abs(f.lambda - lambda) < 3.0 * f.lambda_error);
    CHECK(std::abs(f.c - c) < 3.0 * f.c_error);
    CHECK(f.phi_j_error < 0.01);
    CHECK(f.reduced_chi2 < 3.0);
    // Without errors the fit weights equally and scales its errors by the scatter.
    const JammingFit g = fit_jamming(phi, eta);
    CHECK(std::abs(g.phi_j - phi_j) < 3.0 * g.phi_j_error);
    CHECK_THROWS_AS(fit_jamming(std::vector<double>{0.5, 0.52}, std::vector<double>{10, 20}), InvalidParameter);
}
