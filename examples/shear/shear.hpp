// lubdyn-shear: the parameters of a run and the entry point for each compiled variant.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace shear {

/// One segment of a flow protocol (--protocol): a rate or a stress held for an accumulated strain
/// or for a time.
struct ProtocolSegment {
    bool stress = false;  // the stress σ_xy (units F₀/a²) is imposed, else the rate (F₀/(6πη₀a²))
    double value = 0.0;
    double strain = 0.0;  // its length in accumulated strain, or
    double time = 0.0;    // in time (units 6πη₀a²/F₀): one of the two is > 0
};

/// Everything a run needs; units as in docs/parameters.md (lengths a, time 1/γ̇, stiffness k₀;
/// with a force scale F₀ as in docs/thickening.md).
struct Params {
    int dim = 3;
    std::size_t n = 150;
    double phi = 0.56;
    double size_ratio = 1.4;
    double volume_ratio = 1.0;
    double mu = 1.0;
    double kn = 1e5;
    double kt = -1.0;  // < 0: kn/2
    // Rate-dependent forces (MODEL.md section 9): either makes F₀ the unit of force.
    double repulsion = 0.0;      // F_R⁰ of the exponential repulsion (units F₀/a); 0: none
    double debye = 0.02;         // its Debye length λ (units a; the force decays on the surface gap)
    double critical_load = 0.0;  // F_CL (units F₀); 0: plain Coulomb friction
    double rate = 0.0;           // > 0: rate control at this γ̇ (units F₀/(6πη₀a²))
    double stress = 0.0;         // > 0: stress control at this σ_xy (units F₀/a²)
    bool scale_stiffness = false;  // kn, kt in units of 6πη₀aγ̇ (rate) or σ_xy a (stress)
    unsigned jammed_after = 20000;  // stress control: consecutive steps at the held rate that stop a run as shear-jammed
    double delta = 1e-3;
    double max_gap = 0.5;
    double dmax = 5e-4;  // the command line's default depends on the integrator (parse_options)
    double dt = 0.0;     // > 0: a fixed step of this length (units 1/γ̇) instead of --dmax's rule
    std::string integrator = "euler";  // the command line's default: implicit at μ > 0
    std::string lubrication = "tangential";
    double strain = 1.0;
    std::uint64_t seed = 1;
    std::string config;
    std::string checkpoint;
    std::filesystem::path out = "shear-out";
    double every = 0.02;
    // Flow reversal (rate control): the rate's sign flips at these accumulated strains, and every
    // `reverse_every` of strain (0: never); each a multiple of `every`.
    std::vector<double> reverse_at;
    double reverse_every = 0.0;
    // Oscillatory shear γ₀ sin ωt in the rate-independent model (0: none): the flow turns at
    // accumulated strains γ₀, 3γ₀, …; `cycles` > 0 sets the strain to 4γ₀ × cycles.
    double oscillate = 0.0;
    unsigned cycles = 0;
    // A protocol file's segments, one after the other from accumulated strain 0 (with a force
    // scale; instead of --rate or --stress).
    std::string protocol;
    std::vector<ProtocolSegment> segments;
    bool to_protocol_end = false;  // --strain not given: run to the protocol's end (segments of strain only)
    double steady_from = -1.0;  // < 0: strain/2
    double sample = -1.0;       // strain between samples of the averages; < 0: every/10, 0: each step
    int threads = 1;
    std::string solver = "auto";
    double tolerance = 1e-6;  // relative residual of the iterative solves (--solver reuse, cg, auto)
    double skin = 0.3;
    bool force = false;   // resume a checkpoint with different physics parameters
    bool append = false;  // continue the rows of out/rheology.csv (with --checkpoint)
    bool pair_snapshots = false;
    double dump = 0.0;  // strain between frames of trajectory.gsd; 0: none
    bool quiet = false;
};

/// The largest displacement per step that an integrator gets by default (units a): for the
/// linearly implicit springs at μ > 0 the cheapest setting found within two combined standard
/// errors of the converged reference on η_r, N₁, N₂, Π and N₁/σ (docs/precision.md); the
/// reference code's 5×10⁻⁴ otherwise.
constexpr double implicit_default_dmax = 4e-3;
constexpr double explicit_default_dmax = 5e-4;

/// Whether the run has a force scale F₀ (a repulsion or a critical load), so that its rate is
/// a variable.
inline bool has_force_scale(const Params& p) { return p.repulsion > 0.0 || p.critical_load > 0.0; }

class Run;

/// The run of one dimension and lubrication model (driver.hpp's `make_run` picks it).
template <int D, class Model>
std::unique_ptr<Run> make_run_of(const Params& p);

}  // namespace shear
