// The GSD file layer: what is written reads back, frame by frame, through growth of the index
// and name list, truncation and reopening; a file that is not GSD is refused. (The python3-gsd
// reader checks the same files independently in tests/drivers/check_trajectory.py.)
#include <lubdyn/io/gsd_file.hpp>

#include <catch2/catch.hpp>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <vector>

using namespace lubdyn::io;

namespace {

std::filesystem::path scratch(const char* name) { return std::filesystem::temp_directory_path() / name; }

}  // namespace

TEST_CASE("gsd: chunks of every type read back, across index and name-list growth", "[io]") {
    const auto path = scratch("lubdyn_test_gsd_roundtrip.gsd");
    {
        auto f = GsdFile::create(path, "lubdyn-test", "hoomd", (1u << 16) | 4);
        for (std::uint64_t frame = 0; frame < 400; ++frame) {  // 400 frames × 6 chunks: the index grows
            f.write_scalar<std::uint64_t>("configuration/step", 7 * frame);
            const std::vector<float> x = {1.5f, -2.0f, static_cast<float>(frame), 4.0f, 5.0f, 6.0f};
            f.write_chunk<float>("particles/position", x, 3);
            f.write_chunk<std::uint32_t>("particles/typeid", std::vector<std::uint32_t>{0, 1});
            f.write_scalar<double>("log/strain", 0.25 * static_cast<double>(frame));
            f.write_chunk<std::uint8_t>("log/flags", std::vector<std::uint8_t>{1, 0, 1});
            // A long name written later: the name list grows too.
            if (frame == 300) f.write_scalar<std::int32_t>("log/" + std::string(200, 'n'), -3);
            f.end_frame();
        }
        CHECK(f.frames() == 400);
    }
    auto g = GsdFile::open(path);
    CHECK(g.frames() == 400);
    CHECK(g.read_chunk<std::uint64_t>(123, "configuration/step")[0] == 861);
    CHECK(g.read_chunk<float>(399, "particles/position") == std::vector<float>{1.5f, -2.0f, 399.0f, 4.0f, 5.0f, 6.0f});
    CHECK(g.read_chunk<double>(17, "log/strain")[0] == 4.25);
    CHECK(g.read_chunk<std::uint8_t>(5, "log/flags") == std::vector<std::uint8_t>{1, 0, 1});
    CHECK(g.read_chunk<std::int32_t>(300, "log/" + std::string(200, 'n'))[0] == -3);
    CHECK(!g.has_chunk(299, "log/" + std::string(200, 'n')));
    CHECK_THROWS_AS(g.read_chunk<double>(400, "log/strain"), GsdError);
    std::filesystem::remove(path);
}

TEST_CASE("gsd: a truncated file continues after the frames it keeps", "[io]") {
    const auto path = scratch("lubdyn_test_gsd_truncate.gsd");
    {
        auto f = GsdFile::create(path, "lubdyn-test", "hoomd", (1u << 16) | 4);
        for (int frame = 0; frame < 10; ++frame) {
            f.write_scalar<double>("log/strain", frame);
            f.end_frame();
        }
    }
    {
        auto f = GsdFile::open(path);
        f.truncate_frames(6);
        CHECK(f.frames() == 6);
        f.write_scalar<double>("log/strain", 60.0);
        f.end_frame();
    }
    const auto g = GsdFile::open(path);
    CHECK(g.frames() == 7);
    CHECK(g.read_chunk<double>(5, "log/strain")[0] == 5.0);
    CHECK(g.read_chunk<double>(6, "log/strain")[0] == 60.0);
    std::filesystem::remove(path);
}

TEST_CASE("gsd: bad chunks and files that are not GSD are refused with the reason", "[io]") {
    const auto path = scratch("lubdyn_test_gsd_bad.gsd");
    auto f = GsdFile::create(path, "lubdyn-test", "hoomd", 1u << 16);
    CHECK_THROWS_WITH(f.write_chunk<float>("p", std::vector<float>{1, 2, 3, 4}, 3), Catch::Contains("rows of 3"));
    f.write_scalar<double>("x", 1.0);
    CHECK_THROWS_WITH(f.write_scalar<double>("x", 2.0), Catch::Contains("written twice"));
    const auto text = scratch("lubdyn_test_not_gsd.gsd");
    std::ofstream(text) << std::string(300, 'x');
    CHECK_THROWS_WITH(GsdFile::open(text), Catch::Contains("not a GSD file"));
    std::ofstream(text) << "short";
    CHECK_THROWS_WITH(GsdFile::open(text), Catch::Contains("shorter than a GSD header"));
    CHECK_THROWS_AS(GsdFile::open(scratch("lubdyn_test_no_such_file.gsd")), GsdError);
    std::filesystem::remove(path);
    std::filesystem::remove(text);
}
