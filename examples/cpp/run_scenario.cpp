// A scenario file run as `demmat run` runs it (the same files in the output directory), with
// the library's rules for the time step, from another program:
//   run_scenario SCENARIO.toml [OUTDIR] [KEY=VALUE ...]
#include <cstdio>
#include <string>

#include "demmat/run/driver.hpp"

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: %s SCENARIO.toml [OUTDIR] [KEY=VALUE ...]\n", argv[0]);
        return 2;
    }
    demmat::run::RunOptions options;
    options.scenario = argv[1];
    if (argc > 2) options.output_dir = argv[2];
    for (int k = 3; k < argc; ++k) options.overrides.emplace_back(argv[k]);
    options.quiet = true;
    options.print_err = [](const std::string& message) { std::fprintf(stderr, "[demmat] %s", message.c_str()); };
    return demmat::run::run_scenario(options);
}
