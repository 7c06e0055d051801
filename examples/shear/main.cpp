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
        const bool squeeze = p.lubrication == "squeeze";
        if (p.dim == 3) return squeeze ? shear::run<3, lubdyn::SqueezeOnly>(p) : shear::run<3, lubdyn::SqueezeTangential>(p);
        return squeeze ? shear::run<2, lubdyn::SqueezeOnly>(p) : shear::run<2, lubdyn::SqueezeTangential>(p);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "lubdyn-shear: %s\n", e.what());
        return 1;
    }
}
