// Scenario files: what a valid file builds, and that every kind of bad input is refused with a
// message naming the file, the line and the key, and saying what was expected.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sys/stat.h>
#include <toml++/toml.h>

#include "demmat/io/input_file.hpp"
#include "demmat/io/scenario.hpp"
#include "demmat/sim/world.hpp"

using namespace demmat;
using demmat::io::parse_scenario;
using demmat::io::ScenarioError;

namespace {

// A small valid scenario; tests replace one piece of it.
const std::string kBase = R"(
[simulation]
integrator = "verlet"
dt = 1e-5
gravity = [0.0, 0.0, -9.81]
duration = 0.01

[materials.grain]
E = 1e7
nu = 0.3
gamma_n = 10.0
mu = 0.5
density = 2500.0

[[particles]]
kind = "list"
material = "grain"
positions = [[0.0, 0.0, 0.01], [0.0, 0.0, 0.03]]
radius = 0.005

[[walls]]
name = "floor"
type = "plane"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
material = "grain"
)";

std::string replace(std::string text, const std::string& from, const std::string& to) {
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return text.replace(at, from.size(), to);
}

// The error for `text`, checked to name the file, the line and the key.
std::string error_of(const std::string& text, int line, const std::string& key,
                     const std::vector<std::string>& overrides = {}) {
    try {
        parse_scenario(text, "case.toml", overrides);
    } catch (const ScenarioError& e) {
        EXPECT_EQ(e.file(), "case.toml");
        if (line > 0) {
            EXPECT_EQ(e.line(), line) << e.what();
        }
        EXPECT_EQ(e.key(), key) << e.what();
        return e.what();
    }
    ADD_FAILURE() << "no error for a bad scenario (key " << key << ")";
    return {};
}

// kBase with its [[particles]] entry (kind, material and the keys after them) replaced by `entry`.
std::string with_particles(const std::string& entry) {
    return replace(kBase, R"(kind = "list"
material = "grain"
positions = [[0.0, 0.0, 0.01], [0.0, 0.0, 0.03]]
radius = 0.005)",
                   entry);
}

int line_of(const std::string& text, const std::string& needle) {
    const auto at = text.find(needle);
    return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
}

}  // namespace

TEST(Scenario, ValidFileBuildsTheWorld) {
    const auto s = parse_scenario(kBase, "case.toml");
    EXPECT_EQ(s.particles.size(), 2u);
    EXPECT_EQ(s.walls.size(), 1u);
    ASSERT_EQ(s.stages.size(), 1u);
    EXPECT_DOUBLE_EQ(s.stages[0].duration, 0.01);
    EXPECT_EQ(s.world.integrator, IntegratorKind::velocity_verlet);
    auto world = io::build_world(s);
    EXPECT_EQ(world->particles().size(), 2u);
    EXPECT_NEAR(world->particles().mass[0], 2500.0 * 4.0 / 3.0 * M_PI * 1.25e-7, 1e-15);
    // defaults are recorded in the resolved scenario
    const toml::table resolved = toml::parse(s.resolved);
    EXPECT_EQ(resolved["contact"].as_table(), nullptr);
    EXPECT_DOUBLE_EQ(*resolved["simulation"]["impact_speed"].value<double>(), 1.0);
    EXPECT_DOUBLE_EQ(*resolved["materials"]["grain"]["gamma_t"].value<double>(), 0.0);
}

TEST(Scenario, OverridesChangeValuesAndPickArrayEntriesByName) {
    const std::string text = kBase + R"(
[[stages]]
name = "settle"
duration = 0.5
[[stages]]
name = "push"
duration = 0.1
)";
    const auto s = parse_scenario(text, "case.toml",
                                  {"materials.grain.E=2e8", "stages.push.duration=0.25", "simulation.integrator=taylor",
                                   "particles.0.radius=0.004", "simulation.gravity=[0, -9.81, 0]"});
    EXPECT_DOUBLE_EQ(s.materials[0].youngs_modulus, 2e8);
    EXPECT_DOUBLE_EQ(s.stages[1].duration, 0.25);
    EXPECT_EQ(s.world.integrator, IntegratorKind::taylor);
    EXPECT_DOUBLE_EQ(s.particles[0].radius, 0.004);
    EXPECT_DOUBLE_EQ(s.world.gravity.y, -9.81);
    // a bad override names itself
    EXPECT_THROW(parse_scenario(text, "case.toml", {"stages.pull.duration=1"}), ScenarioError);
    EXPECT_THROW(parse_scenario(text, "case.toml", {"no_equals_sign"}), ScenarioError);
}

TEST(ScenarioErrors, UnknownKeyWithDidYouMean) {
    const auto text = replace(kBase, "gamma_n = 10.0", "gama_n = 10.0");
    const auto msg = error_of(text, line_of(text, "gama_n"), "materials.grain.gama_n");
    EXPECT_NE(msg.find("unknown key"), std::string::npos) << msg;
    EXPECT_NE(msg.find("did you mean 'gamma_n'"), std::string::npos) << msg;
}

