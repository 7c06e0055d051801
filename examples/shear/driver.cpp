// lubdyn-shear's run: the compiled variant for the dimension and lubrication model, and the
// command line's loop around it.
#include "driver.hpp"

#include <lubdyn/core/error.hpp>
#include <lubdyn/hydro/lubrication.hpp>
#include <lubdyn/io/config_file.hpp>

#include <atomic>
#include <csignal>
#include <cstdio>

namespace shear {

std::unique_ptr<Run> make_run(Params p) {
    // A starting file decides the dimension (L_z = 0 is a monolayer).
    if (!p.config.empty()) p.dim = lubdyn::io::read_config(p.config).dimension();
    if (!p.checkpoint.empty()) p.dim = lubdyn::io::read_checkpoint(p.checkpoint).config.dimension();
    auto of = [&]<int D>() {
        if (p.lubrication == "none") return make_run_of<D, lubdyn::NoLubrication>(p);
        if (p.lubrication == "squeeze") return make_run_of<D, lubdyn::SqueezeOnly>(p);
        return make_run_of<D, lubdyn::SqueezeTangential>(p);
    };
    return p.dim == 3 ? of.operator()<3>() : of.operator()<2>();
}

namespace {
// SIGINT and SIGTERM set it: the run stops after the current step, writes its files and exits
// with 128 + the signal's number (130, 143).
std::atomic<int> stop_signal{0};
}  // namespace

int execute(Run& run) {
    std::signal(SIGINT, [](int signal) { stop_signal = signal; });
    std::signal(SIGTERM, [](int signal) { stop_signal = signal; });
    std::string status = "completed";
    int code = 0;
    try {
        while (!run.done() && stop_signal == 0) run.step();
        if (stop_signal != 0 && !run.done()) {  // a signal during the last step: the run is complete
            status = "interrupted at strain " + std::to_string(run.strain());
            code = 128 + stop_signal;
        }
    } catch (const ShearJammed& e) {
        status = e.what();
        code = 4;
        std::fprintf(stderr, "\nlubdyn-shear: %s\n", e.what());
    } catch (const lubdyn::NumericalError& e) {
        status = std::string("failed: ") + e.what();
        code = 2;
        std::fprintf(stderr, "\nlubdyn-shear: %s\n", e.what());
    } catch (const std::exception& e) {  // an output that cannot be written
        status = std::string("failed: ") + e.what();
        code = 3;
        std::fprintf(stderr, "\nlubdyn-shear: %s; the last checkpoint written is intact\n", e.what());
    }
    return run.finish(status, code, true);
}

}  // namespace shear
