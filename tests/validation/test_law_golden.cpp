// The golden table of the contact laws (tests/fixtures/law_golden.csv; docs/validation.md "Golden
// table of the laws"): every compiled law type, and each numeric choice of the law, run on one
// small probe for a fixed number of steps, and what the probe holds at the end compared with
// the stored values, on every backend: the scalar force loop and the vectorised pair kernel
// (where it covers the law), each on one and on two threads.
//
// The probe (probe_world below): a plane floor z = 0 and three groups of two spheres, of two
// sphere materials and a third for the floor, under gravity, each group set moving so that one
// part of the law acts:
//  - A rests on the floor, rolling slowly, and B presses on it obliquely: the springs of A-B
//    and A-floor load and stay stuck (below the Coulomb limit); the rolling springs load;
//  - C skids along the floor against its spin and D strikes it obliquely: both contacts slide at
//    the Coulomb limit (Hertz's from the first step; Hooke's stiffer contact on the floor sticks
//    first), where the sliding rules differ;
//  - E and F, in the air, start overlapped and fly apart: the contact unloads, the dashpot pulls
//    (the clipped normal force differs there), and a JKR contact stretches into its neck
//    beyond touching.
// On two threads, 1024 bystander spheres, far from the probe and from one another, make the run
// large enough to go parallel (core/parallel.hpp: kParallelMinimum), the probe's spheres split
// between the two threads' halves, so that every pair's force on its second sphere goes through
// the threads' reduction. The bystanders touch nothing and are not compared (one thread runs
// without them: the same bits, which the comparison between backends shows).
//
// The table holds, per law: each probe sphere's force, torque, displacement from its start and
// angular velocity after the last step, the floor's force and torque, and each contact's history
// record (delta_t, the rolling spring, the JKR state: the law's history_width vectors), one row a
// quantity, x y z with 17 significant digits, and its relative tolerance.
//
// Regenerating it (only when a law's result changes on purpose; say why in the commit):
//   DEMMAT_GOLDEN_WRITE=tests/fixtures/law_golden.csv build/tests/validation/demmat_golden_tests \
//       --gtest_filter=LawGolden.WriteTable
// writes the table of golden_laws() with the scalar loop on one thread (relative paths are
// taken from the working directory). ctest runs it with OMP_WAIT_POLICY=passive
// (tests/CMakeLists.txt): run by hand on a loaded machine, set it too.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <typeinfo>
#include <vector>

#include "demmat/model/law_choice.hpp"
#include "demmat/sim/world.hpp"

#ifndef DEMMAT_SOURCE_DIR
#error "DEMMAT_SOURCE_DIR must name the source tree (the table is tests/fixtures/law_golden.csv in it)"
#endif

using namespace demmat;