TEST(ScenarioErrors, UnknownSectionAndChoiceWithDidYouMean) {
    const auto text = kBase + "\n[outptu]\ncontacts = true\n";
    EXPECT_NE(error_of(text, 0, "outptu").find("did you mean 'output'"), std::string::npos);
    const auto bad_integrator = replace(kBase, R"(integrator = "verlet")", R"(integrator = "verlett")");
    const auto msg = error_of(bad_integrator, line_of(bad_integrator, "integrator"), "simulation.integrator");
    EXPECT_NE(msg.find("did you mean 'verlet'"), std::string::npos) << msg;
}

TEST(ScenarioErrors, WrongType) {
    const auto text = replace(kBase, "E = 1e7", R"(E = "soft")");
    const auto msg = error_of(text, line_of(text, "E = \"soft\""), "materials.grain.E");
    EXPECT_NE(msg.find("expected a number > 0 (Pa)"), std::string::npos) << msg;
    const auto vec = replace(kBase, "gravity = [0.0, 0.0, -9.81]", "gravity = [0.0, -9.81]");
    EXPECT_NE(error_of(vec, line_of(vec, "gravity"), "simulation.gravity").find("3 finite numbers"), std::string::npos);
}

TEST(ScenarioErrors, MissingRequiredValues) {
    const auto text = replace(kBase, "E = 1e7\n", "");
    EXPECT_NE(error_of(text, 0, "materials.grain.E").find("is required"), std::string::npos);
    const auto no_dt = replace(kBase, "dt = 1e-5\n", "");
    EXPECT_NE(error_of(no_dt, 0, "simulation.dt").find("dt_fraction"), std::string::npos);
    const auto no_material = replace(kBase, "material = \"grain\"\npositions", "positions");
    error_of(no_material, 0, "particles[0].material");
}

TEST(ScenarioErrors, NonPhysicalValues) {
    struct Case { std::string from, to, key, expected; };
    for (const auto& c : {Case{"radius = 0.005", "radius = -0.005", "particles[0].radius", "> 0"},
                          Case{"density = 2500.0", "density = -1.0", "materials.grain.density", ">= 0"},
                          Case{"nu = 0.3", "nu = 0.7", "materials.grain.nu", "(-1, 0.5)"},
                          Case{"nu = 0.3", "nu = -1.0", "materials.grain.nu", "(-1, 0.5)"},
                          Case{"mu = 0.5", "mu = -0.1", "materials.grain.mu", ">= 0"},
                          Case{"dt = 1e-5", "dt = 0.0", "simulation.dt", "> 0"}}) {
        const auto text = replace(kBase, c.from, c.to);
        const auto msg = error_of(text, line_of(text, c.to), c.key);
        EXPECT_NE(msg.find(c.expected), std::string::npos) << msg;
    }
}

TEST(ScenarioErrors, UnknownMaterialWithDidYouMean) {
    const auto text = replace(kBase, "material = \"grain\"\npositions", "material = \"grian\"\npositions");
    const auto msg = error_of(text, line_of(text, "\"grian\""), "particles[0].material");
    EXPECT_NE(msg.find("did you mean 'grain'"), std::string::npos) << msg;
}

TEST(ScenarioErrors, OverlappingExplicitParticles) {
    const auto text = replace(kBase, "[0.0, 0.0, 0.03]", "[0.0, 0.0, 0.015]");
    const auto msg = error_of(text, 0, "particles");
    EXPECT_NE(msg.find("overlap"), std::string::npos) << msg;
    EXPECT_NE(msg.find("allow_overlap"), std::string::npos) << msg;
    // a saved bed overlaps at its contacts: accepted when the entry says so
    const auto bed = replace(text, "radius = 0.005", "radius = 0.005\nallow_overlap = true");
    EXPECT_EQ(parse_scenario(bed, "case.toml").particles.size(), 2u);
    // ... and at its wall contacts, as long as the centres are inside the walls
    const auto on_floor = replace(bed, "[0.0, 0.0, 0.01]", "[0.0, 0.0, 0.004]");
    EXPECT_NO_THROW(io::build_world(parse_scenario(on_floor, "case.toml")));
    EXPECT_THROW(io::build_world(parse_scenario(replace(on_floor, "allow_overlap = true", ""), "case.toml")), ScenarioError);
    const auto beyond = replace(bed, "[0.0, 0.0, 0.01]", "[0.0, 0.0, -0.001]");
    EXPECT_THROW(io::build_world(parse_scenario(beyond, "case.toml")), ScenarioError);
}

