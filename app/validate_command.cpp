#include "app/validate_command.hpp"

#include <filesystem>
#include <fmt/format.h>
#include <fmt/os.h>

#include "demmat/validation/paper_tests.hpp"
#include "demmat/validation/released_reading.hpp"

namespace demmat::app {

using validation::Partner;

namespace {

// Table 2 as printed in the paper (the error of eq 43, m), for T_c/10 and T_c/30.
constexpr double kPaperTable2[3][3][2] = {
    {{0.000018, 0.000002}, {0.000179, 0.000021}, {0.006101, 0.002079}},
    {{0.000111, 0.000033}, {0.000300, 0.000082}, {0.000657, 0.000139}},
    {{0.000427, 0.000034}, {0.000594, 0.000083}, {0.000805, 0.000140}},
};
constexpr IntegratorKind kSchemes[3] = {IntegratorKind::gear5, IntegratorKind::velocity_verlet, IntegratorKind::taylor};

std::string write_to(const std::string& dir, const std::string& name) { return (std::filesystem::path(dir) / name).string(); }

}  // namespace

int run_validate(const ValidateOptions& opt) {
    if (!opt.output_dir.empty()) std::filesystem::create_directories(opt.output_dir);
    std::string csv = "test,partner,scheme,steps_per_collision,dt,error_rms_m,paper_error_m\n";
    fmt::print("Table 2 reproduced: error of eq 43 (RMS of z, m) over 2 T_c from first contact, Hooke law\n");
    fmt::print("{:>4} {:>9} {:>7} | {:>11} {:>11} | {:>11} {:>11}   (demmat | paper)\n", "test", "partner", "scheme",
               "T_c/10", "T_c/30", "T_c/10", "T_c/30");
    for (int test = 1; test <= 3; ++test)
        for (Partner partner : {Partner::wall, Partner::particle})
            for (int s = 0; s < 3; ++s) {
                double err[2];
                const double divisions[2] = {10, 30};
                for (int k = 0; k < 2; ++k) {
                    validation::PaperTestCase c{test, partner, kSchemes[s], divisions[k]};
                    const auto r = validation::run_paper_test(c);
                    err[k] = r.error;
                    csv += fmt::format("{},{},{},{},{:.6e},{:.6e},{:.6e}\n", test,
                                       partner == Partner::wall ? "wall" : "particle", to_string(kSchemes[s]),
                                       divisions[k], r.dt, r.error, kPaperTable2[test - 1][s][k]);
                    if (!opt.output_dir.empty() && s == 0) {
                        // one file per test, partner and dt with all schemes beside the exact solution
                        std::vector<validation::PaperTestResult> runs;
                        for (auto scheme : kSchemes)
                            runs.push_back(validation::run_paper_test({test, partner, scheme, divisions[k]}));
                        auto out = fmt::output_file(write_to(opt.output_dir,
                            fmt::format("fig5_test{}_{}_{:g}.csv", test, partner == Partner::wall ? "wall" : "particle",
                                        divisions[k])));
                        out.print("t,exact,gear5,verlet,taylor\n");
                        for (std::size_t i = 0; i < runs[0].time.size(); ++i)
                            out.print("{:.9e},{:.9e},{:.9e},{:.9e},{:.9e}\n", runs[0].time[i], runs[0].z_analytic[i],
                                      runs[0].z_method[i], runs[1].z_method[i], runs[2].z_method[i]);
                    }
                }
                fmt::print("{:>4} {:>9} {:>7} | {:11.6f} {:11.6f} | {:11.6f} {:11.6f}\n", test,
                           partner == Partner::wall ? "wall" : "particle", to_string(kSchemes[s]), err[0], err[1],
                           kPaperTable2[test - 1][s][0], kPaperTable2[test - 1][s][1]);
            }
    // the second reading (validation/released_reading.hpp): released 0.08 m from contact, Hertz,
    // the partner a free sphere, eq 43 from the release to contact + 2 T_c
    std::string released_csv = "test,scheme,steps_per_collision,dt,error_rms_m,paper_error_m\n";
    fmt::print("\nTable 2, second reading: released {:g} m from contact at 1 m/s onto a free sphere, Hertz law,\n"
               "error of eq 43 from the release to contact + 2 T_c\n", validation::kReleaseGap);
    fmt::print("{:>4} {:>7} | {:>11} {:>11} | {:>11} {:>11}   (demmat | paper)\n", "test", "scheme", "T_c/10", "T_c/30",
               "T_c/10", "T_c/30");
    for (int test = 1; test <= 3; ++test)
        for (int s = 0; s < 3; ++s) {
            double err[2];
            const double divisions[2] = {10, 30};
            for (int k = 0; k < 2; ++k) {
                const auto r = validation::run_released_test(test, kSchemes[s], divisions[k]);
                err[k] = r.error;
                released_csv += fmt::format("{},{},{},{:.6e},{:.6e},{:.6e}\n", test, to_string(kSchemes[s]), divisions[k],
                                            r.dt, r.error, kPaperTable2[test - 1][s][k]);
            }
            fmt::print("{:>4} {:>7} | {:11.6f} {:11.6f} | {:11.6f} {:11.6f}\n", test, to_string(kSchemes[s]), err[0], err[1],
                       kPaperTable2[test - 1][s][0], kPaperTable2[test - 1][s][1]);
        }
    if (!opt.output_dir.empty()) {
        auto released = fmt::output_file(write_to(opt.output_dir, "table2_released.csv"));
        released.print("{}", released_csv);
        fmt::print("wrote {}\n", write_to(opt.output_dir, "table2_released.csv"));
        auto out = fmt::output_file(write_to(opt.output_dir, "table2.csv"));
        out.print("{}", csv);
        fmt::print("wrote {}\n", write_to(opt.output_dir, "table2.csv"));
        // error against dt for the convergence plot and the fitted orders
        auto conv = fmt::output_file(write_to(opt.output_dir, "convergence.csv"));
        conv.print("test,partner,scheme,steps_per_collision,dt,error_rms_m\n");
        for (int test = 1; test <= 3; ++test)
            for (Partner partner : {Partner::wall, Partner::particle})
                for (auto scheme : kSchemes)
                    for (double n : {10.0, 15.0, 20.0, 30.0, 40.0, 60.0, 80.0, 120.0, 160.0}) {
                        const auto r = validation::run_paper_test({test, partner, scheme, n});
                        conv.print("{},{},{},{},{:.6e},{:.6e}\n", test, partner == Partner::wall ? "wall" : "particle",
                                   to_string(scheme), n, r.dt, r.error);
                    }
        fmt::print("wrote {}\n", write_to(opt.output_dir, "convergence.csv"));
    }
    return 0;
}

}  // namespace demmat::app
