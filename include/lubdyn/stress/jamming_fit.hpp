/// \file
/// \brief Fit of the viscosity divergence η_r = c (φ_J − φ)^(−λ) with uncertainties.
#pragma once

#include <lubdyn/core/error.hpp>

#include <Eigen/Dense>

#include <cmath>
#include <span>

namespace lubdyn {

/// \brief Fitted c, φ_J, λ with standard errors, and the fit's reduced χ².
struct JammingFit {
    double c = 0.0, c_error = 0.0;
    double phi_j = 0.0, phi_j_error = 0.0;
    double lambda = 0.0, lambda_error = 0.0;
    double reduced_chi2 = 0.0;
    int iterations = 0;
};

/// \brief Weighted least squares of ln η_r = ln c − λ ln(φ_J − φ) (Levenberg–Marquardt).
///
/// `eta_error` are the standard errors of η_r (empty: equal weights, and the errors are then
/// scaled by the residual scatter). Parameter errors come from the covariance (JᵀWJ)⁻¹,
/// scaled by the reduced χ² when no errors are given. Needs at least 4 points.
/// \throws InvalidParameter for too few points, non-positive η_r or errors.
inline JammingFit fit_jamming(std::span<const double> phi, std::span<const double> eta,
                              std::span<const double> eta_error = {}) {
    const auto n = static_cast<Eigen::Index>(phi.size());
    require_parameter(phi.size() == eta.size() && n >= 4, "points", phi.size(), "at least 4, as many eta_r as phi");
    require_parameter(eta_error.empty() || eta_error.size() == phi.size(), "eta_error", eta_error.size(),
                      "empty or one per point");
    Eigen::VectorXd y(n), w(n);
    double phi_max = 0.0;
    for (Eigen::Index k = 0; k < n; ++k) {
        require_parameter(eta[k] > 0.0 && std::isfinite(eta[k]), "eta_r", eta[k], "finite and > 0");
        y[k] = std::log(eta[k]);
        const double s = eta_error.empty() ? 1.0 : eta_error[k] / eta[k];  // error of ln η
        require_parameter(s > 0.0 && std::isfinite(s), "eta_error", eta_error.empty() ? 1.0 : eta_error[k], "> 0");
        w[k] = 1.0 / (s * s);
        phi_max = std::max(phi_max, phi[k]);
    }
    // Parameters p = (ln c, λ, φ_J); φ_J starts a little above the densest point.
    Eigen::Vector3d p(0.0, 2.0, phi_max + 0.02);
    auto residual = [&](const Eigen::Vector3d& q, Eigen::VectorXd& r, Eigen::MatrixXd* jac) {
        r.resize(n);
        if (jac) jac->resize(n, 3);
        for (Eigen::Index k = 0; k < n; ++k) {
            const double gap = q[2] - phi[k];
            r[k] = y[k] - (q[0] - q[1] * std::log(gap));
            if (jac) (*jac).row(k) << 1.0, -std::log(gap), -q[1] / gap;  // d(model)/dq
        }
    };
    auto chi2 = [&](const Eigen::VectorXd& r) { return (r.array().square() * w.array()).sum(); };
    Eigen::VectorXd r;
    Eigen::MatrixXd J;
    // Linear start: for the initial φ_J, ln c and λ follow from a linear fit.
    {
        Eigen::MatrixXd A(n, 2);
        for (Eigen::Index k = 0; k < n; ++k) A.row(k) << 1.0, -std::log(p[2] - phi[k]);
        const Eigen::MatrixXd Aw = w.cwiseSqrt().asDiagonal() * A;
        const Eigen::Vector2d lin = Aw.colPivHouseholderQr().solve(w.cwiseSqrt().asDiagonal() * y);
        p.head<2>() = lin;
    }
    residual(p, r, &J);
    double current = chi2(r), damping = 1e-3;
    JammingFit fit;
    for (; fit.iterations < 200; ++fit.iterations) {
        const Eigen::Matrix3d JtWJ = J.transpose() * w.asDiagonal() * J;
        const Eigen::Vector3d g = J.transpose() * (w.asDiagonal() * r);
        Eigen::Matrix3d A = JtWJ;
        A.diagonal() *= 1.0 + damping;
        Eigen::Vector3d step = A.ldlt().solve(g);
        Eigen::Vector3d trial = p + step;
        if (trial[2] <= phi_max) trial[2] = 0.5 * (p[2] + phi_max);  // φ_J stays above the data
        Eigen::VectorXd rt;
        residual(trial, rt, nullptr);
        const double next = chi2(rt);
        if (next < current) {
            const bool converged = current - next < 1e-14 * (1.0 + current);
            p = trial;
            current = next;
            residual(p, r, &J);
            damping = std::max(damping / 10.0, 1e-12);
            if (converged) break;
        } else {
            damping *= 10.0;
            if (damping > 1e12) break;
        }
    }
    const double dof = static_cast<double>(n - 3);
    fit.reduced_chi2 = dof > 0 ? current / dof : 0.0;
    Eigen::Matrix3d cov = (J.transpose() * w.asDiagonal() * J).inverse();
    if (eta_error.empty() && dof > 0) cov *= fit.reduced_chi2;
    fit.c = std::exp(p[0]);
    fit.c_error = fit.c * std::sqrt(cov(0, 0));
    fit.lambda = p[1];
    fit.lambda_error = std::sqrt(cov(1, 1));
    fit.phi_j = p[2];
    fit.phi_j_error = std::sqrt(cov(2, 2));
    return fit;
}

}  // namespace lubdyn
