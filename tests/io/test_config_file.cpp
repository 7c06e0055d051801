#include <lubdyn/init/random_bidisperse.hpp>
#include <lubdyn/io/config_file.hpp>

#include <catch2/catch.hpp>

#include <filesystem>
#include <sstream>

using namespace lubdyn;
using Catch::Matchers::Contains;

namespace {

io::ConfigRecord parse(const std::string& text) {
    std::istringstream in(text);
    return io::parse_config(in, "test.conf");
}

}  // namespace

TEST_CASE("config file: round trip keeps every bit", "[io]") {
    const auto c = init::random_bidisperse<3>({.n = 100, .phi = 0.4, .seed = 2, .strain = 0.731});
    const auto path = std::filesystem::temp_directory_path() / "lubdyn_roundtrip.conf";
    io::write_config(path, io::to_record(c));
    const auto back = io::read_configuration<3>(path);
    CHECK(back.particles.position == c.particles.position);
    CHECK(back.particles.radius == c.particles.radius);
    CHECK(back.box.lengths() == c.box.lengths());
    CHECK(back.box.strain() == c.box.strain());
    CHECK(back.box.offset() == c.box.offset());
    CHECK_FALSE(std::filesystem::exists(path.string() + ".partial"));
    std::filesystem::remove(path);
}

TEST_CASE("config file: comments anywhere and extra columns and wrapping on reading", "[io]") {
    const auto rec = parse(
        "# a 2D monolayer\n"
        "lubdyn-config 1   # version\n"
        "\n"
        "box 10 10 0\n"
        "strain 0.25\n"
        "particles 2  # two of them\n"
        "3 11 0 1.0 extra\n"
        "# between particles\n"
        "1 -1 0 1.4\n");
    CHECK(rec.dimension() == 2);
    CHECK(rec.particles.size() == 2);
    const auto c = io::from_record<2>(rec);
    CHECK((c.particles.position[0] - Vec3(0.5, 1, 0)).norm() < 1e-12);
    CHECK((c.particles.position[1] - Vec3(3.5, 9, 0)).norm() < 1e-12);
    CHECK_THROWS_WITH(io::from_record<3>(rec), Contains("2D"));
}

TEST_CASE("config file: malformed input names file and line and reason", "[io]") {
    const std::string head = "lubdyn-config 1\nbox 10 10 10\nstrain 0\n";
    CHECK_THROWS_WITH(parse("box 10 10 10\n"), Contains("test.conf:1") && Contains("lubdyn-config"));
    CHECK_THROWS_WITH(parse("lubdyn-config 2\n"), Contains("test.conf:1") && Contains("version"));
    CHECK_THROWS_WITH(parse("lubdyn-config 1\nbox 10 x 10\n"), Contains("test.conf:2") && Contains("'x'"));
    CHECK_THROWS_WITH(parse("lubdyn-config 1\nbox 10 10\n"), Contains("test.conf:2") && Contains("3 value"));
    CHECK_THROWS_WITH(parse("lubdyn-config 1\nbox -1 10 10\n"), Contains("test.conf:2") && Contains("> 0"));
    CHECK_THROWS_WITH(parse(head + "particles 2\n1 1 1 1\n"), Contains("test.conf:5") && Contains("end of file"));
    CHECK_THROWS_WITH(parse(head + "particles 1\n1 1 1 1\n2 2 2 1\n"), Contains("test.conf:6") && Contains("more particle"));
    CHECK_THROWS_WITH(parse(head + "particles 1\n1 1 1 -1\n"), Contains("test.conf:5") && Contains("radius"));
    CHECK_THROWS_WITH(parse(head + "particles 1\n1 1 1\n"), Contains("test.conf:5") && Contains("x y z radius"));
    CHECK_THROWS_WITH(parse(head + "particles 1.5\n"), Contains("test.conf:4") && Contains("integer"));
    CHECK_THROWS_WITH(parse(head + "particles 1\n1 1 nan 1\n"), Contains("test.conf:5") && Contains("finite"));
    CHECK_THROWS_WITH(parse("lubdyn-config 1\nbox 10 10 0\nstrain 0\nparticles 1\n1 1 2 1\n"),
                      Contains("test.conf:5") && Contains("2D"));
    CHECK_THROWS_WITH(parse(head + "atoms 1\n"), Contains("test.conf:4") && Contains("'particles'"));
    CHECK_THROWS_WITH(io::read_config("/nonexistent/file.conf"), Contains("/nonexistent/file.conf") && Contains("cannot open"));
}