namespace {

constexpr int kSteps = 200;
constexpr double kDt = 2e-6;  // s: 1/500 of the stiffest contact's period (Hooke, A or C on the floor)

// Relative tolerance of each stored vector: |got - stored| <= tol |stored| in the max norm, so a
// vector stored as exactly zero must come out exactly zero (a torque is measured against the
// larger of its own size and F R, the largest sphere force of the law's run times the largest
// radius: without a tangential law the force lies along the normal and n x F is round-off of
// F R alone, some 1e-21 N m, which no other machine need repeat).
// Why 1e-12 and not bitwise: the engine is built with -ffp-contract=off (no fused multiply-add),
// so on one machine every backend gives the same bits (EveryBackendMatchesTheTable asserts it),
// and +, -, *, / and sqrt are correctly rounded on every IEEE 754 machine; but libm's pow, cbrt,
// exp, log and atan2 are not required to be, and the laws use them (the calibrated viscous
// damping's pow per contact, JKR's cbrt, the calibration of e into damping at set-up), so
// another compiler, C library or CPU may differ in a last bit there. Over the 200 steps of this
// short probe, with no contact near a change of branch at its end, such a difference stays far
// below 1e-12: a last-bit change in every contact's E* moves no value by more than 4e-15
// (ALastBitChangeStaysWithinTheTolerance asserts under 1e-13), while a change in a law's
// arithmetic moves many by more (a relative change of 1e-11 in Hertz's 4/3 fails every law that
// uses it).
constexpr double kTolerance = 1e-12;

// ---- the laws, named by their scenario keys ([contact], and the materials' e) ----

// Each key of the law's name in the order the name lists them; the name gives only what is not
// the default, but always the normal law ("normal=hertz" is the paper's law).
struct Law {
    LawChoice choice;
    bool restitution_given = false;  // the materials give e (materials=e; tsuji reads e)
};

std::string name_of(const Law& law) {
    const LawChoice& c = law.choice;
    const LawChoice d;
    std::string s = "normal=" + to_string(c.normal);
    const auto add = [&](const std::string& key, const std::string& value) { s += ";" + key + "=" + value; };
    if (c.damping != d.damping) add("damping", to_string(c.damping));
    if (law.restitution_given && c.damping != DampingRule::tsuji) add("materials", "e");
    if (c.calibration_speed != d.calibration_speed) {
        char number[32];
        std::snprintf(number, sizeof number, "%.17g", c.calibration_speed);
        add("impact_speed", number);
    }
    if (c.tangential != d.tangential) add("tangential", to_string(c.tangential));
    if (c.sliding != d.sliding) add("sliding", to_string(c.sliding));
    if (c.tangential_stiffness != d.tangential_stiffness) add("tangential_stiffness", to_string(c.tangential_stiffness));
    if (c.tangential_stiffness == TangentialStiffness::constant) {
        char number[32];
        std::snprintf(number, sizeof number, "%.17g", c.tangential_stiffness_value);
        add("k_t", number);
    }
    if (c.normal_force != d.normal_force) add("normal_force", to_string(c.normal_force));
    if (c.lever_arm != d.lever_arm) add("lever_arm", to_string(c.lever_arm));
    if (c.rolling != d.rolling) add("rolling", to_string(c.rolling));
    if (c.cohesion != d.cohesion) add("cohesion", to_string(c.cohesion));
    if (c.tangential_damping_from_normal) add("tangential_damping", "normal");
    if (c.shear_modulus_arithmetic) add("shear_mixing", "arithmetic");
    return s;
}

// The law a name gives (the scenario's parsers for the values); throws on an unknown key.
Law parse_law(const std::string& name) {
    Law law;
    LawChoice& c = law.choice;
    std::stringstream in(name);
    std::string item;
    while (std::getline(in, item, ';')) {
        const auto eq = item.find('=');
        if (eq == std::string::npos) throw std::invalid_argument("'" + item + "' is not key=value");
        const std::string key = item.substr(0, eq), value = item.substr(eq + 1);
        if (key == "normal") c.normal = parse_normal_model(value);
        else if (key == "damping") c.damping = parse_damping_rule(value);
        else if (key == "materials" && value == "e") law.restitution_given = true;
        else if (key == "impact_speed") c.calibration_speed = std::stod(value);
        else if (key == "tangential") c.tangential = parse_tangential_model(value);
        else if (key == "sliding") c.sliding = parse_sliding_rule(value);
        else if (key == "tangential_stiffness") c.tangential_stiffness = parse_tangential_stiffness(value);
        else if (key == "k_t") c.tangential_stiffness_value = std::stod(value);
        else if (key == "normal_force") c.normal_force = parse_normal_force_rule(value);
        else if (key == "lever_arm") c.lever_arm = parse_lever_arm_rule(value);
        else if (key == "rolling") c.rolling = parse_rolling_model(value);
        else if (key == "cohesion") c.cohesion = parse_cohesion_model(value);
        else if (key == "tangential_damping" && value == "normal") c.tangential_damping_from_normal = true;
        else if (key == "shear_mixing" && value == "arithmetic") c.shear_modulus_arithmetic = true;
        else throw std::invalid_argument("unknown law key '" + item + "'");
    }
    if (c.damping == DampingRule::tsuji) law.restitution_given = true;  // as the scenario requires
    c.restitution_input = law.restitution_given;
    return law;
}

// The laws of the table: the 56 law types (law_choice.hpp), each once but Hooke's with Tsuji's
// damping type, which two routes reach with other numbers (damping=tsuji, and materials=e with
// the viscous dashpot scaled from e); then each numeric choice at least once, some also on
// another law than the paper's, and several at once on one.
std::vector<Law> golden_laws() {
    std::vector<Law> laws;
    const auto law_with = [](NormalModel normal, DampingRule damping, bool e) {
        Law l;
        l.choice.normal = normal;
        l.choice.damping = damping;
        l.restitution_given = e || damping == DampingRule::tsuji;
        l.choice.restitution_input = l.restitution_given;
        return l;
    };
    // the tangential and rolling choices: none, and each spring with each rolling model
    const auto add_tangential_variants = [&](Law base) {
        base.choice.tangential = TangentialModel::none;
        laws.push_back(base);
        base.choice.tangential = TangentialModel::kohring_mindlin;
        for (SlidingRule sliding : {SlidingRule::slip_velocity, SlidingRule::spring_direction})
            for (RollingModel rolling : {RollingModel::none, RollingModel::constant, RollingModel::epsd}) {
                base.choice.sliding = sliding;
                base.choice.rolling = rolling;
                laws.push_back(base);
            }
    };
    // normal and damping: Hertz with gamma_n, Tsuji's damping, gamma_n calibrated from e; Hooke
    // with gamma_n, Tsuji's damping, and gamma_n scaled from e (Tsuji's type, other numbers)
    add_tangential_variants(law_with(NormalModel::hertz, DampingRule::viscous, false));
    add_tangential_variants(law_with(NormalModel::hertz, DampingRule::tsuji, true));
    add_tangential_variants(law_with(NormalModel::hertz, DampingRule::viscous, true));
    add_tangential_variants(law_with(NormalModel::hooke, DampingRule::viscous, false));
    add_tangential_variants(law_with(NormalModel::hooke, DampingRule::tsuji, true));
    add_tangential_variants(law_with(NormalModel::hooke, DampingRule::viscous, true));
    // Walton and Braun's plastic law, with the materials' gamma_n
    add_tangential_variants(law_with(NormalModel::walton_braun, DampingRule::viscous, false));
    for (CohesionModel cohesion : {CohesionModel::dmt, CohesionModel::jkr}) {
        Law l = law_with(NormalModel::hertz, DampingRule::viscous, false);
        l.choice.cohesion = cohesion;
        add_tangential_variants(l);
    }
    // the numeric choices
    const auto paper = [] { return Law{}; };
    Law l = paper();
    l.choice.tangential_stiffness = TangentialStiffness::mindlin;
    laws.push_back(l);
    l.choice.rolling = RollingModel::epsd;  // beside the rolling spring
    laws.push_back(l);
    l = paper();
    l.choice.tangential_stiffness = TangentialStiffness::constant;
    l.choice.tangential_stiffness_value = 1000.0;
    laws.push_back(l);
    l.choice.normal = NormalModel::hooke;
    laws.push_back(l);
    l = paper();
    l.choice.normal_force = NormalForceRule::clipped;
    laws.push_back(l);
    l.choice.normal = NormalModel::hooke;
    laws.push_back(l);
    l = paper();
    l.choice.lever_arm = LeverArmRule::radius;
    laws.push_back(l);
    l.choice.rolling = RollingModel::constant;
    laws.push_back(l);
    l = paper();
    l.choice.tangential_damping_from_normal = true;
    laws.push_back(l);
    l = paper();
    l.choice.shear_modulus_arithmetic = true;
    laws.push_back(l);
    l = law_with(NormalModel::hertz, DampingRule::viscous, true);
    l.choice.calibration_speed = 0.5;
    laws.push_back(l);
    // several at once, on a cohesive law with rolling
    l = paper();
    l.choice.cohesion = CohesionModel::jkr;
    l.choice.rolling = RollingModel::epsd;
    l.choice.sliding = SlidingRule::spring_direction;
    l.choice.tangential_stiffness = TangentialStiffness::mindlin;
    l.choice.lever_arm = LeverArmRule::radius;
    l.choice.tangential_damping_from_normal = true;
    l.choice.shear_modulus_arithmetic = true;
    laws.push_back(l);
    return laws;
}

// The compiled law type a choice runs (with_law's ContactLaw), as a name to count them by.
std::string law_type(const LawChoice& c) {
    return with_law(c, [](auto law) { return std::string(typeid(decltype(law)).name()); });
}

// ---- the probe ----

struct Backend {
    const char* name;
    bool vectorised;
    int threads;
};
constexpr Backend kBackends[] = {
    {"scalar loop, 1 thread", false, 1},
    {"vectorised kernel, 1 thread", true, 1},
    {"scalar loop, 2 threads", false, 2},
    {"vectorised kernel, 2 threads", true, 2},
};

// Two sphere materials and the floor's, all with rolling friction and surface energy (read only
// by the laws that have them); with gamma_n, or with e in its place. One e for all: the
// calibration of Hertz's gamma_n from e (materials=e) solves an impact some fifty times for
// each value of e among the pairs, about a tenth of a second for each.
struct Materials {
    int grain, steel, floor;
};

// nudged: the grain's E one ulp up, a change in the last bit of every contact's E* (what another
// libm's last bit would do to a force)
Materials add_materials(World& w, bool restitution_given, bool nudged = false) {
    const auto def = [&](const char* name, double youngs, double poisson, double shear, double gamma_n, double e,
                         double gamma_t, double mu, double density, double mu_r, double eta_r, double surface) {
        MaterialDef m;
        m.name = name;
        m.youngs_modulus = youngs;
        m.poisson_ratio = poisson;
        m.shear_modulus = shear;
        if (restitution_given) m.restitution = e;
        else m.gamma_n = gamma_n;
        m.gamma_t = gamma_t;
        m.friction = mu;
        m.density = density;
        m.rolling_friction = mu_r;
        m.rolling_damping = eta_r;
        m.surface_energy = surface;
        // Walton and Braun's stiffnesses, read by that law only: k1 ~ 4/3 E* R of the grains
        m.law_values[law_value_offset<WaltonBraunNormal>] = 1e-2 * youngs;
        m.law_values[law_value_offset<WaltonBraunNormal> + 1] = 2.5e-2 * youngs;
        return w.add_material(m);
    };
    Materials m;
    m.grain = def("grain", nudged ? std::nextafter(1e7, 2e7) : 1e7, 0.3, 0.0, 200.0, 0.7, 100.0, 0.5, 2500.0, 0.1, 0.3, 0.05);
    m.steel = def("steel", 5e7, 0.25, 1.5e7, 100.0, 0.7, 50.0, 0.3, 7800.0, 0.05, 0.2, 0.02);
    m.floor = def("floor", 2e7, 0.35, 0.0, 150.0, 0.7, 80.0, 0.4, 0.0, 0.08, 0.25, 0.03);
    return m;
}

constexpr double kLargestRadius = 6e-3;  // m, D's

// The probe's spheres by id: A..F are ids 0..5.
constexpr const char* kSphere[] = {"A", "B", "C", "D", "E", "F"};
// Its contacts: pairs of spheres (ids), and spheres on the floor (partner -1).
struct ContactName {
    const char* name;
    int i, j;
};
constexpr ContactName kContacts[] = {
    {"A-B", 0, 1}, {"A-floor", 0, -1}, {"C-D", 2, 3}, {"C-floor", 2, -1}, {"E-F", 4, 5},
};

Vec3 unit(const Vec3& v) { return (1.0 / norm(v)) * v; }
// v without its component along the unit vector n
Vec3 across(const Vec3& n, const Vec3& v) { return v - dot(n, v) * n; }

std::vector<ParticleDef> probe_spheres(const Materials& m) {
    const auto sphere = [](int id, double r, int material, const Vec3& x, const Vec3& v, const Vec3& w) {
        ParticleDef p;
        p.id = id;
        p.radius = r;
        p.material = material;
        p.position = x;
        p.velocity = v;
        p.angular_velocity = w;
        return p;
    };
    std::vector<ParticleDef> s;
    // A on the floor (overlap 10 um), rolling slowly; B pressing on it at 0.3 rad from the
    // vertical (overlap 15 um), approaching at 2 cm/s and sliding slowly (3 mm/s) across it
    const Vec3 a{0, 0, 5e-3 - 1e-5}, nab = unit({std::sin(0.3), 0.1, std::cos(0.3)});
    const Vec3 va{0.002, -0.001, -0.01};
    s.push_back(sphere(0, 5e-3, m.grain, a, va, {0.5, 1.0, -0.3}));
    s.push_back(sphere(1, 4e-3, m.grain, a + (9e-3 - 1.5e-5) * nab, va - 0.02 * nab + across(nab, {0.0, 0.003, 0.0}),
                       {0.0, -2.0, 1.0}));
    // C skidding at 0.3 m/s against its spin (slip 0.4 m/s at the floor); D striking it
    // obliquely, approaching at 0.1 m/s and sliding across it at about 0.3 m/s
    const Vec3 c{0.05, 0, 5e-3 - 5e-6}, ncd = unit({-0.6, 0.2, 0.77});
    const Vec3 vc{0.3, 0.05, -0.02};
    s.push_back(sphere(2, 5e-3, m.grain, c, vc, {0.0, -20.0, 0.0}));
    s.push_back(sphere(3, 6e-3, m.steel, c + (11e-3 - 5e-6) * ncd, vc - 0.1 * ncd + across(ncd, {0.0, 0.3, 0.0}),
                       {3.0, 0.0, -5.0}));
    // E and F in the air, overlapped by 8 um, parting at 4 cm/s along their normal and sliding
    // across it at about 2 cm/s
    const Vec3 e{-0.05, 0, 0.05}, nef = unit({0.3, 0.5, 0.81});
    s.push_back(sphere(4, 4.5e-3, m.grain, e, {}, {0.0, 2.0, 0.0}));
    s.push_back(sphere(5, 5.5e-3, m.steel, e + (10e-3 - 8e-6) * nef, 0.04 * nef + across(nef, {0.02, 0.0, 0.0}),
                       {-1.0, 0.0, 3.0}));
    return s;
}

// 1024 spheres 4 mm apart (beyond the skin) in a block above the probe: they fall together and
// never touch anything.
std::vector<ParticleDef> bystanders(int material) {
    std::vector<ParticleDef> s;
    for (int i = 0; i < 16; ++i)
        for (int j = 0; j < 8; ++j)
            for (int k = 0; k < 8; ++k) {
                ParticleDef p;
                p.radius = 4e-3;
                p.material = material;
                p.position = {-0.09 + 0.012 * i, -0.042 + 0.012 * j, 0.1 + 0.012 * k};
                s.push_back(p);
            }
    return s;
}

WorldConfig probe_config(const Law& law, const Backend& backend) {
    WorldConfig cfg;
    cfg.dt = kDt;
    cfg.gravity = {0, 0, -9.81};
    cfg.law = law.choice;
    cfg.integrator = IntegratorKind::velocity_verlet;
    cfg.skin = 1e-3;
    cfg.sort_interval = 0;  // the spheres keep their slots: A, C, E in the first thread's half
    cfg.threads = backend.threads;
    cfg.vectorised_kernel = backend.vectorised;
    return cfg;
}

std::unique_ptr<World> probe_world(const Law& law, const Backend& backend, bool nudged = false) {
    auto w = std::make_unique<World>(probe_config(law, backend));
    const Materials m = add_materials(*w, law.restitution_given, nudged);
    w->add_wall(WallDef::plane(0, 0, 1, 0, m.floor));
    const auto probe = probe_spheres(m);
    // slots: A C E, then B D F; on two threads with half the bystanders between them and half
    // after (ids 6.. in that order)
    const auto others = backend.threads > 1 ? bystanders(m.grain) : std::vector<ParticleDef>{};
    std::vector<ParticleDef> defs = {probe[0], probe[2], probe[4]};
    int id = 6;
    for (std::size_t k = 0; k <= others.size(); ++k) {
        if (k == others.size() / 2)
            for (int p : {1, 3, 5}) defs.push_back(probe[p]);
        if (k == others.size()) break;
        defs.push_back(others[k]);
        defs.back().id = id++;
    }
    for (const auto& d : defs) w->add_particle(d);
    return w;
}

struct Quantity {
    std::string name;
    Vec3 value;
};
using Outcome = std::vector<Quantity>;

// What the table holds of a probe run to its end.
Outcome outcome(World& w, const std::vector<ParticleDef>& start) {
    Outcome out;
    const auto& p = w.particles();
    for (int id = 0; id < 6; ++id) {
        const auto s = static_cast<std::size_t>(w.find(id));
        const std::string n = kSphere[id];
        out.push_back({n + ".force", p.force[s]});
        out.push_back({n + ".torque", p.torque[s]});
        out.push_back({n + ".displacement", p.position[s] - start[static_cast<std::size_t>(id)].position});
        out.push_back({n + ".angular_velocity", p.angular_velocity[s]});
    }
    out.push_back({"floor.force", w.walls()[0].force});
    out.push_back({"floor.torque", w.walls()[0].torque});
    const NeighborSearch& search = w.neighbor_search();
    const std::size_t width = search.pairs().history_width();
    for (const ContactName& c : kContacts) {
        const Vec3* record = nullptr;
        const auto si = static_cast<std::uint32_t>(w.find(c.i));
        if (c.j < 0) {
            const std::ptrdiff_t e = search.wall_contacts().find(0, si);
            if (e >= 0) record = search.wall_contacts().record(static_cast<std::uint32_t>(e));
        } else {
            const auto sj = static_cast<std::uint32_t>(w.find(c.j));
            // the list's row is the lower slot: A, C, E come before B, D, F
            const std::ptrdiff_t e = search.pairs().find(si, sj);
            if (e >= 0) record = search.pairs().record(static_cast<std::uint32_t>(e));
        }
        for (std::size_t k = 0; k < width; ++k)
            out.push_back({std::string(c.name) + ".record" + std::to_string(k), record ? record[k] : Vec3{}});
    }
    return out;
}

Outcome run_probe(const Law& law, const Backend& backend, std::string* kernel = nullptr, bool nudged = false) {
    auto w = probe_world(law, backend, nudged);
    if (kernel) *kernel = w->pair_kernel();
    w->run(kSteps);
    return outcome(*w, probe_spheres(Materials{}));
}

// ---- the table ----

struct Row {
    std::string law, quantity;
    Vec3 value;
    double tolerance;
};

std::string table_path() { return std::string(DEMMAT_SOURCE_DIR) + "/tests/fixtures/law_golden.csv"; }

std::vector<Row> read_table(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error("cannot read " + path);
    std::vector<Row> rows;
    std::string line;
    bool header = false;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#') continue;
        if (!header) {
            if (line != "law,quantity,x,y,z,tolerance") throw std::runtime_error(path + ": unexpected header " + line);
            header = true;
            continue;
        }
        std::vector<std::string> f;
        std::stringstream ls(line);
        std::string field;
        while (std::getline(ls, field, ',')) f.push_back(field);
        if (f.size() != 6) throw std::runtime_error(path + ": not 6 fields: " + line);
        rows.push_back({f[0], f[1], {std::strtod(f[2].c_str(), nullptr), std::strtod(f[3].c_str(), nullptr),
                                     std::strtod(f[4].c_str(), nullptr)},
                        std::strtod(f[5].c_str(), nullptr)});
    }
    return rows;
}

