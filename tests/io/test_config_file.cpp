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
