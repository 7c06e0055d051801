// The lubdyn-config text format: parser with file/line diagnostics, atomic writer.
#include <lubdyn/io/config_file.hpp>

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

ConfigRecord parse_config(std::istream& in, const std::string& source) {
    Reader reader(in, source);
    ConfigRecord record;
    auto header = reader.expect("lubdyn-config", 1);
    if (header[1] != "1") reader.fail("unsupported format version '" + header[1] + "' (this reader knows 1)");

    auto box = reader.expect("box", 3);
    for (int k = 0; k < 3; ++k) record.box_lengths[k] = reader.number(box[k + 1], "box length");
    if (record.box_lengths.x() <= 0.0 || record.box_lengths.y() <= 0.0) reader.fail("box Lx and Ly must be > 0");
    if (record.box_lengths.z() < 0.0) reader.fail("box Lz must be > 0, or 0 for a 2D monolayer");

    record.strain = reader.number(reader.expect("strain", 1)[1], "strain");

    auto count = reader.expect("particles", 1);
    const double n = reader.number(count[1], "particle count");
    if (n < 0.0 || n != std::floor(n) || n > static_cast<double>(std::numeric_limits<std::uint32_t>::max())) {
        reader.fail("particle count '" + count[1] + "' is not a non-negative integer");
    }
    const auto n_particles = static_cast<std::size_t>(n);
    record.particles.position.reserve(n_particles);
    record.particles.radius.reserve(n_particles);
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
    if (reader.next(words)) reader.fail("more particle lines than the " + std::to_string(n_particles) + " declared");
    return record;
}

ConfigRecord read_config(const std::filesystem::path& path) {
    std::ifstream in(path);
    if (!in) throw ConfigFileError(path.string() + ": cannot open for reading");
    return parse_config(in, path.string());
}

void write_config(std::ostream& out, const ConfigRecord& record) {
    out.precision(std::numeric_limits<double>::max_digits10);
    out << "# lengths in units of the small radius a; x flow, y gradient, z vorticity\n"
        << "lubdyn-config 1\n"
        << "box " << record.box_lengths.x() << ' ' << record.box_lengths.y() << ' ' << record.box_lengths.z() << '\n'
        << "strain " << record.strain << '\n'
        << "particles " << record.particles.size() << '\n';
    for (std::size_t p = 0; p < record.particles.size(); ++p) {
        const Vec3& r = record.particles.position[p];
        out << r.x() << ' ' << r.y() << ' ' << r.z() << ' ' << record.particles.radius[p] << '\n';
    }
}

void write_config(const std::filesystem::path& path, const ConfigRecord& record) {
    std::filesystem::path temporary = path;
    temporary += ".partial";
    {
        std::ofstream out(temporary);
        if (!out) throw ConfigFileError(temporary.string() + ": cannot open for writing");
        write_config(out, record);
        out.flush();
        if (!out) throw ConfigFileError(temporary.string() + ": write failed");
    }
    std::error_code ec;
    std::filesystem::rename(temporary, path, ec);
    if (ec) throw ConfigFileError(path.string() + ": cannot replace (" + ec.message() + ")");
}

}  // namespace lubdyn::io