void write_table(const std::string& path) {
    std::ofstream out(path);
    if (!out) throw std::runtime_error("cannot write " + path);
    out << "# The golden table of the contact laws (tests/test_law_golden.cpp, docs/validation.md): the probe's\n"
           "# values after "
        << kSteps
        << " steps, per law (its scenario keys), from the scalar loop on one thread.\n"
           "# Regenerate only when a law's result changes on purpose, saying why in the commit.\n"
           "law,quantity,x,y,z,tolerance\n";
    char line[512];
    for (const Law& law : golden_laws()) {
        const std::string name = name_of(law);
        for (const Quantity& q : run_probe(law, kBackends[0])) {
            std::snprintf(line, sizeof line, "%s,%s,%.17g,%.17g,%.17g,%g\n", name.c_str(), q.name.c_str(),
                          q.value.x, q.value.y, q.value.z, kTolerance);
            out << line;
        }
    }
    if (!out) throw std::runtime_error("writing " + path + " failed");
}

double max_abs(const Vec3& v) { return std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)}); }

bool same_bits(const Vec3& a, const Vec3& b) { return std::memcmp(&a, &b, sizeof(Vec3)) == 0; }

// The table's rows of one law, by quantity, and the floor of its torques (see kTolerance): F R.
struct StoredLaw {
    std::map<std::string, const Row*> rows;
    double torque_floor = 0;
    // |got - stored| over the stored value's scale (0 where both are 0, infinite where only the
    // stored value is)
    double relative_difference(const Quantity& q) const {
        const Row& r = *rows.at(q.name);
        const bool sphere_torque = q.name.size() == 8 && q.name.substr(1) == ".torque";
        const double err = max_abs(q.value - r.value);
        const double scale = sphere_torque ? std::max(max_abs(r.value), torque_floor) : max_abs(r.value);
        return err == 0 ? 0.0 : err / scale;
    }
};

