// libFuzzer target: the scenario parser (TOML, keys, generators, overrides). Any input must
// give a Scenario or a ScenarioError: another exception, a crash, a hang or a sanitizer report
// is a bug. Seed corpus: examples/*.toml.
#include <cstddef>
#include <cstdint>
#include <string>

#include "demmat/io/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    try {
        const auto s = demmat::io::parse_scenario(text, "fuzz.toml");
        if (s.particles.size() <= 20000) (void)demmat::io::build_world(s);
    } catch (const demmat::io::ScenarioError&) {
    }
    return 0;
}
