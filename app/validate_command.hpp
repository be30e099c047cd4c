#pragma once
#include <string>

namespace demmat::app {

struct ValidateOptions {
    std::string output_dir;  // empty: print only
};

// Prints the reproduced Table 2 (and, with an output directory, writes table2.csv and
// fig5_<test>_<partner>_<N>.csv with the trajectories of the three schemes and the exact one).
int run_validate(const ValidateOptions& options);

}  // namespace demmat::app