// The table by law, in its order.
struct Table {
    std::vector<Row> rows;
    std::vector<std::string> laws;
    std::map<std::string, StoredLaw> by_law;
};

Table load_table() {
    Table t;
    t.rows = read_table(table_path());
    for (const Row& r : t.rows) {
        if (!t.by_law.count(r.law)) t.laws.push_back(r.law);
        StoredLaw& law = t.by_law[r.law];
        if (!law.rows.emplace(r.quantity, &r).second) throw std::runtime_error(r.law + " " + r.quantity + " twice");
        if (r.quantity.size() == 7 && r.quantity.substr(1) == ".force")
            law.torque_floor = std::max(law.torque_floor, max_abs(r.value) * kLargestRadius);
    }
    return t;
}

}  // namespace

// Writes the table (see the top of this file); skipped unless DEMMAT_GOLDEN_WRITE names a file.
TEST(LawGolden, WriteTable) {
    const char* path = std::getenv("DEMMAT_GOLDEN_WRITE");
    if (!path || !*path) GTEST_SKIP() << "DEMMAT_GOLDEN_WRITE is not set";
    write_table(path);
    std::printf("wrote %s\n", path);
}

// The table's laws are golden_laws(), named canonically, each a valid law; together they cover
// every compiled law type and every value of each of the law's choices.
TEST(LawGolden, TableCoversEveryLaw) {
    const auto rows = read_table(table_path());
    std::vector<std::string> table_laws;
    for (const Row& r : rows)
        if (table_laws.empty() || table_laws.back() != r.law) table_laws.push_back(r.law);
    std::vector<std::string> expected;
    for (const Law& l : golden_laws()) expected.push_back(name_of(l));
    EXPECT_EQ(table_laws, expected) << "the table is not golden_laws()'s: regenerate it (see the top of this file)";

    std::set<std::string> types, values;
    for (const std::string& name : table_laws) {
        const Law law = parse_law(name);
        EXPECT_EQ(name_of(law), name) << "not the canonical name";
        EXPECT_EQ(validate(law.choice), "") << name;
        types.insert(law_type(law.choice));
        const LawChoice& c = law.choice;
        for (const std::string& v :
             {"normal=" + to_string(c.normal), "damping=" + to_string(c.damping),
              "e=" + std::to_string(law.restitution_given), "tangential=" + to_string(c.tangential),
              "sliding=" + to_string(c.sliding), "tangential_stiffness=" + to_string(c.tangential_stiffness),
              "normal_force=" + to_string(c.normal_force), "lever_arm=" + to_string(c.lever_arm),
              "rolling=" + to_string(c.rolling), "cohesion=" + to_string(c.cohesion),
              "tangential_damping_from_normal=" + std::to_string(c.tangential_damping_from_normal),
              "shear_modulus_arithmetic=" + std::to_string(c.shear_modulus_arithmetic),
              "calibrated_at_1=" + std::to_string(c.calibration_speed == 1.0)})
            values.insert(v);
    }
    EXPECT_EQ(types.size(), 56u) << "the compiled law types (law_choice.hpp)";
    EXPECT_EQ(values.size(), 3u + 2 + 2 + 2 + 2 + 3 + 2 + 2 + 3 + 3 + 2 + 2 + 2) << "every value of every choice";
}