// Coincident particles (a duplicated row) overlap by 2 R and are refused like any overlap
// (they were accepted: a pair at zero distance is no contact of the lists' force pass); a crowd
// of 20,000 at one point is refused at once and in bounded memory (it took 26 s and 6.3 GB
// through the lists), and one with allow_overlap stops the run at its first step
// (World.CoincidentParticlesStopTheRun).
TEST(ScenarioErrors, CoincidentExplicitParticles) {
    const auto twice = replace(kBase, "[0.0, 0.0, 0.03]", "[0.0, 0.0, 0.01]");
    const auto msg = error_of(twice, 0, "particles");
    EXPECT_NE(msg.find("particles 0 and 1 are at the same position"), std::string::npos) << msg;
    std::string crowd = "positions = [";
    for (int k = 0; k < 20000; ++k) crowd += "[0.0, 0.0, 0.01], ";
    crowd += "[0.0, 0.0, 0.01]]";
    const auto many = replace(kBase, "positions = [[0.0, 0.0, 0.01], [0.0, 0.0, 0.03]]", crowd);
    const auto crowded = error_of(many, 0, "particles");
    EXPECT_NE(crowded.find("are at the same position"), std::string::npos) << crowded;
    // two 0.1 um apart overlap by 2 R less that
    const auto near = replace(kBase, "[0.0, 0.0, 0.03]", "[0.0, 0.0, 0.0100001]");
    EXPECT_NE(error_of(near, 0, "particles").find("overlap by 0.01 m"), std::string::npos);
}

TEST(ScenarioErrors, ParticleStartingOutsideTheWalls) {
    const auto text = replace(kBase, "[0.0, 0.0, 0.01]", "[0.0, 0.0, -0.01]");
    const auto s = parse_scenario(text, "case.toml");
    try {
        io::build_world(s);
        FAIL() << "a particle beyond the floor was accepted";
    } catch (const ScenarioError& e) {
        EXPECT_NE(std::string(e.what()).find("wall 'floor'"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("beyond"), std::string::npos) << e.what();
    }
}

TEST(ScenarioErrors, UnreadableStl) {
    const auto dir = std::filesystem::temp_directory_path() / "demmat_scenario_stl";
    std::filesystem::create_directories(dir);
    std::ofstream(dir / "broken.stl") << "solid x\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n";
    const std::string text = kBase + R"(
[[walls]]
name = "tool"
type = "stl"
file = "broken.stl"
material = "grain"
)";
    try {
        parse_scenario(text, (dir / "case.toml").string());
        FAIL() << "a broken STL was accepted";
    } catch (const ScenarioError& e) {
        EXPECT_EQ(e.key(), "walls[1].file");
        EXPECT_NE(std::string(e.what()).find("broken.stl"), std::string::npos) << e.what();
    }
    const std::string missing = replace(text, "broken.stl", "missing.stl");
    EXPECT_THROW(parse_scenario(missing, (dir / "case.toml").string()), ScenarioError);
}

TEST(ScenarioErrors, TomlSyntaxErrorNamesTheLine) {
    const std::string text = kBase + "\n[output\ncontacts = true\n";
    try {
        parse_scenario(text, "case.toml");
        FAIL();
    } catch (const ScenarioError& e) {
        EXPECT_EQ(e.line(), line_of(text, "[output"));
        EXPECT_NE(std::string(e.what()).find("TOML syntax error"), std::string::npos);
    }
}

TEST(ScenarioErrors, StagesReferToExistingWalls) {
    const std::string text = kBase + R"(
[[stages]]
name = "push"
duration = 0.1
walls = { flor = { velocity = [0.0, 0.0, -0.1] } }
)";
    const auto msg = error_of(text, 0, "stages[0].walls.flor");
    EXPECT_NE(msg.find("did you mean 'floor'"), std::string::npos) << msg;
}

TEST(Scenario, GeneratorsAreDeterministicAndNonOverlapping) {
    const std::string text = with_particles(R"(kind = "random"
material = "grain"
region = { min = [-0.05, -0.05, 0.0], max = [0.05, 0.05, 0.1] }
radius = { distribution = "lognormal", mean = -5.7, std = 0.2, min = 0.002, max = 0.005 }
count = 400)");
    const auto a = parse_scenario(text, "case.toml"), b = parse_scenario(text, "case.toml");
    const auto c = parse_scenario(text, "case.toml", {"simulation.seed=2"});
    ASSERT_EQ(a.particles.size(), 400u);
    bool differs = false;
    for (std::size_t i = 0; i < a.particles.size(); ++i) {
        EXPECT_EQ(a.particles[i].position, b.particles[i].position);
        differs |= !(a.particles[i].position == c.particles[i].position);
        EXPECT_GE(a.particles[i].radius, 0.002);
        EXPECT_LE(a.particles[i].radius, 0.005);
        for (std::size_t j = 0; j < i; ++j)
            EXPECT_GE(norm(a.particles[i].position - a.particles[j].position),
                      a.particles[i].radius + a.particles[j].radius);
    }
    EXPECT_TRUE(differs) << "another seed gave the same packing";
}

// Regressions from fuzzing (CI timed out on an input that kept the generators busy): inputs
// that would make generation spin or read for ever are refused at once, naming the key.
TEST(ScenarioErrors, RadiusWindowInTheFarTailIsRefused) {
    const std::string text = with_particles(R"(kind = "random"
material = "grain"
region = { min = [-0.05, -0.05, 0.0], max = [0.05, 0.05, 0.1] }
radius = { distribution = "normal", mean = 0.001, std = 1e-5, min = 0.002, max = 0.005 }
count = 10)");
    const auto msg = error_of(text, 0, "particles[0].radius.min");
    EXPECT_NE(msg.find("at least 1%"), std::string::npos) << msg;
}

