// A user's program: generate a configuration, write and read it back, count its pairs.
#include <lubdyn/lubdyn.hpp>

#include <cstdio>
#include <filesystem>

int main() {
    using namespace lubdyn;
    auto config = init::random_bidisperse<2>({.n = 50, .phi = 0.5, .seed = 1});
    const auto path = std::filesystem::temp_directory_path() / "lubdyn_consumer.conf";
    io::write_config(path, io::to_record(config));
    const auto back = io::read_configuration<2>(path);
    PairList<2> pairs;
    pairs.build(back.box, back.particles.position, back.particles.radius);
    std::printf("%zu particles, %zu pairs\n", back.particles.size(), pairs.pairs().size());
    std::filesystem::remove(path);
    return back.particles.size() == 50 ? 0 : 1;
}
