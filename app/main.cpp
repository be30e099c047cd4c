// demmat command line. Subcommands:
//   demmat validate [-o DIR]   runs the paper's Tests 1-3 (Table 2, Fig 5) and writes CSV files
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "app/validate_command.hpp"

int main(int argc, char** argv) {
    CLI::App app{"demmat: discrete element simulations of visco-elastic granular media"};
    app.set_version_flag("--version", std::string("demmat ") + DEMMAT_VERSION);
    app.require_subcommand(0, 1);

    demmat::app::ValidateOptions validate;
    auto* cmd_validate = app.add_subcommand("validate", "Run the paper's validation Tests 1-3 and print Table 2");
    cmd_validate->add_option("-o,--output", validate.output_dir, "Directory for table2.csv and the Fig 5 trajectories");

    CLI11_PARSE(app, argc, argv);
    try {
        if (*cmd_validate) return demmat::app::run_validate(validate);
    } catch (const std::exception& e) {
        fmt::print(stderr, "demmat: error: {}\n", e.what());
        return 1;
    }
    fmt::print("demmat {}\n{}", DEMMAT_VERSION, app.help());
    return 0;
}