// Every law of the table on every backend, against the stored values; and the backends against
// one another, bit for bit.
TEST(LawGolden, EveryBackendMatchesTheTable) {
    const Table table = load_table();
    ASSERT_FALSE(table.laws.empty());
    std::size_t compared = 0, kernel_runs = 0;
    for (const std::string& name : table.laws) {
        const Law law = parse_law(name);
        const StoredLaw& stored = table.by_law.at(name);
        Outcome first;
        for (const Backend& backend : kBackends) {
            std::string kernel;
            if (backend.vectorised) {
                // a law the kernel does not cover runs the scalar loop again: nothing new to compare
                if (!World(probe_config(law, backend)).scalar_kernel_reason().empty()) continue;
                ++kernel_runs;
            }
            const Outcome got = run_probe(law, backend, &kernel);
            ASSERT_EQ(got.size(), stored.rows.size()) << name << " on the " << backend.name;
            for (std::size_t k = 0; k < got.size(); ++k) {
                const Quantity& q = got[k];
                ASSERT_TRUE(stored.rows.count(q.name)) << name << ": " << q.name << " is not in the table";
                const Row& r = *stored.rows.at(q.name);
                EXPECT_LE(stored.relative_difference(q), r.tolerance)
                    << name << ", " << q.name << " on the " << backend.name << " (" << kernel << "): got (" << q.value.x
                    << ", " << q.value.y << ", " << q.value.z << "), stored (" << r.value.x << ", " << r.value.y << ", "
                    << r.value.z << ")";
                ++compared;
                if (!first.empty())
                    EXPECT_TRUE(same_bits(q.value, first[k].value))
                        << name << ", " << q.name << ": the " << backend.name << " differs from the "
                        << kBackends[0].name << " in its bits";
            }
            if (first.empty()) first = got;
        }
    }
    EXPECT_GT(kernel_runs, 0u) << "no law ran on the vectorised kernel";
    std::printf("%zu laws, %zu values compared, %zu runs on the vectorised kernel\n", table.laws.size(), compared,
                kernel_runs);
}

