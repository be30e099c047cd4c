#include <CLI/CLI.hpp>
#include <fmt/format.h>

int main(int argc, char** argv) {
    CLI::App app{"demmat: discrete element simulations of visco-elastic granular media"};
    app.set_version_flag("--version", std::string("demmat ") + DEMMAT_VERSION);
    CLI11_PARSE(app, argc, argv);
    fmt::print("demmat {}\n", DEMMAT_VERSION);
    return 0;
}
