#include <lubdyn/hydro/lubrication.hpp>

#include <catch2/catch.hpp>

#include <cmath>

using namespace lubdyn;

TEST_CASE("resistance scalars: leading coefficients at equal size", "[hydro]") {
    const auto c = leading_coefficients(1.0);
    CHECK(c.XA11 == Approx(1.0 / 4));
    CHECK(c.YA11 == Approx(1.0 / 6));
    CHECK(c.YB11 == Approx(-1.0 / 4));
    CHECK(c.YC11 == Approx(1.0 / 5));
    CHECK(c.YC12 == Approx(1.0 / 20));
    CHECK(c.XG11 == Approx(3.0 / 8));
    CHECK(c.YG11 == Approx(1.0 / 8));
    CHECK(c.YH11 == Approx(1.0 / 40));
    CHECK(c.YH12 == Approx(1.0 / 10));
    CHECK(c.XM11 == Approx(3.0 / 20));
    CHECK(c.XM12 == Approx(3.0 / 20));
    CHECK(c.YM11 == Approx(3.0 / 25));
    CHECK(c.YM12 == Approx(3.0 / 100));
    CHECK(c.XA12 == -c.XA11);
    CHECK(c.YB12 == -c.YB11);
    CHECK(c.XG12 == -c.XG11);
}

TEST_CASE("resistance scalars: leading coefficients at size ratios 1.4 and 1/1.4", "[hydro]") {
    struct Expected { double l, XA11, YA11, YB11, YC11, YC12, XG11, YG11, YH11, YH12, XM11, XM12, YM11, YM12; };
    // The table of MODEL.md section 3 evaluated separately.
    const Expected cases[] = {
        {1.4, 0.283564814814815, 0.197685185185185, -0.2625, 0.233333333333333, 0.0816666666666667,
         0.425347222222222, 0.165277777777778, 0.0145833333333333, 0.18375, 0.170138888888889,
         0.238194444444444, 0.180833333333333, 0.0571666666666666},
        {1.0 / 1.4, 0.202546296296296, 0.141203703703704, -0.229166666666667, 0.166666666666667,
         0.0297619047619048, 0.303819444444444, 0.0972222222222222, 0.03125, 0.0520833333333333,
         0.121527777777778, 0.0868055555555555, 0.0791666666666666, 0.0208333333333333}};
    for (const auto& e : cases) {
        const auto c = leading_coefficients(e.l);
        INFO("lambda = " << e.l);
        CHECK(c.XA11 == Approx(e.XA11));
        CHECK(c.YA11 == Approx(e.YA11));
        CHECK(c.YB11 == Approx(e.YB11));
        CHECK(c.YC11 == Approx(e.YC11));
        CHECK(c.YC12 == Approx(e.YC12));
        CHECK(c.XG11 == Approx(e.XG11));
        CHECK(c.YG11 == Approx(e.YG11));
        CHECK(c.YH11 == Approx(e.YH11));
        CHECK(c.YH12 == Approx(e.YH12));
        CHECK(c.XM11 == Approx(e.XM11));
        CHECK(c.XM12 == Approx(e.XM12));
        CHECK(c.YM11 == Approx(e.YM11));
        CHECK(c.YM12 == Approx(e.YM12));
    }
}

TEST_CASE("resistance scalars: 22 and 21 entries are the swapped pair's 11 and 12", "[hydro]") {
    const GapFunctions g{7.0, 2.5};
    for (double aj : {1.0, 1.4, 1.0 / 1.4, 3.0}) {
        const double ai = 1.0;
        const PairScalars<SqueezeTangential> s(ai, aj, g), w(aj, ai, g);
        INFO("a_i = " << ai << ", a_j = " << aj);
        for (int a = 0; a < 2; ++a) {
            for (int b = 0; b < 2; ++b) {
                // Even in n: the same; odd in n (B, G): opposite sign.
                CHECK(s.XA[a][b] == Approx(w.XA[1 - a][1 - b]));
                CHECK(s.YA[a][b] == Approx(w.YA[1 - a][1 - b]));
                CHECK(s.YC[a][b] == Approx(w.YC[1 - a][1 - b]));
                CHECK(s.YH[a][b] == Approx(w.YH[1 - a][1 - b]));
                CHECK(s.XM[a][b] == Approx(w.XM[1 - a][1 - b]));
                CHECK(s.YM[a][b] == Approx(w.YM[1 - a][1 - b]));
                CHECK(s.YB[a][b] == Approx(-w.YB[1 - a][1 - b]));
                CHECK(s.XG[a][b] == Approx(-w.XG[1 - a][1 - b]));
                CHECK(s.YG[a][b] == Approx(-w.YG[1 - a][1 - b]));
            }
        }
        // A, C and M come out symmetric; H does not unless the radii are equal.
        CHECK(s.XA[0][1] == Approx(s.XA[1][0]));
        CHECK(s.YA[0][1] == Approx(s.YA[1][0]));
        CHECK(s.YC[0][1] == Approx(s.YC[1][0]));
        CHECK(s.XM[0][1] == Approx(s.XM[1][0]));
        CHECK(s.YM[0][1] == Approx(s.YM[1][0]));
        if (aj != ai) CHECK(std::abs(s.YH[0][1] - s.YH[1][0]) > 1e-3);
        // Y^H_21(λ) = Y^H_12(1/λ) scaled with a_j: (4/3) a_j³ c_L Y^H12(a_i/a_j).
        CHECK(s.YH[1][0] == Approx(g.cL * 4.0 / 3.0 * aj * aj * aj * leading_coefficients(ai / aj).YH12));
    }
}

TEST_CASE("resistance scalars: squeeze-only model keeps no Y terms", "[hydro]") {
    const PairScalars<SqueezeOnly> s(1.0, 1.4, {10.0, 2.3});
    for (int a = 0; a < 2; ++a) {
        for (int b = 0; b < 2; ++b) {
            CHECK(s.YA[a][b] == 0.0);
            CHECK(s.YB[a][b] == 0.0);
            CHECK(s.YC[a][b] == 0.0);
            CHECK(s.YG[a][b] == 0.0);
            CHECK(s.YH[a][b] == 0.0);
            CHECK(s.YM[a][b] == 0.0);
            CHECK(s.XA[a][b] != 0.0);
        }
    }
}

TEST_CASE("regularization: gap functions and contact value", "[hydro]") {
    const Lubrication<SqueezeTangential> lub{.delta = 1e-3, .max_gap = 0.5};
    CHECK(lub.gap_functions(0.1).c1 == Approx(1.0 / 0.101));
    CHECK(lub.gap_functions(0.1).cL == Approx(std::log(1.0 / 0.101)));
    CHECK(lub.gap_functions(0.0).c1 == Approx(1000.0));
    CHECK(lub.gap_functions(-0.01).c1 == Approx(1000.0));  // contact: dashpot at contact value
    CHECK(lub.gap_functions(-0.01).cL == Approx(std::log(1000.0)));
    CHECK(lub.gap_functions(1.5).cL == 0.0);  // c1 < 1: no log term
    CHECK(lub.active(0.49));
    CHECK_FALSE(lub.active(0.5));
    CHECK_THROWS_WITH((Lubrication<SqueezeOnly>{.delta = 0.0}.validate()), Catch::Matchers::Contains("'delta'"));
    CHECK_THROWS_WITH((Lubrication<SqueezeOnly>{.max_gap = -1.0}.validate()), Catch::Matchers::Contains("'max_gap'"));
}