// The tolerance holds what it is for: a change in the last bit of every contact's E* (as another
// libm's pow or cbrt could make in a force) moves no value of any law by more than a tenth of it
// after the 200 steps.
TEST(LawGolden, ALastBitChangeStaysWithinTheTolerance) {
    const Table table = load_table();
    double largest = 0;
    std::string where;
    for (const std::string& name : table.laws) {
        const StoredLaw& stored = table.by_law.at(name);
        for (const Quantity& q : run_probe(parse_law(name), kBackends[0], nullptr, true)) {
            const double d = stored.relative_difference(q);
            if (d > largest) {
                largest = d;
                where = name + ", " + q.name;
            }
        }
    }
    EXPECT_GT(largest, 0.0) << "the nudge changed nothing";
    EXPECT_LE(largest, 0.1 * kTolerance) << where;
    std::printf("largest relative change: %.3g (%s)\n", largest, where.c_str());
}

namespace {

// What one contact of the probe did over a run, step by step.
struct ContactHistory {
    int touching = 0, sliding = 0, stuck = 0;   // steps
    bool first_stuck = false, last_touching = false, last_sliding = false;
    double least_normal = HUGE_VAL;    // N, the signed normal force
    double least_overlap = HUGE_VAL;   // m, while in contact
    double largest_torque = 0;         // N m, the rolling torque
};

std::map<std::string, ContactHistory> contact_histories(const Law& law) {
    auto w = probe_world(law, kBackends[0]);
    std::map<std::string, ContactHistory> out;
    for (const ContactName& c : kContacts) out[c.name];
    for (int step = 1; step <= kSteps; ++step) {
        w->step();
        std::set<std::string> seen;
        const ContactArrays contacts = w->contacts();
        for (std::size_t k = 0; k < contacts.size(); ++k) {
            const std::size_t i = contacts.particle[k];
            const std::ptrdiff_t j = contacts.partner[k];
            const bool sliding = contacts.sliding[k] != 0;
            const auto id_i = w->particles().id[i];
            const long id_j =
                ContactArrays::is_wall(j) ? -1 : static_cast<long>(w->particles().id[static_cast<std::size_t>(j)]);
            for (const ContactName& c : kContacts) {
                if (!((c.i == id_i && c.j == id_j) || (c.j == id_i && c.i == id_j && c.j >= 0))) continue;
                ContactHistory& h = out[c.name];
                seen.insert(c.name);
                ++h.touching;
                (sliding ? h.sliding : h.stuck)++;
                if (step == 1) h.first_stuck = !sliding;
                h.last_sliding = sliding;
                h.least_normal = std::min(h.least_normal, contacts.normal_force[k]);
                h.least_overlap = std::min(h.least_overlap, contacts.overlap[k]);
                h.largest_torque = std::max(h.largest_torque, norm(contacts.couple[k]));
            }
        }
        for (auto& [name, h] : out) h.last_touching = seen.count(name) > 0;
    }
    return out;
}

}  // namespace