TEST_CASE("checkpoint: round trip with contact states and malformed contacts", "[io]") {
    io::CheckpointRecord c{io::to_record(init::random_bidisperse<3>({.n = 40, .phi = 0.4, .seed = 3})), {}};
    c.contacts = {{1, 5, Vec3(1e-5, -2.5e-6, 3.0 / 7.0 * 1e-4)}, {2, 3, Vec3::Zero()}};
    std::stringstream text;
    io::write_checkpoint(text, c);
    const auto back = io::parse_checkpoint(text, "test.ckpt");
    CHECK(back.config.particles.position == c.config.particles.position);
    REQUIRE(back.contacts.size() == 2);
    CHECK(back.contacts[0].xi == c.contacts[0].xi);
    CHECK(back.contacts[1].j == 3);
    auto parse_ck = [](const std::string& s) {
        std::istringstream in(s);
        return io::parse_checkpoint(in, "test.ckpt");
    };
    const std::string head = "lubdyn-checkpoint 1\nbox 10 10 10\nstrain 0\nparticles 2\n1 1 1 1\n4 4 4 1\n";
    CHECK_NOTHROW(parse_ck(head + "contacts 0\n"));
    CHECK_THROWS_WITH(parse_ck(head + "contacts 1\n1 0 0 0 0\n"), Contains("test.ckpt:8") && Contains("i < j"));
    CHECK_THROWS_WITH(parse_ck(head + "contacts 1\n0 2 0 0 0\n"), Contains("i < j < 2"));
    CHECK_THROWS_WITH(parse_ck(head + "contacts 1\n0 1 0 0\n"), Contains("xi_x xi_y xi_z"));
    CHECK_THROWS_WITH(parse_ck(head + "contacts 2\n0 1 0 0 0\n"), Contains("end of file"));
    CHECK_THROWS_WITH(parse_ck(head), Contains("'contacts'"));
    CHECK_THROWS_WITH(parse_ck("lubdyn-config 1\n"), Contains("lubdyn-checkpoint"));
}

TEST_CASE("checkpoint: the run's clock and parameters read back; formats 1 to 3 are still read", "[io]") {
    io::CheckpointRecord c{io::to_record(init::random_bidisperse<3>({.n = 30, .phi = 0.4, .seed = 4})), {}};
    c.clock = io::ClockRecord{.time = 1.0 / 3.0, .steps = 12345, .last_dt = 2.0 / 7.0 * 1e-4, .solved_dt = 1e-4 / 3.0,
                              .offset = 0.1 + 0.2, .accumulated_strain = 7.0 / 3.0, .direction = -1};
    c.parameters = {{"kn", "100000"}, {"integrator", "implicit"}};
    std::stringstream text;
    io::write_checkpoint(text, c);
    const auto back = io::parse_checkpoint(text, "test.ckpt");
    REQUIRE(back.clock.has_value());
    CHECK(back.clock->time == c.clock->time);  // bit for bit
    CHECK(back.clock->steps == 12345);
    CHECK(back.clock->last_dt == c.clock->last_dt);
    CHECK(back.clock->solved_dt == c.clock->solved_dt);
    CHECK(back.clock->offset == c.clock->offset);
    CHECK(back.clock->accumulated_strain == c.clock->accumulated_strain);
    CHECK(back.clock->direction == -1);
    CHECK(back.parameters == c.parameters);
    auto parse_ck = [](const std::string& s) {
        std::istringstream in(s);
        return io::parse_checkpoint(in, "test.ckpt");
    };
    const std::string body = "box 10 10 10\nstrain 0\nparticles 2\n1 1 1 1\n4 4 4 1\ncontacts 0\n";
    const std::string clock = "lubdyn-checkpoint 2\ntime 1\nsteps 10\nlast_dt 1e-4\nsolved_dt 1e-4\noffset 0\n";
    CHECK(!parse_ck("lubdyn-checkpoint 1\n" + body).clock.has_value());
    CHECK(parse_ck(clock + "parameters 1\nmu 1\n" + body).parameters.size() == 1);
    // A long run passes 2^32 steps: its checkpoint still reads back.
    CHECK(parse_ck("lubdyn-checkpoint 2\ntime 1\nsteps 5000000000\nlast_dt 1e-4\nsolved_dt 1e-4\noffset 0\nparameters 0\n" + body)
              .clock->steps == 5000000000ull);
    CHECK_THROWS_WITH(parse_ck(clock + "parameters 2\nmu 1\nmu 2\n" + body), Contains("test.ckpt:9") && Contains("twice"));
    CHECK_THROWS_WITH(parse_ck(clock + "parameters 1\nmu\n" + body), Contains("name value"));
    CHECK_THROWS_WITH(parse_ck("lubdyn-checkpoint 2\ntime -1\nsteps 1\nlast_dt 0\nsolved_dt 0\noffset 0\nparameters 0\n" + body),
                      Contains(">= 0"));
    CHECK_THROWS_WITH(parse_ck("lubdyn-checkpoint 5\n"), Contains("version '5'") && Contains("1 to 4"));
    // Before format 4 the flow never reversed: no accumulated strain of its own, direction 1.
    const auto v3 = parse_ck("lubdyn-checkpoint 3\ntime 1\nsteps 10\nlast_dt 1e-4\nsolved_dt 1e-4\noffset 0\nparameters 0\n" +
                             body + "series 0\n");
    CHECK((!v3.clock->accumulated_strain && v3.clock->direction == 1));
    CHECK_THROWS_WITH(parse_ck("lubdyn-checkpoint 4\ntime 1\nsteps 10\nlast_dt 1e-4\nsolved_dt 1e-4\noffset 0\nstrain 0\n"
                               "direction 0\nparameters 0\n" + body + "series 0\n"),
                      Contains("1 or -1"));
    CHECK_THROWS_WITH(parse_ck(clock + "parameters 0\n" + body.substr(0, body.size() - 11) + "contacts 2\n0 1 0 0 0\n0 1 0 0 0\n"),
                      Contains("without repeats"));
    io::CheckpointRecord spaced = c;
    spaced.parameters = {{"config", "my file.conf"}};
    std::stringstream sink;
    CHECK_THROWS_WITH(io::write_checkpoint(sink, spaced), Contains("single words"));
}

