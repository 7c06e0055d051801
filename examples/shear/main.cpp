// lubdyn-shear: rate-controlled simple shear of a dense suspension; writes rheology.csv,
// summary.json and final.conf into the output folder. `lubdyn-shear --help` lists options.
#include "options.hpp"

#include <lubdyn/hydro/lubrication.hpp>
#include <lubdyn/io/config_file.hpp>

#include <cstdio>
#include <exception>
#include <iostream>

int main(int argc, char** argv) {
    shear::Params p;
    if (const auto code = shear::parse_options(argc, argv, p, std::cout, std::cerr)) return *code;

    try {
        // A starting file decides the dimension (L_z = 0 is a monolayer).
        if (!p.config.empty()) p.dim = lubdyn::io::read_config(p.config).dimension();
        if (!p.checkpoint.empty()) p.dim = lubdyn::io::read_checkpoint(p.checkpoint).config.dimension();
        auto run = [&]<int D>() {
            if (p.lubrication == "none") return shear::run<D, lubdyn::NoLubrication>(p);
            if (p.lubrication == "squeeze") return shear::run<D, lubdyn::SqueezeOnly>(p);
            return shear::run<D, lubdyn::SqueezeTangential>(p);
        };
        return p.dim == 3 ? run.operator()<3>() : run.operator()<2>();
    } catch (const std::exception& e) {
        std::fprintf(stderr, "lubdyn-shear: %s\n", e.what());
        return 1;
    }
}