// The probe does what the top of this file says, so that the table pins every branch of the laws.
TEST(LawGolden, ProbeActsOnEveryBranch) {
    auto h = contact_histories(parse_law("normal=hertz"));
    for (const char* c : {"A-B", "A-floor"}) {  // loaded and stuck throughout
        EXPECT_EQ(h[c].touching, kSteps) << c;
        EXPECT_EQ(h[c].sliding, 0) << c;
    }
    for (const char* c : {"C-D", "C-floor"}) {  // at the Coulomb limit throughout
        EXPECT_EQ(h[c].touching, kSteps) << c;
        EXPECT_EQ(h[c].sliding, kSteps) << c;
    }
    // E-F parts within the run, both stuck and sliding, the dashpot pulling as it unloads
    EXPECT_GT(h["E-F"].touching, 20);
    EXPECT_FALSE(h["E-F"].last_touching);
    EXPECT_TRUE(h["E-F"].first_stuck);
    EXPECT_GT(h["E-F"].sliding, 0);
    EXPECT_LT(h["E-F"].least_normal, 0.0);
    for (const auto& [name, c] : h) EXPECT_EQ(c.largest_torque, 0.0) << name << ": no rolling resistance";

    // Hooke's stiffer contacts: C on the floor sticks first and then slides
    h = contact_histories(parse_law("normal=hooke"));
    EXPECT_TRUE(h["C-floor"].first_stuck);
    EXPECT_TRUE(h["C-floor"].last_sliding);

    // clipped, the normal force never pulls
    h = contact_histories(parse_law("normal=hertz;normal_force=clipped"));
    EXPECT_GE(h["E-F"].least_normal, 0.0);

    // JKR holds E and F together beyond touching, in its neck, before they part
    h = contact_histories(parse_law("normal=hertz;cohesion=jkr"));
    EXPECT_LT(h["E-F"].least_overlap, 0.0);
    EXPECT_FALSE(h["E-F"].last_touching);

    // rolling resistance acts on every contact
    for (const char* law : {"normal=hertz;rolling=constant", "normal=hertz;rolling=epsd"}) {
        h = contact_histories(parse_law(law));
        for (const auto& [name, c] : h) EXPECT_GT(c.largest_torque, 0.0) << law << ", " << name;
    }
}
