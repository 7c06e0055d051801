// lubdyn-shear: rate-controlled simple shear of a dense suspension; writes rheology.csv,
// summary.json and final.conf into the output folder. `lubdyn-shear --help` lists options.
#include "driver.hpp"
#include "options.hpp"

#include <cstdio>
#include <exception>
#include <iostream>

int main(int argc, char** argv) {
    shear::Params p;
    if (const auto code = shear::parse_options(argc, argv, p, std::cout, std::cerr)) return *code;
    try {
        return shear::execute(*shear::make_run(p));
    } catch (const std::exception& e) {
        std::fprintf(stderr, "lubdyn-shear: %s\n", e.what());
        return 1;
    }
}
