// The lubdyn-config text format: parser with file/line diagnostics, atomic writer.
#include <lubdyn/io/config_file.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <vector>

namespace lubdyn::io {
namespace {

class Reader {
public:
    Reader(std::istream& in, std::string source) : in_(in), source_(std::move(source)) {}

    // Next non-empty line with comments removed, split into words; false at end of input.
    bool next(std::vector<std::string>& words) {
        std::string line;
        while (std::getline(in_, line)) {
            ++line_;
            if (auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
            std::istringstream split(line);
            words.clear();
            for (std::string w; split >> w;) words.push_back(w);
            if (!words.empty()) return true;
        }
        return false;
    }

    [[noreturn]] void fail(const std::string& reason) const {
        throw ConfigFileError(source_ + ":" + std::to_string(line_) + ": " + reason);
    }

    std::vector<std::string> expect(const std::string& keyword, std::size_t values) {
        std::vector<std::string> words;
        if (!next(words)) fail("unexpected end of file, expected '" + keyword + "'");
        if (words[0] != keyword) fail("expected '" + keyword + "', found '" + words[0] + "'");
        if (words.size() != values + 1) {
            fail("'" + keyword + "' takes " + std::to_string(values) + " value(s), found " +
                 std::to_string(words.size() - 1));
        }
        return words;
    }

    double number(const std::string& word, const char* what) const {
        std::size_t used = 0;
        double value = 0.0;
        try {
            value = std::stod(word, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        if (used != word.size() || !std::isfinite(value)) {
            fail(std::string("'") + word + "' is not a finite number (" + what + ")");
        }
        return value;
    }

private:
    std::istream& in_;
    std::string source_;
    std::size_t line_ = 0;
};

}  // namespace

namespace {

// Counts and indices fit 32 bits (particles are indexed by std::uint32_t); a step count may
// pass that in a long run, up to 2^53, where doubles stop counting exactly.
std::uint64_t count_of(const Reader& reader, const std::string& word, const char* what,
                       double largest = static_cast<double>(std::numeric_limits<std::uint32_t>::max())) {
    const double n = reader.number(word, what);
    if (n < 0.0 || n != std::floor(n) || n > largest) {
        reader.fail(std::string(what) + " '" + word + "' is not a non-negative integer (at most " +
                    std::to_string(static_cast<std::uint64_t>(largest)) + ")");
    }
    return static_cast<std::uint64_t>(n);
}

// The format version after the header keyword, one of 1 … newest.
int expect_header(Reader& reader, const std::string& keyword, int newest = 1) {
    auto header = reader.expect(keyword, 1);
    for (int v = 1; v <= newest; ++v) {
        if (header[1] == std::to_string(v)) return v;
    }
    reader.fail("unsupported format version '" + header[1] + "' (this reader knows 1 to " + std::to_string(newest) + ")");
}

// box, strain and the particles: the body shared by configurations and checkpoints.
ConfigRecord parse_body(Reader& reader) {
    ConfigRecord record;
    auto box = reader.expect("box", 3);
    for (int k = 0; k < 3; ++k) record.box_lengths[k] = reader.number(box[k + 1], "box length");
    if (record.box_lengths.x() <= 0.0 || record.box_lengths.y() <= 0.0) reader.fail("box Lx and Ly must be > 0");
    if (record.box_lengths.z() < 0.0) reader.fail("box Lz must be > 0, or 0 for a 2D monolayer");

    record.strain = reader.number(reader.expect("strain", 1)[1], "strain");

    const std::size_t n_particles = count_of(reader, reader.expect("particles", 1)[1], "particle count");
    // A count is only a claim until the lines are there: reserve no more than a modest amount.
    const std::size_t reserve = std::min<std::size_t>(n_particles, 1u << 16);
    record.particles.position.reserve(reserve);
    record.particles.radius.reserve(reserve);
    std::vector<std::string> words;
    for (std::size_t p = 0; p < n_particles; ++p) {
        if (!reader.next(words)) {
            reader.fail("unexpected end of file after " + std::to_string(p) + " of " +
                        std::to_string(n_particles) + " particles");
        }
        if (words.size() < 4) reader.fail("a particle line needs 'x y z radius'");
        Vec3 r;
        for (int k = 0; k < 3; ++k) r[k] = reader.number(words[k], "position");
        const double radius = reader.number(words[3], "radius");
        if (radius <= 0.0) reader.fail("radius must be > 0, found " + words[3]);
        if (record.dimension() == 2 && r.z() != 0.0) reader.fail("z must be 0 in a 2D monolayer (box Lz = 0)");
        record.particles.position.push_back(r);
        record.particles.radius.push_back(radius);
    }
    return record;
}

void expect_end(Reader& reader, const std::string& what) {
    std::vector<std::string> words;
    if (reader.next(words)) reader.fail("more " + what + " lines than declared");
}

void write_body(std::ostream& out, const ConfigRecord& record) {
    out.precision(std::numeric_limits<double>::max_digits10);
    out << "box " << record.box_lengths.x() << ' ' << record.box_lengths.y() << ' ' << record.box_lengths.z() << '\n'
        << "strain " << record.strain << '\n'
        << "particles " << record.particles.size() << '\n';
    for (std::size_t p = 0; p < record.particles.size(); ++p) {
        const Vec3& r = record.particles.position[p];
        out << r.x() << ' ' << r.y() << ' ' << r.z() << ' ' << record.particles.radius[p] << '\n';
    }
}

template <class Write>
void write_atomically(const std::filesystem::path& path, Write&& write) {
    std::filesystem::path temporary = path;
    temporary += ".partial";
    {
        std::ofstream out(temporary);
        if (!out) throw ConfigFileError(temporary.string() + ": cannot open for writing");
        write(out);
        out.flush();
        if (!out) throw ConfigFileError(temporary.string() + ": write failed");
    }
    std::error_code ec;
    std::filesystem::rename(temporary, path, ec);
    if (ec) throw ConfigFileError(path.string() + ": cannot replace (" + ec.message() + ")");
}

template <class Parse>
auto read_file(const std::filesystem::path& path, Parse&& parse) {
    std::ifstream in(path);
    if (!in) throw ConfigFileError(path.string() + ": cannot open for reading");
    return parse(in, path.string());
}

}  // namespace

ConfigRecord parse_config(std::istream& in, const std::string& source) {
    Reader reader(in, source);
    expect_header(reader, "lubdyn-config");
    ConfigRecord record = parse_body(reader);
    expect_end(reader, "particle");
    return record;
}

CheckpointRecord parse_checkpoint(std::istream& in, const std::string& source) {
    Reader reader(in, source);
    CheckpointRecord checkpoint;
    const int version = expect_header(reader, "lubdyn-checkpoint", 4);
    if (version >= 2) {
        ClockRecord clock;
        clock.time = reader.number(reader.expect("time", 1)[1], "time");
        clock.steps = count_of(reader, reader.expect("steps", 1)[1], "step count", 9007199254740992.0);
        clock.last_dt = reader.number(reader.expect("last_dt", 1)[1], "last_dt");
        clock.solved_dt = reader.number(reader.expect("solved_dt", 1)[1], "solved_dt");
        clock.offset = reader.number(reader.expect("offset", 1)[1], "offset");
        if (clock.time < 0.0 || clock.last_dt < 0.0 || clock.solved_dt < 0.0) reader.fail("time, last_dt and solved_dt must be >= 0");
        if (version >= 4) {
            clock.accumulated_strain = reader.number(reader.expect("strain", 1)[1], "accumulated strain");
            const double direction = reader.number(reader.expect("direction", 1)[1], "direction");
            if (direction != 1.0 && direction != -1.0) reader.fail("direction must be 1 or -1");
            clock.direction = static_cast<int>(direction);
        }
        checkpoint.clock = clock;
        const std::size_t n_parameters = count_of(reader, reader.expect("parameters", 1)[1], "parameter count");
        std::vector<std::string> words;
        for (std::size_t k = 0; k < n_parameters; ++k) {
            if (!reader.next(words)) reader.fail("unexpected end of file after " + std::to_string(k) + " parameters");
            if (words.size() != 2) reader.fail("a parameter line needs 'name value'");
            for (const auto& q : checkpoint.parameters) {
                if (q.name == words[0]) reader.fail("parameter '" + words[0] + "' given twice");
            }
            checkpoint.parameters.push_back({words[0], words[1]});
        }
    }
    checkpoint.config = parse_body(reader);
    const std::size_t n_particles = checkpoint.config.particles.size();
    const std::size_t n_contacts = count_of(reader, reader.expect("contacts", 1)[1], "contact count");
    std::vector<std::string> words;
    for (std::size_t c = 0; c < n_contacts; ++c) {
        if (!reader.next(words)) reader.fail("unexpected end of file after " + std::to_string(c) + " contacts");
        if (words.size() != 5) reader.fail("a contact line needs 'i j xi_x xi_y xi_z'");
        ContactRecord contact;
        contact.i = static_cast<std::uint32_t>(count_of(reader, words[0], "particle index"));
        contact.j = static_cast<std::uint32_t>(count_of(reader, words[1], "particle index"));
        if (!(contact.i < contact.j && contact.j < n_particles)) {
            reader.fail("contact (" + words[0] + ", " + words[1] + ") needs i < j < " + std::to_string(n_particles));
        }
        if (!checkpoint.contacts.empty() && !(Pair{checkpoint.contacts.back().i, checkpoint.contacts.back().j} <
                                              Pair{contact.i, contact.j})) {
            reader.fail("contacts must be sorted by (i, j) without repeats");
        }
        for (int k = 0; k < 3; ++k) contact.xi[k] = reader.number(words[2 + k], "tangential stretch");
        checkpoint.contacts.push_back(contact);
    }
    if (version < 3) {
        expect_end(reader, "contact");
        return checkpoint;
    }
    const std::size_t n_series = count_of(reader, reader.expect("series", 1)[1], "series count");
    for (std::size_t s = 0; s < n_series; ++s) {
        if (!reader.next(words)) reader.fail("unexpected end of file after " + std::to_string(s) + " series");
        if (words.size() != 2) reader.fail("a series line needs 'name count'");
        for (const auto& q : checkpoint.series) {
            if (q.name == words[0]) reader.fail("series '" + words[0] + "' given twice");
        }
        SeriesRecord series{words[0], {}};
        const std::size_t count = count_of(reader, words[1], "series length");
        if (count == 0) {  // no line of numbers follows
            checkpoint.series.push_back(std::move(series));
            continue;
        }
        if (!reader.next(words)) reader.fail("series '" + series.name + "': its numbers are missing");
        if (words.size() != count) {
            reader.fail("series '" + series.name + "': " + std::to_string(words.size()) + " numbers where " +
                        std::to_string(count) + " were declared");
        }
        series.values.reserve(count);
        for (const auto& w : words) series.values.push_back(reader.number(w, "series value"));
        checkpoint.series.push_back(std::move(series));
    }
    expect_end(reader, "series");
    return checkpoint;
}

ConfigRecord read_config(const std::filesystem::path& path) { return read_file(path, parse_config); }

CheckpointRecord read_checkpoint(const std::filesystem::path& path) { return read_file(path, parse_checkpoint); }

void write_config(std::ostream& out, const ConfigRecord& record) {
    out << "# lengths in units of the small radius a; x flow, y gradient, z vorticity\n"
        << "lubdyn-config 1\n";
    write_body(out, record);
}

void write_checkpoint(std::ostream& out, const CheckpointRecord& checkpoint) {
    out << "# lubdyn checkpoint: the run's clock (time 1/gammadot) and parameters, the configuration and the\n"
        << "# contact states (tangential stretch xi, units a)\n"
        << "lubdyn-checkpoint 4\n";
    out.precision(std::numeric_limits<double>::max_digits10);
    const ClockRecord clock = checkpoint.clock.value_or(ClockRecord{});
    out << "time " << clock.time << "\nsteps " << clock.steps << "\nlast_dt " << clock.last_dt << "\nsolved_dt "
        << clock.solved_dt << "\noffset " << clock.offset << "\nstrain "
        << clock.accumulated_strain.value_or(checkpoint.config.strain) << "\ndirection " << clock.direction << '\n';
    out << "parameters " << checkpoint.parameters.size() << '\n';
    for (const auto& q : checkpoint.parameters) {
        const auto bad = [](const std::string& w) { return w.empty() || w.find_first_of(" \t\r\n#") != std::string::npos; };
        if (bad(q.name) || bad(q.value)) {
            throw ConfigFileError("checkpoint parameter '" + q.name + "' = '" + q.value + "': names and values must be single words");
        }
        out << q.name << ' ' << q.value << '\n';
    }
    write_body(out, checkpoint.config);
    out << "contacts " << checkpoint.contacts.size() << '\n';
    for (const auto& c : checkpoint.contacts) {
        out << c.i << ' ' << c.j << ' ' << c.xi.x() << ' ' << c.xi.y() << ' ' << c.xi.z() << '\n';
    }
    out << "series " << checkpoint.series.size() << '\n';
    for (const auto& q : checkpoint.series) {
        if (q.name.empty() || q.name.find_first_of(" \t\r\n#") != std::string::npos) {
            throw ConfigFileError("checkpoint series '" + q.name + "': its name must be a single word");
        }
        out << q.name << ' ' << q.values.size() << '\n';
        if (q.values.empty()) continue;
        for (std::size_t k = 0; k < q.values.size(); ++k) out << (k ? " " : "") << q.values[k];
        out << '\n';
    }
}

void write_file(const std::filesystem::path& path, const std::string& text) {
    write_atomically(path, [&](std::ostream& out) { out << text; });
}

void write_config(const std::filesystem::path& path, const ConfigRecord& record) {
    write_atomically(path, [&](std::ostream& out) { write_config(out, record); });
}

void write_checkpoint(const std::filesystem::path& path, const CheckpointRecord& checkpoint) {
    write_atomically(path, [&](std::ostream& out) { write_checkpoint(out, checkpoint); });
}

}  // namespace lubdyn::io