TEST(ScenarioErrors, GenerationBeyondTheLimitsIsRefused) {
    const std::string lattice = with_particles(R"(kind = "lattice"
material = "grain"
region = { min = [-0.05, -0.05, 0.0], max = [0.05, 0.05, 0.1] }
radius = 0.001)");
    // about 1.2e5 sites: fine by default, refused under a limit of 1000
    EXPECT_GT(parse_scenario(lattice, "case.toml").particles.size(), 100000u);
    try {
        parse_scenario(lattice, "case.toml", {}, io::GenerationLimits{1000, 100000});
        FAIL() << "a lattice beyond the particle limit was accepted";
    } catch (const ScenarioError& e) {
        EXPECT_EQ(e.key(), "particles[0].region");
        EXPECT_NE(std::string(e.what()).find("limit of 1000"), std::string::npos) << e.what();
    }
    // two entries that each fit but together do not
    const std::string both = lattice + R"(
[[particles]]
kind = "list"
material = "grain"
positions = [[0.2, 0.2, 0.2], [0.3, 0.3, 0.3]]
radius = 0.001
)";
    const auto n = parse_scenario(lattice, "case.toml").particles.size();
    EXPECT_THROW(parse_scenario(both, "case.toml", {}, io::GenerationLimits{n + 1, 100000}), ScenarioError);
}

TEST(ScenarioErrors, DevicesAreNotReadAsParticleOrMeshFiles) {
    const std::string csv = with_particles(R"(kind = "csv"
material = "grain"
file = "/dev/zero")");
    EXPECT_NE(error_of(csv, 0, "particles[0].file").find("not a regular file"), std::string::npos);
    const std::string stl = kBase + R"(
[[walls]]
name = "tool"
type = "stl"
file = "/dev/zero"
material = "grain"
)";
    EXPECT_NE(error_of(stl, 0, "walls[1].file").find("not a regular file"), std::string::npos);
}

// A scenario file that is a pipe or a device is refused before it is opened (opening a FIFO
// with no writer blocks; /dev/zero would be read for ever), and one above the size cap is
// refused naming the cap.
TEST(ScenarioErrors, ScenarioFileMustBeARegularFileOfBoundedSize) {
    const auto dir = std::filesystem::temp_directory_path() / "demmat_scenario_special";
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    const auto fifo = (dir / "fifo.toml").string();
    ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
    for (const std::string& path : {fifo, std::string("/dev/zero"), dir.string()}) {
        try {
            io::load_scenario(path);
            ADD_FAILURE() << path << " was read as a scenario";
        } catch (const ScenarioError& e) {
            EXPECT_EQ(e.file(), path);
            EXPECT_NE(std::string(e.what()).find("not a regular file"), std::string::npos) << e.what();
        }
    }
    // one byte above the cap (sparse: no disk used) is refused, the cap itself is read
    const auto big = (dir / "big.toml").string();
    std::ofstream(big) << kBase;
    std::filesystem::resize_file(big, io::kMaxScenarioBytes + 1);
    try {
        io::load_scenario(big);
        ADD_FAILURE() << "a scenario above the size cap was read";
    } catch (const ScenarioError& e) {
        EXPECT_NE(std::string(e.what()).find("64 MiB"), std::string::npos) << e.what();
    }
    // the reusable reader: the cap is inclusive, and a file at the cap reads whole
    const auto small = (dir / "small.txt").string();
    std::ofstream(small) << "0123456789";
    EXPECT_EQ(io::read_regular_file(small, 10), "0123456789");
    EXPECT_THROW(io::read_regular_file(small, 9), io::InputFileError);
    EXPECT_THROW(io::read_regular_file((dir / "missing.txt").string(), 10), io::InputFileError);
    std::filesystem::remove_all(dir);
}

// kBase with `extra` appended, for the reference checks below.
static std::string with(const std::string& extra) { return kBase + extra; }

// Every name or id a scenario refers to must exist, so that `check` refuses the file and `run`
// stops before it writes anything; each error names the key and suggests a close match.
TEST(ScenarioErrors, TrackedParticlesMustExist) {
    const auto text = with("\n[output]\ntrack = [1, 99999]\n");
    const auto msg = error_of(text, line_of(text, "track ="), "output.track");
    EXPECT_NE(msg.find("99999"), std::string::npos) << msg;
    EXPECT_NE(msg.find("0 to 1"), std::string::npos) << msg;  // the ids there are
    // ids from a CSV and ids the world assigns after them count as existing
    const auto ok = with("\n[output]\ntrack = [0, 1]\n");
    EXPECT_EQ(parse_scenario(ok, "case.toml").output.track.size(), 2u);
    // an id given twice, or one that is not an integer, is refused too
    EXPECT_NE(error_of(with("\n[output]\ntrack = [1, 1]\n"), 0, "output.track").find("twice"), std::string::npos);
    EXPECT_NE(error_of(with("\n[output]\ntrack = [0.5]\n"), 0, "output.track").find("integer"), std::string::npos);
}

