/// \file
/// \brief The `lubdyn-config 1` text format for configurations (compiled in `lubdyn::io`).
///
///     # comments start with '#', anywhere
///     lubdyn-config 1
///     box Lx Ly Lz          (Lz = 0 for a 2D monolayer)
///     strain gamma          (accumulated shear strain; sets the Lees–Edwards offset)
///     particles N
///     x y z radius          (N lines; positions are wrapped into the box on reading)
///
/// Columns after `radius` on a particle line are reserved for later versions and ignored.
#pragma once

#include <lubdyn/init/particles.hpp>
#include <lubdyn/neighbors/pair.hpp>

#include <filesystem>
#include <iosfwd>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace lubdyn::io {

/// \brief A malformed or unreadable configuration file; the message has file, line and reason.
class ConfigFileError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// \brief A configuration as stored, before the dimension is fixed at compile time.
struct ConfigRecord {
    Vec3 box_lengths = Vec3::Zero();  ///< L_z = 0 marks a 2D monolayer
    double strain = 0.0;
    Particles particles;

    /// \brief 2 for a monolayer (L_z = 0), else 3.
    int dimension() const { return box_lengths.z() == 0.0 ? 2 : 3; }
};

/// \brief Parses the format from a stream; `source` names it in error messages.
/// Positions are returned as written (not wrapped).
ConfigRecord parse_config(std::istream& in, const std::string& source);
/// \brief Reads a file. \throws ConfigFileError
ConfigRecord read_config(const std::filesystem::path& path);
/// \brief Writes the format with round-trip precision.
void write_config(std::ostream& out, const ConfigRecord& record);
/// \brief Writes a file atomically (a temporary file renamed over the target), so a failed
/// write never leaves a half-written configuration. \throws ConfigFileError
void write_config(const std::filesystem::path& path, const ConfigRecord& record);

/// \brief Writes `text` to a file atomically (a temporary file renamed over the target): a
/// failed write leaves the old file, never half a new one. \throws ConfigFileError
void write_file(const std::filesystem::path& path, const std::string& text);

/// \brief A record of a configuration.
template <int D>
ConfigRecord to_record(const Configuration<D>& config) {
    return {config.box.lengths(), config.box.signed_strain(), config.particles};
}

/// \brief One contact's state in a checkpoint: the pair and its tangential stretch ξ_t (a).
struct ContactRecord {
    std::uint32_t i = 0, j = 0;
    Vec3 xi = Vec3::Zero();
};

/// \brief Where a run stood: its time (1/γ̇), steps taken, the last Δt, the step h its
/// current velocities were solved for (linearly implicit springs), the Lees–Edwards image
/// offset (units a) as the run advanced it, the accumulated strain (the configuration's strain
/// is the signed one; none before format 4: the two are one) and the flow's direction.
struct ClockRecord {
    double time = 0.0;
    std::uint64_t steps = 0;
    double last_dt = 0.0;
    double solved_dt = 0.0;
    double offset = 0.0;
    std::optional<double> accumulated_strain = {};
    int direction = 1;
};

/// \brief A parameter of the run that wrote a checkpoint, as text (`name value`).
struct ParameterRecord {
    std::string name, value;
    friend bool operator==(const ParameterRecord&, const ParameterRecord&) = default;
};

/// \brief Numbers a driver keeps with its run, by name (the state of its running averages).
struct SeriesRecord {
    std::string name;
    std::vector<double> values;
};

/// \brief Everything an exact restart needs. Format `lubdyn-checkpoint 4`:
///
///     lubdyn-checkpoint 4
///     time t
///     steps n
///     last_dt dt
///     solved_dt h
///     offset x              (Lees–Edwards image offset, units a)
///     strain g              (accumulated strain; the configuration's strain is the signed one)
///     direction s           (the flow's, 1 or -1)
///     parameters K          then K lines `name value` (no spaces in either)
///     box, strain, particles as in the configuration format
///     contacts M            then M lines `i j xi_x xi_y xi_z`, sorted by (i, j)
///     series S              then S times a line `name count` and (count > 0) a line of `count` numbers
///
/// Versions 1 (no clock, no parameters, no series), 2 (no series) and 3 (no accumulated strain
/// or direction: the flow never reversed) are still read.
struct CheckpointRecord {
    ConfigRecord config;
    std::vector<ContactRecord> contacts;
    std::optional<ClockRecord> clock = {};
    std::vector<ParameterRecord> parameters = {};
    std::vector<SeriesRecord> series = {};

    /// \brief The run's clock, the accumulated strain (the configuration's strain is the signed one).
    double accumulated_strain() const {
        return clock && clock->accumulated_strain ? *clock->accumulated_strain : config.strain;
    }

    /// \brief The series of that name, or nullptr.
    const SeriesRecord* find_series(const std::string& name) const {
        for (const auto& s : series) {
            if (s.name == name) return &s;
        }
        return nullptr;
    }
};

/// \brief Parses a checkpoint; `source` names it in error messages.
CheckpointRecord parse_checkpoint(std::istream& in, const std::string& source);
/// \brief Reads a checkpoint file. \throws ConfigFileError
CheckpointRecord read_checkpoint(const std::filesystem::path& path);
/// \brief Writes a checkpoint with round-trip precision.
void write_checkpoint(std::ostream& out, const CheckpointRecord& checkpoint);
/// \brief Writes a checkpoint file atomically. \throws ConfigFileError
void write_checkpoint(const std::filesystem::path& path, const CheckpointRecord& checkpoint);

/// \brief A configuration from a record, positions wrapped into the box.
/// \throws ConfigFileError if the record's dimension is not D.
template <int D>
Configuration<D> from_record(ConfigRecord record, const std::string& source = "configuration") {
    if (record.dimension() != D) {
        throw ConfigFileError(source + ": holds a " + std::to_string(record.dimension()) +
                              "D configuration, but a " + std::to_string(D) + "D one is needed");
    }
    Configuration<D> config{LeesEdwardsBox<D>(record.box_lengths, record.strain), std::move(record.particles)};
    for (auto& r : config.particles.position) r = config.box.wrap(r);
    return config;
}

/// \brief Reads a file as a D-dimensional configuration, positions wrapped into the box.
template <int D>
Configuration<D> read_configuration(const std::filesystem::path& path) {
    return from_record<D>(read_config(path), path.string());
}

}  // namespace lubdyn::io
