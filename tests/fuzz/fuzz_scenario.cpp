// libFuzzer target: the scenario parser (TOML, keys, generators, overrides). Any input must
// give a Scenario or a ScenarioError: another exception, a crash, a hang or a sanitizer report
// is a bug. Seed corpus: examples/*.toml. Generation is capped well below the defaults
// (20,000 particles, 200,000 insertion tries), so each input stays quick under the sanitizers
// and the fuzzer spends its time on the parser's logic rather than on filling big boxes.
#include <cstddef>
#include <cstdint>
#include <string>

#include "demmat/io/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    try {
        const demmat::io::GenerationLimits limits{20000, 200000};
        const auto s = demmat::io::parse_scenario(text, "fuzz.toml", {}, limits);
        (void)demmat::io::build_world(s);
    } catch (const demmat::io::ScenarioError&) {
    }
    return 0;
}