TEST(ScenarioErrors, TrackedIdsFollowTheIdsGivenInFiles) {
    const auto dir = std::filesystem::temp_directory_path() / "demmat_scenario_ids";
    std::filesystem::create_directories(dir);
    std::ofstream(dir / "bed.csv") << "x,y,z,radius,id\n0.1,0,0.01,0.005,7\n0.2,0,0.01,0.005,3\n";
    const std::string text = kBase + R"(
[[particles]]
kind = "csv"
material = "grain"
file = "bed.csv"
[output]
track = [7, 3, 8]
)";
    const auto name = (dir / "case.toml").string();
    // the list's particles get 0 and 1; the file's 7 and 3; nothing has 8
    EXPECT_NO_THROW(parse_scenario(replace(text, ", 8]", "]"), name));
    try {
        parse_scenario(text, name);
        ADD_FAILURE() << "a tracked id that no particle has was accepted";
    } catch (const ScenarioError& e) {
        EXPECT_EQ(e.key(), "output.track");
        EXPECT_NE(std::string(e.what()).find("id 8"), std::string::npos) << e.what();
    }
    std::filesystem::remove_all(dir);
}

// The whitespace-separated exchange format (`Radius X Y Z`, capitalised, blanks and tabs) is read
// like the CSV (it needed a converter: its blanks were dropped, "1 2" read as 12); list
// particles take ids of their own (they were always the next free ones).
TEST(Scenario, ParticleFilesSeparatedByBlanksAndListIds) {
    const auto dir = std::filesystem::temp_directory_path() / "demmat_scenario_blanks";
    std::filesystem::create_directories(dir);
    std::ofstream(dir / "bed.txt") << "# exported bed\nRadius   X\tY Z id\n0.005 0.1 0 0.01   7\n0.004\t0.2 0 0.01 3\n";
    const std::string text = kBase + R"(
[[particles]]
kind = "csv"
material = "grain"
file = "bed.txt"
)";
    const auto s = parse_scenario(replace(text, "radius = 0.005\n", "radius = 0.005\nids = [20, 10]\n"),
                                  (dir / "case.toml").string());
    ASSERT_EQ(s.particles.size(), 4u);
    EXPECT_EQ(s.particles[0].id, 20);
    EXPECT_EQ(s.particles[1].id, 10);
    EXPECT_EQ(s.particles[2].id, 7);
    EXPECT_EQ(s.particles[2].radius, 0.005);
    EXPECT_EQ(s.particles[3].position.x, 0.2);
    EXPECT_EQ(s.particles[3].radius, 0.004);
    // a list's ids clash with a file's like any repeated id, and must be one per position
    const auto clash = replace(text, "radius = 0.005\n", "radius = 0.005\nids = [7, 1]\n");
    EXPECT_THROW(parse_scenario(clash, (dir / "case.toml").string()), ScenarioError);
    const auto short_ids = replace(kBase, "radius = 0.005\n", "radius = 0.005\nids = [4]\n");
    EXPECT_NE(error_of(short_ids, 0, "particles[0].ids").find("1 entries for 2 positions"), std::string::npos);
    std::filesystem::remove_all(dir);
}

TEST(ScenarioErrors, WallReferencesMustExistWithDidYouMean) {
    struct Case { std::string extra, key; };
    for (const auto& c : {Case{"\n[[stages]]\nduration = 0.1\nplace_on_bed = { walls = [\"flor\"] }\n",
                               "stages[0].place_on_bed.walls"},
                          Case{"\n[output]\ngroups = { both = [\"floor\", \"flor\"] }\n", "output.groups.both"},
                          Case{"\n[[stages]]\nduration = 0.1\nwalls = { flor = { velocity = [0.0, 0.0, 1.0] } }\n",
                               "stages[0].walls.flor"}}) {
        const auto msg = error_of(with(c.extra), 0, c.key);
        EXPECT_NE(msg.find("no wall named 'flor'"), std::string::npos) << msg;
        EXPECT_NE(msg.find("did you mean 'floor'"), std::string::npos) << msg;
    }
    // a group that would count a wall twice, that is empty, or whose columns would clash with a
    // wall's, is refused
    EXPECT_NE(error_of(with("\n[output]\ngroups = { g = [\"floor\", \"floor\"] }\n"), 0, "output.groups.g")
                  .find("twice"), std::string::npos);
    EXPECT_NE(error_of(with("\n[output]\ngroups = { g = [] }\n"), 0, "output.groups.g").find("at least one"),
              std::string::npos);
    EXPECT_NE(error_of(with("\n[output]\ngroups = { floor = [\"floor\"] }\n"), 0, "output.groups.floor")
                  .find("wall"), std::string::npos);
}

