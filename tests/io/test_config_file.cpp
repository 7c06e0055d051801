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
