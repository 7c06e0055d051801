// lubdyn-fit: fit η_r = c (φ_J − φ)^(−λ) to a CSV table, for example lubdyn-ensemble's output.
//   lubdyn-fit ensemble.csv [--phi phi] [--eta eta_r_mean] [--error eta_r_sem] [--max-phi X]
#include <lubdyn/stress/jamming_fit.hpp>

#include <CLI/CLI.hpp>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

int main(int argc, char** argv) {
    std::string path, phi_col = "phi", eta_col = "eta_r_mean", err_col = "eta_r_sem";
    double max_phi = 1.0;
    CLI::App app{"lubdyn-fit: fit eta_r = c (phi_J - phi)^(-lambda) to the rows of a CSV table"};
    app.option_defaults()->always_capture_default();
    app.add_option("table", path, "CSV file with a header row")->required();
    app.add_option("--phi", phi_col, "column of the packing fraction");
    app.add_option("--eta", eta_col, "column of eta_r");
    app.add_option("--error", err_col, "column of the standard error of eta_r ('' for equal weights)");
    app.add_option("--max-phi", max_phi, "leave out rows above this phi (soft-contact artefacts near jamming)");
    CLI11_PARSE(app, argc, argv);

    std::ifstream in(path);
    if (!in) {
        std::fprintf(stderr, "lubdyn-fit: %s: cannot open\n", path.c_str());
        return 1;
    }
    auto split = [](const std::string& line) {
        std::vector<std::string> cells;
        std::stringstream s(line);
        for (std::string c; std::getline(s, c, ',');) cells.push_back(c);
        return cells;
    };
    std::string line;
    std::getline(in, line);
    const auto header = split(line);
    auto column = [&](const std::string& name) -> int {
        for (std::size_t k = 0; k < header.size(); ++k) {
            if (header[k] == name) return static_cast<int>(k);
        }
        return -1;
    };
    const int ip = column(phi_col), ie = column(eta_col), ir = err_col.empty() ? -1 : column(err_col);
    if (ip < 0 || ie < 0 || (!err_col.empty() && ir < 0)) {
        std::fprintf(stderr, "lubdyn-fit: %s: missing column '%s', '%s' or '%s'\n", path.c_str(), phi_col.c_str(),
                     eta_col.c_str(), err_col.c_str());
        return 1;
    }
    std::vector<double> phi, eta, err;
    for (int row = 2; std::getline(in, line); ++row) {
        const auto cells = split(line);
        try {
            const double p = std::stod(cells.at(ip));
            if (p > max_phi) continue;
            phi.push_back(p);
            eta.push_back(std::stod(cells.at(ie)));
            if (ir >= 0) err.push_back(std::stod(cells.at(ir)));
        } catch (const std::exception&) {
            std::fprintf(stderr, "lubdyn-fit: %s:%d: not a number in the chosen columns\n", path.c_str(), row);
            return 1;
        }
    }
    try {
        const auto f = lubdyn::fit_jamming(phi, eta, err);
        std::printf("points      %zu\nc           %.6g +- %.2g\nphi_J       %.6g +- %.2g\nlambda      %.6g +- %.2g\n"
                    "chi2/dof    %.3g\n",
                    phi.size(), f.c, f.c_error, f.phi_j, f.phi_j_error, f.lambda, f.lambda_error, f.reduced_chi2);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "lubdyn-fit: %s\n", e.what());
        return 1;
    }
    return 0;
}