// Names that head series.csv's columns or fill its stage column: a comma, a double quote or a
// newline changed a row's field count (they were accepted), so each is refused where it is
// given; two stages of one name are refused too (`--set stages.NAME` changed the last one).
TEST(ScenarioErrors, NamesThatWouldBreakTheSeriesAreRefused) {
    struct Case { std::string from, to, key, expected; };
    for (const auto& c : {Case{"name = \"floor\"", "name = \"floor,1\"", "walls[0].name", "a comma"},
                          Case{"name = \"floor\"", "name = 'fl\"oor'", "walls[0].name", "a double quote"},
                          Case{"name = \"floor\"", "name = \"\"", "walls[0].name", "empty"}}) {
        const auto msg = error_of(replace(kBase, c.from, c.to), 0, c.key);
        EXPECT_NE(msg.find(c.expected), std::string::npos) << msg;
    }
    const auto stage = error_of(with("\n[[stages]]\nname = \"settle\\nnow\"\nduration = 0.1\n"), 0, "stages[0].name");
    EXPECT_NE(stage.find("a control character"), std::string::npos) << stage;
    EXPECT_NE(stage.find("settle\\x0anow"), std::string::npos) << stage;
    const auto group = error_of(with("\n[output]\ngroups = { \"a,b\" = [\"floor\"] }\n"), 0, "output.groups.a,b");
    EXPECT_NE(group.find("a comma"), std::string::npos) << group;
    const auto twice =
        error_of(with("\n[[stages]]\nname = \"go\"\nduration = 0.1\n[[stages]]\nname = \"go\"\nduration = 0.1\n"),
                 0, "stages[1].name");
    EXPECT_NE(twice.find("two stages are named 'go'"), std::string::npos) << twice;
    // spaces and other text are kept
    EXPECT_NO_THROW(parse_scenario(with("\n[[stages]]\nname = \"settle (bed) \u00e9\"\nduration = 0.1\n"), "case.toml"));
}

// A misspelt required table got "simulation: is required" alone; now the spelling given is
// named, at its line, with the table meant.
TEST(ScenarioErrors, MisspeltRequiredTableIsNamed) {
    const auto text = replace(kBase, "[simulation]", "[simulaton]");
    const auto msg = error_of(text, line_of(text, "[simulaton]"), "simulation");
    EXPECT_NE(msg.find("the file has 'simulaton': did you mean 'simulation'?"), std::string::npos) << msg;
    // a missing key whose neighbour is no misspelling of it keeps the plain message
    const auto plain = error_of(replace(kBase, "E = 1e7\n", ""), 0, "materials.grain.E");
    EXPECT_EQ(plain.find("did you mean"), std::string::npos) << plain;
}

// A skin beyond 10 x the largest radius (1e300 was accepted, and would list every pair: one cell
// for the whole bed) is refused at its line; simulation.ranks must be three whole numbers (their
// product is checked against the rank count under mpirun: tests/cli/test_mpi_grid.sh).
TEST(ScenarioErrors, SkinAndRankGridBounds) {
    for (const char* skin : {"1e300", "0.051"}) {
        const auto text = replace(kBase, "dt = 1e-5", std::string("dt = 1e-5\nskin = ") + skin);
        const auto msg = error_of(text, line_of(text, "skin = "), "simulation.skin");
        EXPECT_NE(msg.find("more than 10 x the largest radius (0.005 m)"), std::string::npos) << msg;
    }
    EXPECT_NO_THROW(parse_scenario(replace(kBase, "dt = 1e-5", "dt = 1e-5\nskin = 0.05"), "case.toml"));
    for (const char* ranks : {"[2, 2]", "[2, 0, 1]", "[1.5, 2, 1]"})
        error_of(replace(kBase, "dt = 1e-5", std::string("dt = 1e-5\nranks = ") + ranks), 0, "simulation.ranks");
    const auto s = parse_scenario(replace(kBase, "dt = 1e-5", "dt = 1e-5\nranks = [2, 1, 3]"), "case.toml");
    EXPECT_EQ(s.world.rank_grid, (std::array<int, 3>{2, 1, 3})) << "one process: kept, not checked";
}

// Every mixed value has its pair override: a grain-wall mu and gamma_t of their own (only e, mu_r
// and surface_energy had one), the others mixed; gamma_n with e in one pair table is refused.
TEST(Scenario, PairValuesOverrideTheMixingRule) {
    const std::string steel = "\n[materials.steel]\nE = 2e11\nnu = 0.3\ngamma_n = 40.0\nmu = 0.8\ndensity = 7800.0\n";
    const auto text = kBase + steel + "\n[materials.grain.pairs.steel]\nmu = 0.3\ngamma_t = 9.0\n";
    auto world = io::build_world(parse_scenario(text, "case.toml"));
    const auto& t = world->materials();
    const int grain = t.find("grain"), metal = t.find("steel");
    EXPECT_EQ(t.pair(grain, metal).friction, 0.3);
    EXPECT_EQ(t.pair(metal, grain).gamma_t, 9.0);
    EXPECT_EQ(t.pair(grain, metal).gamma_n, std::sqrt(10.0 * 40.0)) << "not given: mixed";
    EXPECT_EQ(t.pair(grain, grain).friction, 0.5);
    const auto both = kBase + steel + "\n[materials.grain.pairs.steel]\ngamma_n = 5.0\ne = 0.5\n";
    EXPECT_NE(error_of(both, 0, "materials.grain.pairs.steel.gamma_n").find("either e or gamma_n"), std::string::npos);
}

