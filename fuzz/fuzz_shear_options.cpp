// libFuzzer target: lubdyn-shear's option parser. The input is split into arguments at
// newlines; any argument list either parses or ends with an exit code, never a crash.
#include "options.hpp"

#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    std::vector<std::string> args{"lubdyn-shear"};
    std::istringstream lines(text);
    for (std::string line; std::getline(lines, line) && args.size() < 64;) args.push_back(line);
    std::vector<const char*> argv;
    for (const auto& a : args) argv.push_back(a.c_str());
    shear::Params p;
    std::ostringstream out, err;
    (void)shear::parse_options(static_cast<int>(argv.size()), argv.data(), p, out, err);
    return 0;
}