TEST_CASE("checkpoint: format 3 keeps a driver's named series bit for bit, empty ones too", "[io]") {
    io::CheckpointRecord c{io::to_record(init::random_bidisperse<3>({.n = 20, .phi = 0.3, .seed = 5})), {}};
    c.clock = io::ClockRecord{};
    c.series = {{"averages", {1.0 / 3.0, -2.5e-300, 7.0, 0.1 + 0.2}}, {"nothing", {}}, {"angular", {4.0}}};
    std::stringstream text;
    io::write_checkpoint(text, c);
    const auto back = io::parse_checkpoint(text, "test.ckpt");
    REQUIRE(back.series.size() == 3);
    CHECK(back.series[0].name == "averages");
    CHECK(back.series[0].values == c.series[0].values);
    CHECK(back.series[1].values.empty());
    REQUIRE(back.find_series("angular"));
    CHECK(back.find_series("angular")->values == std::vector<double>{4.0});
    CHECK(back.find_series("absent") == nullptr);
    auto parse_ck = [](const std::string& s) {
        std::istringstream in(s);
        return io::parse_checkpoint(in, "test.ckpt");
    };
    const std::string head = "lubdyn-checkpoint 3\ntime 1\nsteps 10\nlast_dt 1e-4\nsolved_dt 1e-4\noffset 0\nparameters 0\n"
                             "box 10 10 10\nstrain 0\nparticles 2\n1 1 1 1\n4 4 4 1\ncontacts 0\n";
    CHECK(parse_ck(head + "series 0\n").series.empty());
    CHECK_THROWS_WITH(parse_ck(head + "series 1\na 3\n1 2\n"), Contains("2 numbers where 3 were declared"));
    CHECK_THROWS_WITH(parse_ck(head + "series 2\na 1\n1\na 1\n2\n"), Contains("twice"));
    CHECK_THROWS_WITH(parse_ck(head + "series 1\na 1\nnan\n"), Contains("not a finite number"));
    CHECK_THROWS_WITH(parse_ck(head), Contains("series"));
    io::CheckpointRecord bad = c;
    bad.series = {{"two words", {1.0}}};
    std::stringstream sink;
    CHECK_THROWS_WITH(io::write_checkpoint(sink, bad), Contains("single word"));
}

TEST_CASE("config files from elsewhere: line endings, a last line without newline, lying counts", "[io]") {
    auto parse = [](const std::string& s) {
        std::istringstream in(s);
        return io::parse_config(in, "other.conf");
    };
    // Windows line endings and no newline after the last line are accepted as they are.
    const auto crlf = parse("lubdyn-config 1\r\nbox 10 10 10\r\nstrain 0.5\r\nparticles 2\r\n1 1 1 1\r\n4 4 4 1.4");
    REQUIRE(crlf.particles.size() == 2);
    CHECK(crlf.particles.radius[1] == 1.4);
    CHECK(crlf.strain == 0.5);
    // A count far beyond the lines given fails at the end of the file, naming it, without
    // first reserving memory for the claim.
    CHECK_THROWS_WITH(parse("lubdyn-config 1\nbox 10 10 10\nstrain 0\nparticles 4000000000\n1 1 1 1\n"),
                      Contains("other.conf:5") && Contains("after 1 of 4000000000"));
    CHECK_THROWS_WITH(parse("lubdyn-config 1\nbox 10 10 10\nstrain 0\nparticles 1\n1 inf 1 1\n"), Contains("finite"));
    CHECK_THROWS_WITH(parse("lubdyn-config 1\nbox 10 10 10\nstrain 0\nparticles 1\n1 1 1 0\n"), Contains("radius must be > 0"));
    // Positions outside the box are kept as written by the parser and wrapped by from_record.
    const auto outside = parse("lubdyn-config 1\nbox 10 10 10\nstrain 0\nparticles 1\n12 -1 5 1\n");
    CHECK(outside.particles.position[0] == Vec3(12, -1, 5));
    const auto wrapped = io::from_record<3>(outside);
    CHECK((wrapped.particles.position[0] - Vec3(2, 9, 5)).norm() < 1e-12);
}