// The other codes' conventions as scenario keys: read into the law, and c_t = c_n refused where
// the normal dashpot is not a gamma_n (e given, or Tsuji's).
TEST(Scenario, OtherCodesConventionsAsKeys) {
    const auto keys = with("\n[contact]\ntangential_damping = \"normal\"\nshear_mixing = \"arithmetic\"\n");
    const auto s = parse_scenario(keys, "case.toml");
    EXPECT_TRUE(s.world.law.tangential_damping_from_normal);
    EXPECT_TRUE(s.world.law.shear_modulus_arithmetic);
    EXPECT_EQ(io::build_world(s)->materials().pair(0, 0).gamma_t, 10.0) << "gamma_n of the grain";
    const auto with_e = replace(replace(keys, "gamma_n = 10.0\n", "e = 0.5\n"), "mu = 0.5\n", "mu = 0.5\n");
    EXPECT_NE(error_of(with_e, 0, "contact.tangential_damping").find("give gamma_n, not e"), std::string::npos);
    error_of(with("\n[contact]\ntangential_damping = \"normal\"\ndamping = \"tsuji\"\n"), 0, "contact.tangential_damping");
    error_of(with("\n[contact]\nshear_mixing = \"mean\"\n"), 0, "contact.shear_mixing");
}

TEST(ScenarioErrors, WallMaterialMustExistWithDidYouMean) {
    const auto text = replace(kBase, "normal = [0.0, 0.0, 1.0]\nmaterial = \"grain\"", "normal = [0.0, 0.0, 1.0]\nmaterial = \"grian\"");
    const auto msg = error_of(text, line_of(text, "\"grian\""), "walls[0].material");
    EXPECT_NE(msg.find("did you mean 'grain'"), std::string::npos) << msg;
}

// Input echoed in an error is cut: a 50 MB CSV field or TOML string would otherwise be printed
// whole. The cut keeps the start and says how long the whole was.
TEST(ScenarioErrors, HugeInputIsNotEchoedWhole) {
    const std::string huge(5'000'000, 'q');
    const auto dir = std::filesystem::temp_directory_path() / "demmat_scenario_huge";
    std::filesystem::create_directories(dir);
    std::ofstream(dir / "big.csv") << "x,y,z,radius\n0,0,0.01," << huge << "\n";
    const std::string csv = with_particles("kind = \"csv\"\nmaterial = \"grain\"\nfile = \"big.csv\"");
    const auto name = (dir / "case.toml").string();
    std::vector<std::string> messages;
    try {
        parse_scenario(csv, name);
    } catch (const ScenarioError& e) {
        messages.push_back(e.what());
        EXPECT_NE(messages.back().find("big.csv:2"), std::string::npos) << messages.back().substr(0, 300);
    }
    std::filesystem::remove_all(dir);
    // a huge string value, a huge unknown key, a huge material name, a huge choice
    for (const auto& [text, key] : std::vector<std::pair<std::string, std::string>>{
             {replace(kBase, "E = 1e7", "E = \"" + huge + "\""), "materials.grain.E"},
             {replace(kBase, "mu = 0.5", huge + " = 0.5"), "materials.grain." + huge},
             {replace(kBase, "material = \"grain\"\npositions", "material = \"" + huge + "\"\npositions"),
              "particles[0].material"},
             {replace(kBase, "integrator = \"verlet\"", "integrator = \"" + huge + "\""), "simulation.integrator"}}) {
        messages.push_back(error_of(text, 0, key));
    }
    // the cut falls on a whole UTF-8 character; control characters are shown, not sent
    EXPECT_EQ(io::clipped("\xc3\xa9\xc3\xa9\xc3\xa9", 3), "\xc3\xa9... (6 bytes)");
    EXPECT_EQ(io::clipped("a\x1b[2Jb"), "a\\x1b[2Jb");
    EXPECT_EQ(io::clipped("short"), "short");
    ASSERT_EQ(messages.size(), 5u);
    for (const auto& m : messages) {
        EXPECT_LT(m.size(), 600u) << m.substr(0, 600);
        EXPECT_NE(m.find("qqq... (5000"), std::string::npos) << m.substr(0, 600);  // the whole's length
    }
}

// Found by fuzz_scenario: a material without density, used by particles that give no mass, was
// refused by World::add_particle with a bare std::invalid_argument; build_world now reports it
// as an error of the scenario file, naming the material.
TEST(ScenarioErrors, MaterialWithoutDensityForParticlesWithoutMass) {
    const auto s = parse_scenario(replace(kBase, "density = 2500.0\n", ""), "case.toml");
    try {
        (void)demmat::io::build_world(s);
        FAIL() << "a particle without mass or density was accepted";
    } catch (const ScenarioError& e) {
        EXPECT_NE(std::string(e.what()).find("case.toml"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("grain"), std::string::npos) << e.what();
    }
}

// A rectangle's half-edges u and v must be perpendicular (docs/scenario.md); a parallelogram
// given as a rectangle was accepted and built. Refused at v, saying what to use instead.
TEST(ScenarioErrors, RectangleEdgesMustBePerpendicular) {
    const std::string rectangle = R"(
[[walls]]
name = "lid"
type = "rectangle"
center = [0.0, 0.0, 0.1]
u = [0.05, 0.0, 0.0]
v = [0.02, 0.05, 0.0]
material = "grain"
)";
    const std::string text = kBase + rectangle;
    const auto message = error_of(text, line_of(text, "v = [0.02"), "walls[1].v");
    EXPECT_NE(message.find("perpendicular"), std::string::npos) << message;
    EXPECT_NE(message.find("polygon"), std::string::npos) << message;
    EXPECT_NO_THROW(parse_scenario(replace(text, "v = [0.02, 0.05, 0.0]", "v = [0.0, 0.05, 0.0]"), "case.toml"));
}

