// lubdyn-shear's run as an object: built from the parameters, stepped, looked at and finished,
// by the command line (`execute`) and by the Python module alike, so that both take the same
// steps and write the same rows. Nothing here depends on the compiled variant.
#pragma once

#include "shear.hpp"

#include <lubdyn/core/types.hpp>
#include <lubdyn/stress/averaging.hpp>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace lubdyn::io {
class GsdTrajectory;
}

namespace shear {

/// A stress-controlled run whose forces alone carried the imposed stress for --jammed-after
/// steps in a row (lubdyn-shear's exit code 4).
class ShearJammed : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// One touching pair of a state (ξ ≤ 0), with the spring force that the state's velocities
/// balance.
struct ContactView {
    std::uint32_t i = 0, j = 0;
    double gap = 0.0;                                   ///< surface gap h, ≤ 0 (units a)
    lubdyn::Vec3 normal_force = lubdyn::Vec3::Zero();      ///< on i (units of force, as in rheology.csv)
    lubdyn::Vec3 tangential_force = lubdyn::Vec3::Zero();  ///< on i
    lubdyn::Vec3 stretch = lubdyn::Vec3::Zero();           ///< tangential spring stretch ξ_t (units a); 0 without friction
    bool sliding = false;                               ///< the tangential force is on the Coulomb bound
};

/// A run of lubdyn-shear: the simulation, its output folder and its averages.
class Run {
public:
    virtual ~Run() = default;

    // --- stepping --------------------------------------------------------------------------
    /// \brief The target strain (start + --strain) is reached.
    virtual bool done() const = 0;
    /// \brief One step toward the next output row, as lubdyn-shear takes it; the step that
    /// reaches the row writes it (rheology.csv, checkpoint.lubdyn, a pair snapshot, a frame).
    /// Returns whether it did.
    /// \throws ShearJammed; lubdyn::NumericalError (the state is then the one before the step);
    /// std::runtime_error for a file that cannot be written (no step follows it: the run is to be
    /// finished, keeping the last checkpoint written); std::logic_error after `finish`, after
    /// such a write error, or past the target.
    virtual bool step() = 0;
    /// \brief Counts the last sample up to the state and writes the closing files
    /// (checkpoint.lubdyn unless `code` is 3, a write error, final.conf, angular.csv, network.svg
    /// in 2D, summary.json with `status`) and, where `say`, lubdyn-shear's closing line on
    /// stdout. Returns `code`, or 3 where a file could not be written, now or at a step
    /// (`code` is then 3 whatever was passed). No step follows.
    virtual int finish(const std::string& status, int code, bool say) = 0;
    virtual bool finished() const = 0;

    // --- the state -------------------------------------------------------------------------
    /// \brief The parameters with the defaults that depend on others filled in (and the
    /// dimension of a starting file).
    virtual const Params& params() const = 0;
    virtual double strain() const = 0;
    virtual double target_strain() const = 0;
    virtual double time() const = 0;
    virtual std::size_t steps() const = 0;
    /// \brief Changes at every step and output row: what was read of the state before is stale.
    virtual std::uint64_t state_id() const = 0;
    virtual lubdyn::Vec3 box_lengths() const = 0;  ///< (L_x, L_y, L_z), L_z = 0 for a monolayer (units a)
    virtual double box_offset() const = 0;         ///< Lees–Edwards offset of the image above (units a)
    virtual std::span<const lubdyn::Vec3> positions() const = 0;
    virtual std::span<const double> radii() const = 0;
    /// \brief Entries per particle of `velocity()`: 6 in 3D (U, Ω), 3 in 2D (U_x, U_y, Ω_z).
    virtual int dofs() const = 0;
    /// \brief V = (U, Ω) − (U∞, Ω∞) of the state, relative to the imposed flow.
    virtual const Eigen::VectorXd& velocity() const = 0;
    virtual std::vector<ContactView> contacts() const = 0;
    /// \brief Each particle's hydrodynamic and contact part of the particle stress
    /// (lubdyn::particle_stresses_of), 9 numbers each, row by row, into arrays of 9 N.
    virtual void particle_stresses(std::span<double> hydro, std::span<double> contact) const = 0;
    /// \brief The state's rheology: the values of rheology.csv's columns after strain and time
    /// (`column_names()`), computed for the state now.
    virtual std::vector<double> rheology() const = 0;
    /// \brief The steady averages so far, one for each of those columns after dt and steps
    /// (summary.json's means), and where their window starts (strain).
    virtual std::vector<lubdyn::MeanWithError> averages() const = 0;
    virtual double steady_from() const = 0;
    /// \brief The rows this run has written, each strain, time and the rheology columns (and,
    /// where the flow reverses, the signed strain and the direction).
    virtual const std::vector<std::vector<double>>& rows() const = 0;
    /// \brief rheology.csv's columns, those of `rows`.
    virtual std::vector<std::string> row_names() const = 0;

    // --- files -----------------------------------------------------------------------------
    virtual void write_checkpoint(const std::filesystem::path& path) const = 0;
    virtual void write_config(const std::filesystem::path& path) const = 0;
    virtual void write_frame(lubdyn::io::GsdTrajectory& trajectory) const = 0;
};

/// \brief The run the parameters describe: every parameter checked, its start read or
/// generated, the output folder started with the row of the start.
/// \throws lubdyn::InvalidParameter naming a bad parameter; std::runtime_error for a file.
std::unique_ptr<Run> make_run(Params p);

/// \brief lubdyn-shear's run loop: steps to the target unless SIGINT or SIGTERM asks to stop
/// (after the current step), then finishes. Returns the exit code: 0, 2 for a numerical
/// failure, 3 for a file not written, 4 shear-jammed, 128 + the signal.
int execute(Run& run);

}  // namespace shear