// Walls with one `body` are one mesh wall named by it (the keel's flanks), referred to by that
// name; its members must agree on material and motion, and its name must be its own.
TEST(Scenario, BodyJoinsWallsIntoOneMeshWall) {
    const std::string flanks = R"(
[[walls]]
name = "keel_left"
body = "keel"
type = "rectangle"
center = [-0.02, 0.0, 0.13464]
u = [-0.02, 0.0, 0.03464]
v = [0.0, 0.01, 0.0]
material = "grain"

[[walls]]
name = "keel_right"
body = "keel"
type = "rectangle"
center = [0.02, 0.0, 0.13464]
u = [0.02, 0.0, 0.03464]
v = [0.0, 0.01, 0.0]
material = "grain"

[[stages]]
name = "press"
duration = 0.01
walls = { keel = { velocity = [0.0, 0.0, -0.1] } }
)";
    const std::string text = replace(kBase, "duration = 0.01\n", "") + flanks;
    const auto s = parse_scenario(text, "case.toml");
    ASSERT_EQ(s.walls.size(), 2u);  // the floor and the keel
    EXPECT_EQ(s.walls[1].name, "keel");
    ASSERT_EQ(s.walls[1].shape, demmat::WallShape::mesh);
    EXPECT_EQ(s.walls[1].mesh->face_count(), 2u);
    EXPECT_EQ(s.walls[1].mesh->vertex_count(), 6u);  // the tip's two vertices welded
    EXPECT_NO_THROW((void)demmat::io::build_world(s));

    EXPECT_NE(error_of(replace(text, "walls = { keel = ", "walls = { keel_left = "), 0, "stages[0].walls.keel_left")
                  .find("no wall named 'keel_left'"),
              std::string::npos);
    const std::string other_material =
        replace(replace(text, "[materials.grain]", "[materials.steel]\nE = 2e11\n\n[materials.grain]"),
                "body = \"keel\"\ntype = \"rectangle\"\ncenter = [0.02", "body = \"keel\"\ntype = \"rectangle\"\nmaterial = \"steel\"\ncenter = [0.02");
    EXPECT_NE(error_of(replace(other_material, "v = [0.0, 0.01, 0.0]\nmaterial = \"grain\"\n\n[[stages]]",
                               "v = [0.0, 0.01, 0.0]\n\n[[stages]]"),
                       0, "walls[2].material")
                  .find("one material"),
              std::string::npos);
    const std::string moving = replace(text, "v = [0.0, 0.01, 0.0]\nmaterial = \"grain\"\n\n[[stages]]",
                                       "v = [0.0, 0.01, 0.0]\nmaterial = \"grain\"\nmotion = { velocity = [0.0, 0.0, -1.0] }\n\n[[stages]]");
    EXPECT_NE(error_of(moving, 0, "walls[2].motion").find("one motion"), std::string::npos);
    error_of(replace(text, "name = \"keel_left\"\nbody = \"keel\"", "name = \"keel_left\"\nbody = \"floor\""), 0,
             "walls[1].body");
    error_of(replace(kBase, "type = \"plane\"", "body = \"b\"\ntype = \"plane\""), 0, "walls[0].body");
}

// An STL file is one wall under its entry's name, its triangles welded into one mesh.
TEST(Scenario, StlIsOneWallByItsName) {
    const auto dir = std::filesystem::temp_directory_path() / "demmat_scenario_stl_wall";
    std::filesystem::create_directories(dir);
    std::ofstream(dir / "lid.stl") << "solid lid\n"
                                      " facet normal 0 0 1\n  outer loop\n   vertex -1 -1 0\n   vertex 1 -1 0\n"
                                      "   vertex 1 1 0\n  endloop\n endfacet\n"
                                      " facet normal 0 0 1\n  outer loop\n   vertex -1 -1 0\n   vertex 1 1 0\n"
                                      "   vertex -1 1 0\n  endloop\n endfacet\n"
                                      "endsolid lid\n";
    const std::string text = replace(kBase, "duration = 0.01\n", "") + R"(
[[walls]]
name = "lid"
type = "stl"
file = "lid.stl"
offset = [0.0, 0.0, 0.1]
material = "grain"

[[stages]]
duration = 0.01
walls = { lid = { velocity = [0.0, 0.0, -0.1] } }
)";
    const auto s = parse_scenario(text, (dir / "case.toml").string());
    ASSERT_EQ(s.walls.size(), 2u);
    EXPECT_EQ(s.walls[1].name, "lid");
    ASSERT_EQ(s.walls[1].shape, demmat::WallShape::mesh);
    EXPECT_EQ(s.walls[1].mesh->face_count(), 2u);
    EXPECT_EQ(s.walls[1].mesh->vertex_count(), 4u);
}
