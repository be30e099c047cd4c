#include "demmat/io/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <map>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "demmat/io/input_file.hpp"
#include "demmat/io/particle_sources.hpp"
#include "demmat/io/stl_reader.hpp"
#include "demmat/io/toml_reader.hpp"
#include "demmat/neighbor/crowded_cells.hpp"

namespace demmat::io {

namespace {

namespace fs = std::filesystem;

std::string resolve_path(const std::string& scenario_file, const std::string& relative) {
    const fs::path p(relative);
    if (p.is_absolute()) return relative;
    return (fs::path(scenario_file).parent_path() / p).lexically_normal().string();
}

void read_simulation(TomlReader r, Scenario& s) {
    s.world.integrator = parse_integrator(r.string("integrator", "gear5", {"gear5", "verlet", "taylor"}));
    const auto dt = r.optional_number("dt", Range::positive(), "s");
    const auto fraction = r.optional_number("dt_fraction", Range{1.0, 1e9, false, false}, "collision times per step");
    if (dt && fraction) r.fail("dt_fraction", "give either dt or dt_fraction, not both");
    if (!dt && !fraction) r.fail("dt", "is required: expected a time step (s), or dt_fraction = N for dt = T_c/N");
    if (dt) s.world.dt = *dt;
    s.dt_fraction = fraction;
    s.impact_speed = r.number("impact_speed", 1.0, Range::positive(), "m/s");
    s.world.gravity = r.vec3("gravity", Vec3{0, 0, -9.81});
    s.world.skin = r.number("skin", -1.0, Range::any(), "m; < 0: 0.3 x smallest radius");
    s.world.sort_interval = static_cast<std::uint64_t>(r.integer("sort_interval", 1000, 0, std::numeric_limits<std::int64_t>::max()));
    s.world.max_overlap_ratio = r.number("max_overlap", 1.0, Range::positive(), "fraction of a radius");
    // under mpirun: how often the cut planes between ranks may move, and past what imbalance
    s.world.balance_interval = static_cast<std::uint64_t>(
        r.integer("balance_interval", 1000, 0, std::numeric_limits<std::int64_t>::max()));
    s.world.balance_threshold = r.number("balance_threshold", 1.1, Range{1.0, 1e300, true, false},
                                         "most loaded rank's particles over the least loaded's");
    s.seed = static_cast<std::uint64_t>(r.integer("seed", 1, 0, std::numeric_limits<std::int64_t>::max()));
    // under mpirun: the grid of ranks, as LAMMPS's `processors` (absent: chosen by demmat)
    if (r.has("ranks")) {
        const auto dims = r.number_list("ranks", Range::positive());
        bool whole = dims.size() == 3;
        for (double d : dims) whole = whole && d == std::floor(d) && d <= 1e6;
        if (!whole) r.fail("ranks", "expected [px, py, pz]: three whole numbers >= 1 whose product is the rank count");
        for (int a = 0; a < 3; ++a) s.world.rank_grid[a] = static_cast<int>(dims[a]);
    }

    if (auto domain = r.optional_table("domain")) {
        s.world.domain_min = domain->vec3("min", std::nullopt);
        s.world.domain_max = domain->vec3("max", std::nullopt);
        for (int a = 0; a < 3; ++a)
            if (!(s.world.domain_max[a] > s.world.domain_min[a]))
                domain->fail("max", fmt::format("must exceed min along {}", "xyz"[a]));
        s.world.stop_on_leaving = domain->string("on_leaving", "remove", {"remove", "stop"}) == "stop";
        domain->finish();
    }
    // periodic axes, by name: space wraps over the domain's extent along each
    for (const std::string& axis : r.string_list("periodic", std::vector<std::string>{})) {
        const auto a = std::string_view("xyz").find(axis);
        if (axis.size() != 1 || a == std::string_view::npos)
            r.fail("periodic", fmt::format("expected axis names \"x\", \"y\" or \"z\", got \"{}\"", axis));
        if (s.world.periodic[a]) r.fail("periodic", fmt::format("names axis {} twice", axis));
        if (!r.has_table("domain"))
            r.fail("periodic", "needs [simulation.domain]: its min and max along a periodic axis are the period");
        s.world.periodic[a] = true;
    }
    r.finish();
}

// The contact law's choices (docs/scenario.md [contact], docs/models.md); every default is the
// paper's. A missing [contact] table is all defaults.
void read_contact(std::optional<TomlReader> r, Scenario& s) {
    if (!r) return;
    LawChoice& law = s.world.law;
    // each key's values and default are the registry's (model/law_registry.hpp)
    const auto choice = [&]<class E>(E& into) {
        const auto names = choice_names<E>();
        into = parse_choice<E>(r->string(ContactKey<E>::key, names.front(), names));
    };
    choice(law.normal);
    choice(law.tangential);
    choice(law.sliding);
    choice(law.normal_force);
    choice(law.lever_arm);
    choice(law.tangential_stiffness);
    // k_t of a constant spring: required with it and meaningless without it
    if (law.tangential_stiffness == TangentialStiffness::constant)
        law.tangential_stiffness_value = r->number("k_t", std::nullopt, Range::positive(), "N/m");
    else if (r->has("k_t"))
        r->fail("k_t", "is the constant spring of tangential_stiffness = \"constant\"; remove it or set that");
    // normal damping: the paper's gamma_n (or e through it, per material) or Tsuji's form from e
    choice(law.damping);
    // beyond the paper: rolling resistance and cohesion (docs/models.md)
    choice(law.rolling);
    choice(law.cohesion);
    // other codes' conventions, opt in (docs/models.md)
    law.tangential_damping_from_normal = r->string("tangential_damping", "gamma_t", {"gamma_t", "normal"}) == "normal";
    law.shear_modulus_arithmetic = r->string("shear_mixing", "eq26", {"eq26", "arithmetic"}) == "arithmetic";
    if (law.tangential_damping_from_normal && law.damping == DampingRule::tsuji)
        r->fail("tangential_damping", "\"normal\" takes each pair's gamma_t = gamma_n, which Tsuji's damping has not");
    // the key the refusal names: the choice that makes the combination (or, in a build of the
    // paper's laws only, the first that is not the paper's)
    if (auto err = validate(law); !err.empty())
        r->fail(law.rolling != RollingModel::none && law.tangential == TangentialModel::none ? "rolling"
                : law.cohesion != CohesionModel::none                                       ? "cohesion"
                : law.rolling != RollingModel::none                                         ? "rolling"
                : law.damping != DampingRule::viscous                                       ? "damping"
                                                                                            : "normal",
                err);
    r->finish();
}

int material_index(const Scenario& s, TomlReader& r, std::string_view key) {
    const std::string name = r.string(key, std::nullopt);
    std::vector<std::string> names;
    for (std::size_t k = 0; k < s.materials.size(); ++k) {
        if (s.materials[k].name == name) return static_cast<int>(k);
        names.push_back(s.materials[k].name);
    }
    const auto guess = closest_match(name, names);
    r.fail(key, fmt::format("no material named '{}'{}", clipped(name),
                            guess.empty() ? "" : fmt::format(" (did you mean '{}'?)", guess)));
}

// The registered laws' parameters given in a material's (or a pair's) table; true if any.
bool read_law_values(TomlReader& t, std::array<double, kLawValueCapacity>& into) {
    bool any = false;
    for (std::size_t k = 0; k < registered_parameters.size(); ++k) {
        const LawParameter& p = registered_parameters[k].parameter;
        if (!t.has(p.key)) continue;
        into[k] = *t.optional_number(p.key, Range{p.lo, p.hi, p.lo_open, false}, p.unit);
        any = true;
    }
    return any;
}

// "e, mu, ... or surface_energy": the keys a pair's table takes, for messages
std::string pair_value_keys() {
    std::vector<std::string> keys{"e", "mu", "gamma_n", "gamma_t", "mu_r", "rolling_damping", "surface_energy"};
    for (const auto& rp : registered_parameters) keys.emplace_back(rp.parameter.key);
    std::string out;
    for (std::size_t k = 0; k < keys.size(); ++k) out += (k == 0 ? "" : k + 1 == keys.size() ? " or " : ", ") + keys[k];
    return out;
}

void read_materials(TomlReader r, Scenario& s) {
    for (const auto& name : r.keys()) {
        auto m = r.table(name);
        MaterialDef d;
        d.name = name;
        d.youngs_modulus = m.number("E", std::nullopt, Range::positive(), "Pa");
        d.poisson_ratio = m.number("nu", 0.3, Range::open(-1.0, 0.5));
        d.shear_modulus = m.number("G", 0.0, Range::non_negative(), "Pa; 0: E / (2 (1 + nu))");
        // e (restitution) instead of gamma_n: docs/models.md "Restitution input"
        const Range restitution{0.0, 1.0, true, false};
        if (m.has("e") && m.has("gamma_n"))
            m.fail("e", "give either e (coefficient of restitution) or gamma_n (1/s), not both");
        // only the one given is read, so that the resolved scenario (resume.toml) holds one of them
        if (m.has("e")) d.restitution = *m.optional_number("e", restitution);
        else d.gamma_n = m.number("gamma_n", 0.0, Range::non_negative(), "1/s");
        d.gamma_t = m.number("gamma_t", 0.0, Range::non_negative(), "1/s");
        d.friction = m.number("mu", 0.0, Range::non_negative());
        d.density = m.number("density", 0.0, Range::non_negative(), "kg/m^3");
        // not in the paper: rolling resistance (contact.rolling) and cohesion (contact.cohesion)
        d.rolling_friction = m.number("mu_r", 0.0, Range::non_negative());
        d.rolling_damping = m.number("rolling_damping", 0.0, Range::non_negative());
        d.surface_energy = m.number("surface_energy", 0.0, Range::non_negative(), "J/m^2");
        // the laws' own parameters (model/law_registry.hpp), each read only where given (a
        // material that leaves one out has the default, or, where the law needs it, is refused
        // naming the pair)
        read_law_values(m, d.law_values);
        // [materials.A.pairs.B]: the pair's own values, overriding the mixing rule
        if (auto pairs = m.optional_table("pairs")) {
            for (const auto& partner : pairs->keys()) {
                auto pr = pairs->table(partner);
                MaterialDef::PairRestitution values{partner};
                bool any = false;
                const auto read = [&](const char* key, double& into, Range range, const char* unit) {
                    if (!pr.has(key)) return;
                    into = *pr.optional_number(key, range, unit);
                    any = true;
                };
                read("e", values.restitution, restitution, "");
                read("mu", values.friction, Range::non_negative(), "");
                read("gamma_n", values.gamma_n, Range::non_negative(), "1/s");
                read("gamma_t", values.gamma_t, Range::non_negative(), "1/s");
                read("mu_r", values.rolling_friction, Range::non_negative(), "");
                read("rolling_damping", values.rolling_damping, Range::non_negative(), "");
                read("surface_energy", values.surface_energy, Range::non_negative(), "J/m^2");
                any = read_law_values(pr, values.law_values) || any;
                if (!any) pr.fail("", "give the pair's own " + pair_value_keys());
                if (values.gamma_n >= 0 && values.restitution >= 0) pr.fail("gamma_n", "give either e or gamma_n, not both");
                d.pair_restitution.push_back(values);
                pr.finish();
            }
            pairs->finish();
        }
        m.finish();
        s.materials.push_back(d);
    }
    if (s.materials.empty()) r.fail("", "define at least one material: [materials.NAME] with E, nu, density, ...");
    // the pairs name materials that exist, each pair once; e goes with e everywhere, or not at
    // all (re-opening a table resets its resolved copy, so it is opened only to fail)
    const auto pairs_fail = [&](const std::string& material, const std::string& partner, const std::string& msg) {
        r.table(material).table("pairs").fail(partner, msg);
    };
    std::vector<std::string> names;
    for (const auto& d : s.materials) names.push_back(d.name);
    bool any_e = false;
    for (const auto& d : s.materials) {
        any_e = any_e || d.restitution >= 0 || d.gives_pair_restitution();
        for (const auto& pr : d.pair_restitution) {
            if (std::find(names.begin(), names.end(), pr.partner) == names.end()) {
                const auto guess = closest_match(pr.partner, names);
                pairs_fail(d.name, pr.partner, fmt::format("no material named '{}'{}", clipped(pr.partner),
                                                           guess.empty() ? "" : fmt::format(" (did you mean '{}'?)", guess)));
            }
            for (const auto& other : s.materials)
                if (other.name == pr.partner && other.name != d.name)
                    for (const auto& back : other.pair_restitution)
                        if (back.partner == d.name)
                            pairs_fail(d.name, pr.partner,
                                       fmt::format("the pair is also given as [materials.{}.pairs.{}]: give it once",
                                                   other.name, d.name));
        }
    }
    if (any_e || s.world.law.damping == DampingRule::tsuji) {
        for (const auto& d : s.materials) {
            if (d.gamma_n > 0)
                r.table(d.name).fail("gamma_n", any_e ? "another material gives e: give e for every material "
                                                        "(or gamma_n for all)"
                                                      : "contact.damping = \"tsuji\" reads e: give e instead");
            for (const auto& pr : d.pair_restitution)
                if (pr.gamma_n >= 0)
                    pairs_fail(d.name, pr.partner, any_e ? "gamma_n: the materials give e: give the pair's e instead"
                                                         : "gamma_n: contact.damping = \"tsuji\" reads e: give e instead");
            if (d.restitution >= 0) continue;
            // a material without e is allowed only when each of its pairs is given
            for (const auto& other : s.materials) {
                bool given = false;
                for (const auto* x : {&d, &other})
                    for (const auto& pr : x->pair_restitution)
                        given = given || (pr.restitution >= 0 && pr.partner == (x == &d ? other.name : d.name));
                if (!given)
                    r.table(d.name).fail("e", fmt::format("is required{}: the pair {} - {} has no e",
                                                          any_e ? " (other materials give e)"
                                                                : " by contact.damping = \"tsuji\"",
                                                          d.name, other.name));
            }
        }
        s.world.law.restitution_input = any_e;
        if (any_e && s.world.law.tangential_damping_from_normal)
            throw ScenarioError(r.file(), 0, "contact.tangential_damping",
                                "\"normal\" takes each pair's gamma_t = gamma_n: give gamma_n, not e (a dashpot "
                                "calibrated from e differs from contact to contact)");
    }
    s.world.law.calibration_speed = s.impact_speed;
}

RadiusDistribution read_radius(TomlReader& parent) {
    RadiusDistribution d;
    if (!parent.has("radius")) parent.fail("radius", "is required: a number (m) or a table {distribution = ...}");
    if (!parent.has_table("radius")) {
        d.value = parent.number("radius", std::nullopt, Range::positive(), "m");
        return d;
    }
    auto r = parent.table("radius");
    const auto kind = r.string("distribution", "uniform", {"constant", "uniform", "normal", "lognormal"});
    if (kind == "constant") {
        d.value = r.number("value", std::nullopt, Range::positive(), "m");
    } else {
        d.kind = kind == "uniform" ? RadiusDistribution::Kind::uniform
                 : kind == "normal" ? RadiusDistribution::Kind::normal
                                    : RadiusDistribution::Kind::lognormal;
        d.min = r.number("min", std::nullopt, Range::positive(), "m");
        d.max = r.number("max", std::nullopt, Range::positive(), "m");
        if (d.max < d.min) r.fail("max", fmt::format("must be >= min ({})", d.min));
        if (d.kind != RadiusDistribution::Kind::uniform) {
            d.mean = r.number("mean", std::nullopt, Range::any(), kind == "normal" ? "m" : "mean of ln(R / 1 m)");
            d.std = r.number("std", std::nullopt, Range::positive(), kind == "normal" ? "m" : "of ln R");
            // radii are drawn by rejection: a window holding a sliver of the distribution would
            // make that loop spin for ever, so refuse it (1%: at most ~100 draws per radius)
            if (const double p = d.acceptance(); !(p >= 0.01))
                r.fail("min", fmt::format("[min, max] = [{:g}, {:g}] holds only {:.3g}% of this {} distribution: "
                                          "expected a window holding at least 1%", d.min, d.max, 100 * p, kind));
        }
    }
    r.finish();
    return d;
}

void read_region(TomlReader& r, Vec3& lo, Vec3& hi) {
    auto g = r.table("region");
    lo = g.vec3("min", std::nullopt);
    hi = g.vec3("max", std::nullopt);
    for (int a = 0; a < 3; ++a)
        if (!(hi[a] > lo[a])) g.fail("max", fmt::format("must exceed min along {}", "xyz"[a]));
    g.finish();
}

// Thrown by the bed builder when a rank's share would pass the generation limit (caught
// around each generator, which must not take it for its own runtime_error).
struct BedLimitReached {};

// The bed as the generators make it, definition by definition: each given its id (its own,
// else the next above every id so far: World::add_particles's rule), the ids seen kept as
// ranges (for output.track and repeated ids), and only this rank's share kept, every size-th
// definition from the rank-th (one process keeps all). Every rank sees every definition (the
// generators and their random numbers run alike on all), so the bed's size and ids are known
// everywhere without a message.
class BedBuilder {
public:
    BedBuilder(Scenario& s, const Comm& comm, std::vector<bool>& explicit_source,
               std::vector<std::size_t>& explicit_index, const GenerationLimits& limits)
        : s_(s), explicit_source_(explicit_source), explicit_index_(explicit_index), limits_(limits),
          rank_(static_cast<std::size_t>(comm.rank())), ranks_(static_cast<std::size_t>(comm.size())) {}

    // the most a generator may still make (over all ranks' shares)
    std::size_t room() const { return limits_.max_particles * ranks_ - std::min(limits_.max_particles * ranks_, seen_); }
    std::size_t limit() const { return limits_.max_particles * ranks_; }
    std::size_t seen() const { return seen_; }
    const GenerationLimits& limits() const { return limits_; }

    void add(ParticleDef d, bool explicit_source, bool allowed) {
        d.id = take_id(d, next_);
        if (!ids_.empty() && ids_.back().second + 1 == d.id) ids_.back().second = d.id;
        else ids_.emplace_back(d.id, d.id);
        if (seen_ % ranks_ == rank_) {
            if (s_.particles.size() >= limits_.max_particles) throw BedLimitReached{};
            s_.particles.push_back(d);
            s_.overlap_allowed.push_back(allowed);
            explicit_source_.push_back(explicit_source);
            explicit_index_.push_back(seen_);
        }
        ++seen_;
    }

    // the bed's ids as sorted ranges; a repeated id is an error of `where`
    void finish(TomlReader& where) {
        std::sort(ids_.begin(), ids_.end());
        for (std::size_t k = 1; k < ids_.size(); ++k)
            if (ids_[k].first <= ids_[k - 1].second)
                where.fail("", fmt::format("particle: id {} is used more than once", ids_[k].first));
        s_.bed_size = seen_;
        s_.bed_ids = std::move(ids_);
    }

private:
    Scenario& s_;
    std::vector<bool>& explicit_source_;
    std::vector<std::size_t>& explicit_index_;  // each kept definition's place in the whole bed
    GenerationLimits limits_;
    std::size_t rank_, ranks_, seen_ = 0;
    ParticleId next_ = 0;
    std::vector<std::pair<ParticleId, ParticleId>> ids_;
};

void read_particles(std::vector<TomlReader> entries, Scenario& s, Rng& rng, BedBuilder& bed) {
    for (auto& r : entries) {
        const auto kind = r.string("kind", std::nullopt, {"list", "csv", "lattice", "random"});
        const int mat = material_index(s, r, "material");
        const std::size_t room = bed.room();
        // a bed saved from an earlier run overlaps where its contacts are: allow_overlap says so
        const bool allowed = (kind == "list" || kind == "csv") && r.boolean("allow_overlap", false);
        const bool placed = (kind == "list" || kind == "csv") && !allowed;
        Vec3 v_all;
        const auto emit = [&](const ParticleDef& d) {
            ParticleDef e = d;
            e.velocity += v_all;
            bed.add(e, placed, allowed);
        };
        const std::size_t before = bed.seen();
        try {
            if (kind == "list") {
                const auto pos = r.vec3_list("positions");
                std::vector<double> radii;
                if (r.has("radii")) radii = r.number_list("radii", Range::positive());
                else radii.assign(pos.size(), r.number("radius", std::nullopt, Range::positive(), "m"));
                if (radii.size() != pos.size())
                    r.fail("radii", fmt::format("has {} entries for {} positions", radii.size(), pos.size()));
                std::vector<Vec3> vel(pos.size()), spin(pos.size());
                if (r.has("velocities")) vel = r.vec3_list("velocities");
                if (r.has("angular_velocities")) spin = r.vec3_list("angular_velocities");
                if (vel.size() != pos.size()) r.fail("velocities", "needs one entry per position");
                if (spin.size() != pos.size()) r.fail("angular_velocities", "needs one entry per position");
                // ids of one's own (for output.track), or the next free ones
                std::vector<ParticleId> ids(pos.size(), ParticleId(-1));
                if (r.has("ids")) {
                    const auto given = r.number_list("ids", Range::non_negative());
                    if (given.size() != pos.size())
                        r.fail("ids", fmt::format("has {} entries for {} positions", given.size(), pos.size()));
                    for (std::size_t k = 0; k < given.size(); ++k) {
                        if (given[k] != std::floor(given[k]) || given[k] > 9e15)
                            r.fail("ids", fmt::format("expected whole numbers >= 0, got {}", given[k]));
                        ids[k] = static_cast<ParticleId>(given[k]);
                    }
                }
                v_all = r.vec3("velocity", Vec3{});
                if (pos.size() > room)
                    r.fail("kind", fmt::format("brings the scenario to {} particles, more than the limit of {}",
                                               bed.seen() + pos.size(), bed.limit()));
                for (std::size_t k = 0; k < pos.size(); ++k) emit({pos[k], vel[k], spin[k], radii[k], mat, ids[k], 0.0});
            } else if (kind == "csv") {
                const auto path = resolve_path(s.file, r.string("file", std::nullopt));
                try {
                    read_particle_csv(path, mat, emit);
                } catch (const std::runtime_error& e) {
                    r.fail("file", e.what());
                }
            } else {
                Vec3 lo, hi;
                read_region(r, lo, hi);
                const auto radius = read_radius(r);
                v_all = r.vec3("velocity", Vec3{});
                try {
                    if (kind == "lattice") {
                        const double spacing = r.number("spacing", 2.02 * radius.largest(),
                                                        Range{2 * radius.largest(), 1e300, false, false}, "m");
                        const auto count = static_cast<std::size_t>(r.integer("count", 0, 0, 100000000));
                        const double jitter = r.number("velocity_jitter", 0.0, Range::non_negative(), "m/s");
                        const int up = static_cast<int>(r.integer("up_axis", 2, 0, 2));
                        lattice_fill(lo, hi, radius, spacing, mat, rng, count, jitter, up, emit, room);
                    } else {
                        // random insertion tests each sphere against all before it: every rank
                        // makes the whole entry (bounded by the limit on one rank), then keeps its share
                        const auto count = static_cast<std::size_t>(r.integer("count", std::nullopt, 1, 100000000));
                        const auto attempts = static_cast<std::size_t>(r.integer("attempts", 100, 1, 1000000));
                        const auto made = random_fill(lo, hi, count, radius, mat, rng, attempts,
                                                      {std::min(room, bed.limits().max_particles),
                                                       bed.limits().max_insertion_tries});
                        for (const auto& d : made) emit(d);
                    }
                } catch (const std::runtime_error& e) {
                    r.fail("region", e.what());
                }
            }
        } catch (const BedLimitReached&) {
            r.fail("kind", fmt::format("brings the scenario to more than {} particles, the limit", bed.limit()));
        }
        if (bed.seen() - before > room)
            r.fail("kind", fmt::format("brings the scenario to {} particles, more than the limit of {}", bed.seen(),
                                       bed.limit()));
        r.finish();
    }
}

// A wall's motion as its `motion` table gives it, with the pivot it turns about.
struct MotionSpec {
    WallMotion motion;
    std::optional<Vec3> pivot;
    friend bool operator==(const MotionSpec&, const MotionSpec&) = default;
};

// One part of a motion, a translation or a rotation: a constant rate (key `rate`), a sine
// (`sine` = { amplitude, frequency, phase }) or a table (`table` = { time = [..], <rate> = [..] }),
// at most one of them.
void read_rate(TomlReader& r, const std::string& rate, const std::string& sine, const std::string& table,
               Vec3& constant, RateProfile& profile) {
    std::vector<std::string> given;
    for (const auto& k : {rate, sine, table})
        if (r.has(k)) given.push_back(k);
    if (given.size() > 1)
        r.fail(given[1], fmt::format("give one of {}, {} and {}, not both {} and {}", rate, sine, table, given[0],
                                     given[1]));
    constant = r.vec3(rate, Vec3{});
    if (auto t = r.optional_table(sine)) {
        profile.kind = RateProfile::Kind::sine;
        profile.amplitude = t->vec3("amplitude", std::nullopt);
        profile.frequency = t->number("frequency", std::nullopt, Range::positive(), "Hz");
        profile.phase = t->number("phase", 0.0, Range::any(), "rad");
        t->finish();
    }
    if (auto t = r.optional_table(table)) {
        profile.kind = RateProfile::Kind::table;
        profile.times = t->number_list("time");
        profile.rates = t->vec3_list(rate);
        if (profile.times.size() < 2) t->fail("time", "a table needs at least two points");
        if (profile.rates.size() != profile.times.size())
            t->fail(rate, fmt::format("expected one {} per time: {} times, {} values", rate, profile.times.size(),
                                      profile.rates.size()));
        for (std::size_t k = 1; k < profile.times.size(); ++k)
            if (!(profile.times[k] > profile.times[k - 1]))
                t->fail("time", fmt::format("times must increase strictly: entry {} ({} s) does not come after entry "
                                            "{} ({} s)",
                                            k, profile.times[k], k - 1, profile.times[k - 1]));
        if (rate == "angular_velocity") {
            WallMotion m;
            m.rotation = profile;
            if (auto err = validate(m); !err.empty()) t->fail(rate, err);
        }
        t->finish();
    }
}

// A wall's `motion` table (times from the run's start), or a stage's `walls.NAME` table
// (`in_stage`: times from the stage's start, no start, stop or axis_point).
MotionSpec read_motion(TomlReader& r, bool in_stage) {
    MotionSpec spec;
    WallMotion& m = spec.motion;
    read_rate(r, "velocity", "sine", "velocity_table", m.velocity, m.translation);
    read_rate(r, "angular_velocity", "angular_sine", "angular_velocity_table", m.angular_velocity, m.rotation);
    if (in_stage) {
        m.start = 0;
    } else {
        m.start = r.number("start", 0.0, Range::non_negative(), "s");
        m.stop = r.optional_number("stop", Range::non_negative(), "s; absent: never")
                     .value_or(std::numeric_limits<double>::infinity());
        if (m.stop < m.start) r.fail("stop", "must not come before start");
        if (r.has("axis_point")) spec.pivot = r.vec3("axis_point", std::nullopt);
    }
    m.origin = m.start;  // a sine starts at its phase and a table's times count from here
    if (auto err = validate(m); !err.empty()) r.fail(m.rotates() ? "angular_velocity" : "velocity", err);
    r.finish();
    return spec;
}

MotionSpec read_motion(std::optional<TomlReader> r) {
    if (!r) return {};
    return read_motion(*r, false);
}

// A rectangle's half-edge vectors must be perpendicular (docs/scenario.md): a parallelogram
// given as a rectangle is a mistake more often than a wish, and type = "polygon" takes one.
WallDef read_rectangle(TomlReader& r, int mat) {
    const Vec3 centre = r.vec3("center", std::nullopt), u = r.vec3("u", std::nullopt), v = r.vec3("v", std::nullopt);
    const double nu = norm(u), nv = norm(v);
    if (nu > 0 && nv > 0 && std::abs(dot(u, v)) > 1e-9 * nu * nv)
        r.fail("v", fmt::format("the half-edge vectors u and v of a rectangle must be perpendicular, but u . v = {:.6g} "
                                "(they are {:.6g} degrees apart); for a parallelogram use type = \"polygon\" with its "
                                "four vertices",
                                dot(u, v), std::acos(std::clamp(dot(u, v) / (nu * nv), -1.0, 1.0)) * 180.0 / M_PI));
    return WallDef::rectangle(centre, u, v, mat);
}

// Walls with the same `body` are the faces of one rigid tool: one mesh wall named by the body
// (geometry/mesh.hpp), so that where two faces meet (the keel's tip) a sphere has one contact,
// and the tool has one force, torque and motion.
struct Body {
    std::size_t slot;  // its place in s.walls: where its first face was declared
    std::size_t entry;  // that face's entry, for messages
    std::string first;  // and its name
    int material;
    MotionSpec motion;
    std::vector<std::vector<Vec3>> faces;
};

// The wall's own motion, its pivot, and the axis its series reports the torque about.
void set_motion(WallDef& w, const MotionSpec& m) {
    w.motion = m.motion;
    w.pivot = m.pivot;
    w.axis = m.motion.rotation_axis();
}

// Wall, body, group and stage names head series.csv's columns and fill its stage column: a
// comma, a double quote or a control character (a newline) would change a row's field count,
// so they are refused (docs/scenario.md, "Names").
void check_column_name(TomlReader& r, const std::string& key, const std::string& name) {
    const auto bad = std::find_if(name.begin(), name.end(), [](char c) {
        const auto u = static_cast<unsigned char>(c);
        return c == ',' || c == '"' || u < 0x20 || u == 0x7f;
    });
    if (name.empty()) r.fail(key, "a name must not be empty");
    if (bad != name.end())
        r.fail(key, fmt::format("'{}' holds {}: names appear in series.csv, whose fields must not hold a comma, a "
                                "double quote or a control character",
                                clipped(name),
                                *bad == ',' ? "a comma" : *bad == '"' ? "a double quote" : "a control character"));
}

void read_walls(std::vector<TomlReader> entries, Scenario& s) {
    std::set<std::string> names;
    std::map<std::string, Body> bodies;
    for (std::size_t k = 0; k < entries.size(); ++k) {
        auto& r = entries[k];
        const auto name = r.string("name", std::nullopt);
        check_column_name(r, "name", name);
        if (!names.insert(name).second) r.fail("name", fmt::format("two walls are named '{}'", name));
        const auto type = r.string("type", std::nullopt, {"plane", "rectangle", "polygon", "stl"});
        const int mat = material_index(s, r, "material");
        const std::optional<std::string> body = r.has("body") ? std::optional(r.string("body", std::nullopt)) : std::nullopt;
        if (body) check_column_name(r, "body", *body);
        if (body && type == "plane") r.fail("body", "a plane cannot be part of a body (only rectangle, polygon and stl walls)");
        WallDef made;
        std::vector<std::vector<Vec3>> faces;
        if (type == "plane") {
            if (r.has("coefficients")) {
                const auto c = r.number_list("coefficients");
                if (c.size() != 4) r.fail("coefficients", "expected [A, B, C, D] of A x + B y + C z + D = 0");
                made = WallDef::plane(c[0], c[1], c[2], c[3], mat);
            } else {
                made = WallDef::plane_through(r.vec3("point", std::nullopt), r.vec3("normal", std::nullopt), mat);
            }
        } else if (type == "rectangle" || type == "polygon") {
            made = type == "rectangle" ? read_rectangle(r, mat) : WallDef::polygon(r.vec3_list("vertices"), mat);
            if (auto err = validate(made); !err.empty()) r.fail("type", err);
            if (body) faces.push_back(made.vertices);
        } else {
            const auto path = resolve_path(s.file, r.string("file", std::nullopt));
            const double scale = r.number("scale", 1.0, Range::positive());
            const Vec3 offset = r.vec3("offset", Vec3{});
            try {
                StlMesh mesh = read_stl(path);
                if (body) faces = mesh_polygons(mesh, name, scale, offset);
                else made = mesh_to_wall(std::move(mesh), mat, name, scale, offset);
            } catch (const std::exception& e) {
                r.fail("file", e.what());
            }
        }
        const MotionSpec motion = read_motion(r.optional_table("motion"));
        r.finish();
        // a plane is infinite: one whose normal has a component along a periodic axis cuts
        // through every image of the period, and its contacts would meet particles from the
        // far side of it across the seam
        if (type == "plane")
            for (int a = 0; a < 3; ++a)
                if (s.world.periodic[a] && made.normal[a] != 0.0)
                    r.fail(type == "plane" && r.has("coefficients") ? "coefficients" : "normal",
                           fmt::format("plane '{}' crosses the periodic axis {} (its normal has a {} component): a "
                                       "plane may only bound a periodic domain along another axis (a floor, a lid)",
                                       clipped(name), "xyz"[a], "xyz"[a]));
        if (!body) {
            made.name = name;
            set_motion(made, motion);
            if (auto err = validate(made); !err.empty()) r.fail("type", err);
            s.walls.push_back(std::move(made));
            continue;
        }
        auto [it, fresh] = bodies.try_emplace(*body);
        Body& b = it->second;
        if (fresh) {
            b = Body{s.walls.size(), k, name, mat, motion, {}};
            s.walls.emplace_back();  // filled below, once all its faces are read
        } else {
            if (mat != b.material)
                r.fail("material", fmt::format("the walls of body '{}' must have one material ('{}' has another)", *body,
                                               b.first));
            if (!(motion == b.motion))
                r.fail("motion", fmt::format("the walls of body '{}' must have one motion ('{}' has another)", *body,
                                             b.first));
        }
        for (auto& f : faces) b.faces.push_back(std::move(f));
    }
    for (auto& [body, b] : bodies) {
        if (names.count(body))
            entries[b.entry].fail("body", fmt::format("body '{}' has the name of a wall; it is a wall itself, so it "
                                                      "needs a name of its own",
                                                      body));
        WallDef w;
        try {
            w = WallDef::from_mesh(Mesh::from_polygons(b.faces), b.material);
        } catch (const std::invalid_argument& e) {
            entries[b.entry].fail("body", fmt::format("body '{}': {}", body, e.what()));
        }
        w.name = body;
        set_motion(w, b.motion);
        s.walls[b.slot] = std::move(w);
    }
}

// Wall names as stages, groups and place_on_bed refer to them (a body is one wall, by its name).
bool wall_exists(const Scenario& s, const std::string& name) {
    for (const auto& w : s.walls)
        if (w.name == name) return true;
    return false;
}

// The names a scenario's walls answer to, once each.
std::vector<std::string> wall_names(const Scenario& s) {
    std::vector<std::string> names;
    for (const auto& w : s.walls)
        if (std::find(names.begin(), names.end(), w.name) == names.end()) names.push_back(w.name);
    return names;
}

// Refuses, at `key` of r, a reference to a wall the scenario does not define.
void require_wall(const TomlReader& r, std::string_view key, const std::string& name, const Scenario& s) {
    if (wall_exists(s, name)) return;
    const auto guess = closest_match(name, wall_names(s));
    r.fail(key, fmt::format("no wall named '{}'{}", clipped(name),
                            guess.empty() ? " (define it in a [[walls]] entry)" : fmt::format(" (did you mean '{}'?)", guess)));
}

// A stage's [[stages.insert]] entry: particles poured from a region at a rate (sim/inserter.hpp).
InsertSpec read_insert(TomlReader& r, const Scenario& s, const StageSpec& st, const GenerationLimits& limits) {
    InsertSpec in;
    in.material = material_index(s, r, "material");
    const MaterialDef& mat = s.materials[static_cast<std::size_t>(in.material)];
    in.density = mat.density;
    if (!(in.density > 0))
        r.fail("material", fmt::format("material '{}' has no density: poured particles need one (kg/m^3)", clipped(mat.name)));
    in.radius = read_radius(r);
    read_region(r, in.region_min, in.region_max);
    const double diameter = 2 * in.radius.largest();
    for (int a = 0; a < 3; ++a)
        if (!(in.region_max[a] - in.region_min[a] > diameter))
            r.fail("region", fmt::format("is {:.4g} m wide along {}: it must be wider than the largest diameter "
                                         "({:.4g} m), since every poured sphere lies inside it",
                                         in.region_max[a] - in.region_min[a], "xyz"[a], diameter));
    const WorldConfig& w = s.world;
    if (w.domain_min.x < w.domain_max.x && w.domain_min.y < w.domain_max.y && w.domain_min.z < w.domain_max.z)
        for (int a = 0; a < 3; ++a)
            if (in.region_min[a] < w.domain_min[a] || in.region_max[a] > w.domain_max[a])
                r.fail("region", fmt::format("reaches beyond simulation.domain along {}: a particle poured there "
                                             "would leave the domain at once", "xyz"[a]));
    const auto count_rate = r.optional_number("count_per_second", Range::positive(), "1/s");
    const auto mass_rate = r.optional_number("mass_per_second", Range::positive(), "kg/s");
    if (count_rate && mass_rate) r.fail("mass_per_second", "give count_per_second or mass_per_second, not both");
    if (!count_rate && !mass_rate)
        r.fail("count_per_second", "is required (particles/s), or mass_per_second (kg/s) instead");
    in.count_rate = count_rate.value_or(0.0);
    in.mass_rate = mass_rate.value_or(0.0);
    in.max_count = static_cast<std::uint64_t>(
        r.integer("count", 0, 0, static_cast<std::int64_t>(limits.max_particles)));
    in.max_mass = r.number("mass", 0.0, Range::non_negative(), "kg");
    in.velocity = r.vec3("velocity", Vec3{});
    in.velocity_jitter = r.number("velocity_jitter", 0.0, Range::non_negative(), "m/s");
    in.seed = static_cast<std::uint64_t>(r.integer("seed", static_cast<std::int64_t>(s.seed), 0,
                                                   std::numeric_limits<std::int64_t>::max()));
    in.attempts = static_cast<std::uint64_t>(r.integer("attempts", 100, 1, 1'000'000));
    // what the pour could add at most, bounded like the generators (GenerationLimits)
    const double rmin = in.radius.smallest();
    const double smallest_mass = in.density * 4.0 / 3.0 * M_PI * rmin * rmin * rmin;
    double most = count_rate ? in.count_rate * st.duration : in.mass_rate * st.duration / smallest_mass;
    if (in.max_count > 0) most = std::min(most, static_cast<double>(in.max_count));
    if (in.max_mass > 0) most = std::min(most, in.max_mass / smallest_mass);
    if (!(most <= static_cast<double>(limits.max_particles)))
        r.fail(count_rate ? "count_per_second" : "mass_per_second",
               fmt::format("would pour up to {:.3g} particles during the stage, more than the {} a scenario may "
                           "create (set count or mass, or a lower rate)", most, limits.max_particles));
    r.finish();
    return in;
}

void read_stages(std::vector<TomlReader> entries, std::optional<double> default_duration, TomlReader& root,
                 Scenario& s, const GenerationLimits& limits) {
    for (auto& r : entries) {
        StageSpec st;
        st.name = r.string("name", fmt::format("stage{}", s.stages.size() + 1));
        check_column_name(r, "name", st.name);
        // --set stages.NAME.KEY and the progress lines name a stage: two of one name are ambiguous
        for (const auto& earlier : s.stages)
            if (earlier.name == st.name) r.fail("name", fmt::format("two stages are named '{}'", st.name));
        st.duration = r.number("duration", 0.0, Range::non_negative(), "s");
        st.kinetic_energy_below = r.optional_number("stop_kinetic_energy_below", Range::positive(), "J");
        st.min_duration = r.number("min_duration", 0.0, Range::non_negative(), "s");
        if (st.duration <= 0 && !st.kinetic_energy_below)
            r.fail("duration", "a stage needs a duration (s) or stop_kinetic_energy_below (J) with a duration as its limit");
        if (st.kinetic_energy_below && st.duration <= 0)
            r.fail("duration", "is required with stop_kinetic_energy_below: it bounds the stage if the energy never drops");
        st.dt = r.optional_number("dt", Range::positive(), "s");
        st.drag = r.number("drag", 0.0, Range::non_negative(), "1/s");
        st.stiffness_cap = r.optional_number("stiffness_cap", Range::positive(), "Pa");
        st.stiffness_cap_G = r.optional_number("stiffness_cap_G", Range::positive(), "Pa");
        if (st.stiffness_cap_G && !st.stiffness_cap) r.fail("stiffness_cap_G", "needs stiffness_cap (the cap on E) too");
        st.stiffness_ramp = r.boolean("stiffness_ramp", false);
        st.output_interval = r.optional_number("output_interval", Range::positive(), "s");
        if (r.has("frame_at_end")) st.frame_at_end = r.boolean("frame_at_end", std::nullopt);
        if (auto walls = r.optional_table("walls")) {
            for (const auto& wname : walls->keys()) {
                require_wall(*walls, wname, wname, s);
                auto w = walls->table(wname);
                if (w.keys().empty())
                    w.fail("velocity", "is required: give the wall's motion during the stage (velocity, "
                                       "angular_velocity, or a sine or a table of either)");
                const WallMotion m = read_motion(w, true).motion;
                // one axis per wall: its series reports the torque about it (its `motion`'s axis,
                // else the first stage's that turns it)
                if (m.rotates())
                    for (auto& def : s.walls) {
                        if (def.name != wname) continue;
                        const Vec3 axis = m.rotation_axis();
                        if (def.axis == Vec3{}) def.axis = axis;
                        else if (norm(cross(def.axis, axis)) > 1e-9)
                            w.fail(m.rotation.kind == RateProfile::Kind::constant
                                       ? "angular_velocity"
                                       : (m.rotation.kind == RateProfile::Kind::sine ? "angular_sine"
                                                                                     : "angular_velocity_table"),
                                   fmt::format("turns wall '{}' about [{:.6g}, {:.6g}, {:.6g}], but it turns about "
                                               "[{:.6g}, {:.6g}, {:.6g}] elsewhere: a wall turns about one axis "
                                               "direction (its series reports the torque about it)",
                                               wname, axis.x, axis.y, axis.z, def.axis.x, def.axis.y, def.axis.z));
                    }
                st.wall_motion[wname] = m;
            }
            walls->finish();
        }
        if (auto place = r.optional_table("place_on_bed")) {
            st.place_on_bed = place->string_list("walls", std::nullopt);
            for (const auto& wname : st.place_on_bed) require_wall(*place, "walls", wname, s);
            st.place_gap = place->number("gap", 0.0, Range::non_negative(), "m");
            place->finish();
        }
        for (auto& e : r.table_array("insert")) st.insert.push_back(read_insert(e, s, st, limits));
        r.finish();
        s.stages.push_back(st);
    }
    if (s.stages.empty()) {
        if (!default_duration)
            root.fail("stages", "define at least one [[stages]] entry, or simulation.duration for a single stage");
        StageSpec st;
        st.name = "run";
        st.duration = *default_duration;
        s.stages.push_back(st);
    }
}

// output.track: integer ids, each once, each the id of a particle of the bed (its ids as
// ranges: Scenario::bed_ids, whatever share this rank holds).
void read_track(TomlReader& r, Scenario& s) {
    if (!r.has("track")) return;
    const auto values = r.number_list("track", Range::non_negative());
    for (std::size_t k = 0; k < values.size(); ++k) {
        if (!(std::floor(values[k]) == values[k] && values[k] < 9e18))
            r.fail("track", fmt::format("entry {}: expected an integer particle id >= 0, got {}", k, values[k]));
        s.output.track.push_back(static_cast<ParticleId>(values[k]));
    }
    std::vector<ParticleId> sorted = s.output.track;
    std::sort(sorted.begin(), sorted.end());
    if (const auto twin = std::adjacent_find(sorted.begin(), sorted.end()); twin != sorted.end())
        r.fail("track", fmt::format("particle id {} is given twice", *twin));
    const auto& ids = s.bed_ids;
    for (std::size_t k = 0; k < s.output.track.size(); ++k) {
        const ParticleId id = s.output.track[k];
        // the last range starting at or below id
        const auto it = std::upper_bound(ids.begin(), ids.end(), std::pair<ParticleId, ParticleId>{id, std::numeric_limits<ParticleId>::max()});
        if (it != ids.begin() && std::prev(it)->second >= id) continue;
        const ParticleId lo = ids.empty() ? 0 : ids.front().first, hi = ids.empty() ? -1 : ids.back().second;
        const bool dense = ids.size() == 1;
        const auto range = dense ? fmt::format("{} to {}", lo, hi) : fmt::format("between {} and {}, with gaps", lo, hi);
        r.fail("track", fmt::format("entry {}: no particle has id {} (the scenario's {} particle{} ids {})", k, id,
                                    s.bed_size, s.bed_size == 1 ? " has" : "s have", range));
    }
}

void read_output(std::optional<TomlReader> r, Scenario& s) {
    if (!r) return;
    s.output.vtk_interval = r->number("vtk_interval", 0.0, Range::non_negative(), "s; 0: first and last frame");
    s.output.series_interval = r->number("series_interval", 0.0, Range::non_negative(), "s; 0: every 100 steps");
    s.output.contacts = r->boolean("contacts", false);
    s.output.energy_budget = r->boolean("energy_budget", false);
    s.output.frame_at_stage_end = r->boolean("frame_at_stage_end", false);
    s.world.energy_budget = s.output.energy_budget;
    if (s.world.energy_budget)
        if (auto err = energy_budget_refusal(s.world.law); !err.empty()) r->fail("energy_budget", err);
    read_track(*r, s);
    // planes that count the particles crossing them (an outlet's discharge as a mass flow)
    if (auto counters = r->optional_table("counters")) {
        for (const auto& name : counters->keys()) {
            check_column_name(*counters, name, name);
            auto c = counters->table(name);
            OutputSpec::PlaneCounter pc{name, c.vec3("point", std::nullopt), c.vec3("normal", std::nullopt)};
            const double n = norm(pc.normal);
            if (!(n > 0)) c.fail("normal", "expected a nonzero vector: the direction counted as crossing");
            pc.normal = pc.normal * (1.0 / n);
            c.finish();
            s.output.counters.push_back(pc);
        }
        counters->finish();
    }
    if (auto groups = r->optional_table("groups")) {
        const auto walls = wall_names(s);
        for (const auto& g : groups->keys()) {
            check_column_name(*groups, g, g);
            // a group's series columns are NAME_fx ..: a wall's name would give two columns alike
            if (std::find(walls.begin(), walls.end(), g) != walls.end())
                groups->fail(g, fmt::format("a wall is named '{}' too: a group needs a name of its own (its "
                                            "force columns are {}_fx ... like a wall's)", clipped(g), clipped(g)));
            auto members = groups->string_list(g, std::nullopt);
            if (members.empty()) groups->fail(g, "expected at least one wall name");
            for (std::size_t k = 0; k < members.size(); ++k) {
                require_wall(*groups, g, members[k], s);
                for (std::size_t j = 0; j < k; ++j)
                    if (members[j] == members[k])
                        groups->fail(g, fmt::format("names wall '{}' twice: its force would be counted twice",
                                                    clipped(members[k])));
            }
            s.output.wall_groups[g] = members;
        }
        groups->finish();
    }
    r->finish();
}

// A check that saw only this rank's share of the bed: the lowest rank that failed tells the
// others, and every rank throws its error (one message, exit 2, no rank left waiting).
void agree_on(const Comm& comm, const std::optional<ScenarioError>& mine) {
    const int who = comm.first_with(mine.has_value());
    if (who < 0) return;
    std::string file = mine ? mine->file() : "", key = mine ? mine->key() : "", message = mine ? mine->message() : "";
    std::string line = mine ? std::to_string(mine->line()) : "";
    for (std::string* t : {&file, &key, &message, &line}) comm.broadcast(*t, who);
    throw ScenarioError(file, std::stoi(line), key, message);
}

Scenario parse_table(toml::table& root, const std::string& name, const GenerationLimits& limits, const Comm& comm) {
    Scenario s;
    s.file = name;
    auto file = std::make_shared<const std::string>(name);
    toml::table resolved;
    TomlReader r(root, "", file, &resolved);
    auto sim = r.table("simulation");
    const auto duration = sim.optional_number("duration", Range::positive(), "s");
    read_simulation(std::move(sim), s);
    read_contact(r.optional_table("contact"), s);
    read_materials(r.table("materials"), s);
    // a cohesive or plastic law refuses a restitution given in the materials, known only now (and
    // a build of the paper's laws only, the calibrated damping e selects): named at [contact]'s
    // key where the table is there, else at the materials
    if (auto err = validate(s.world.law); !err.empty()) {
        if (auto contact = r.optional_table("contact"))
            contact->fail(s.world.law.cohesion != CohesionModel::none ? "cohesion" : "normal", err);
        r.table("materials").fail("", err);
    }
    Rng rng(s.seed);
    s.world.comm = comm;
    std::vector<bool> explicit_source;
    std::vector<std::size_t> bed_index;
    BedBuilder bed(s, comm, explicit_source, bed_index, limits);
    read_particles(r.table_array("particles"), s, rng, bed);
    bed.finish(r);
    read_walls(r.table_array("walls"), s);
    read_stages(r.table_array("stages"), duration, r, s, limits);
    // a world may start empty when a stage pours particles into it
    if (s.bed_size == 0 && std::none_of(s.stages.begin(), s.stages.end(), [](const StageSpec& st) { return !st.insert.empty(); }))
        r.fail("particles", "define at least one [[particles]] entry (or pour them in: a stage's [[stages.insert]])");
    read_output(r.optional_table("output"), s);
    r.finish();
    std::ostringstream resolved_text;
    resolved_text << toml::toml_formatter{resolved};
    s.resolved = resolved_text.str();

    // explicitly placed particles must not overlap one another: a world of them alone (as
    // distributed as the run, each rank holding its share) finds their contacts
    std::optional<ScenarioError> overlap;
    // by: the overlap, or 0 for two at the same position
    const auto refuse_pair = [&](ParticleId a, ParticleId b, double by) {
        overlap.emplace(name, 0, "particles",
                        fmt::format("particles {} and {} {}: explicitly placed particles must not overlap (a bed "
                                    "saved from a run: set allow_overlap = true on its [[particles]] entry)",
                                    a, b, by > 0 ? fmt::format("overlap by {:.3g} m", by) : "are at the same position"));
    };
    std::uint64_t placed = 0;
    for (bool e : explicit_source) placed += e;
    {
        // first the cells that hold more spheres than fit (this rank's share): a check by the
        // world's lists below would list every pair of a crowd at one point (N^2 / 2)
        std::vector<Vec3> x;
        std::vector<double> r;
        std::vector<std::size_t> index;
        for (std::size_t k = 0; k < s.particles.size(); ++k) {
            if (!explicit_source[k]) continue;
            x.push_back(s.particles[k].position);
            r.push_back(s.particles[k].radius);
            index.push_back(k);
        }
        if (const auto pair = crowded_cell_overlap(x, r, 1e-9)) {
            const auto [a, b] = *pair;
            const double d = std::sqrt(norm2(x[a] - x[b]));
            refuse_pair(static_cast<ParticleId>(bed_index[index[a]]), static_cast<ParticleId>(bed_index[index[b]]),
                        d > 0 ? r[a] + r[b] - d : 0.0);
        }
        agree_on(comm, overlap);
    }
    if (comm.sum(placed) > 1) {
        WorldConfig cfg;
        cfg.law = s.world.law;  // the materials may give e, which only a law reading it accepts
        cfg.comm = comm;
        World probe(cfg);
        for (const auto& m : s.materials) probe.add_material(m);
        for (std::size_t k = 0; k < s.particles.size(); ++k) {
            if (!explicit_source[k]) continue;
            auto d = s.particles[k];
            d.id = static_cast<ParticleId>(bed_index[k]);
            d.mass = 1.0;
            probe.add_particle(d);
        }
        const ContactArrays contacts = probe.contacts();
        const ParticleStore& pp = probe.particles();
        for (std::size_t k = 0; k < contacts.size() && !overlap; ++k) {
            const std::size_t i = contacts.particle[k];
            const std::ptrdiff_t j = contacts.partner[k];
            if (j < 0 || contacts.overlap[k] <= 1e-9 * pp.radius[i]) continue;
            refuse_pair(pp.id[i], pp.id[static_cast<std::size_t>(j)], contacts.overlap[k]);
        }
        // a pair at zero distance is no contact (it has no normal), but the lists saw it
        if (!overlap)
            if (const auto pair = probe.coincident_pair()) refuse_pair(pair->first, pair->second, 0.0);
    }
    agree_on(comm, overlap);
    const auto line_at = [&](const char* path) {
        const toml::node* n = root.at_path(path).node();
        return n ? static_cast<int>(n->source().begin.line) : 0;
    };
    // the pours' regions: where particles appear that the bed does not hold yet (the grid of
    // ranks is chosen for the region the particles can reach)
    bool pours = false;
    for (const auto& st : s.stages)
        for (const auto& in : st.insert) {
            Vec3& lo = s.world.reach_min;
            Vec3& hi = s.world.reach_max;
            if (!pours) lo = in.region_min, hi = in.region_max;
            for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], in.region_min[a]), hi[a] = std::max(hi[a], in.region_max[a]);
            pours = true;
        }
    const auto& grid = s.world.rank_grid;
    if (grid[0] > 0 && comm.distributed() && grid[0] * grid[1] * grid[2] != comm.size())
        throw ScenarioError(name, line_at("simulation.ranks"), "simulation.ranks",
                            fmt::format("[{}, {}, {}] is {} ranks; this run has {} (mpirun -np)", grid[0], grid[1],
                                        grid[2], grid[0] * grid[1] * grid[2], comm.size()));
    // a skin far beyond the spheres lists every pair within it: (2 R + skin)^3 / (2 R)^3 times
    // the contacts (1e300 made the whole bed one cell and the list N^2 / 2 pairs)
    double r_max = 0;
    for (const auto& d : s.particles) r_max = std::max(r_max, d.radius);
    for (const auto& st : s.stages)
        for (const auto& in : st.insert) r_max = std::max(r_max, in.radius.largest());
    r_max = comm.max(r_max);
    if (r_max > 0 && s.world.skin > 10.0 * r_max)
        throw ScenarioError(name, line_at("simulation.skin"), "simulation.skin",
                            fmt::format("{:.4g} m is more than 10 x the largest radius ({:.4g} m): the neighbour "
                                        "lists would hold every pair that close; a skin of 0.1-0.5 x the radius is "
                                        "usual (a negative skin: 0.3 x the smallest radius)",
                                        s.world.skin, r_max));
    return s;
}

}  // namespace

Scenario parse_scenario(std::string_view text, const std::string& name, const std::vector<std::string>& overrides,
                        const GenerationLimits& limits, const Comm& comm) {
    toml::table root;
    try {
        root = toml::parse(text, name);
    } catch (const toml::parse_error& e) {
        throw ScenarioError(name, static_cast<int>(e.source().begin.line), "",
                            fmt::format("TOML syntax error: {}", clipped(e.description(), 300)));
    }
    for (const auto& o : overrides) apply_override(root, o);
    return parse_table(root, name, limits, comm);
}

Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides, const Comm& comm) {
    std::string text;
    try {
        text = read_regular_file(path, kMaxScenarioBytes);
    } catch (const InputFileError& e) {
        throw ScenarioError(path, 0, "", fmt::format("{} (a scenario must be a regular TOML file of at most {})",
                                                     e.reason(), describe_size(kMaxScenarioBytes)));
    }
    return parse_scenario(text, path, overrides, {}, comm);
}

std::unique_ptr<World> build_world(const Scenario& s) {
    auto world = std::make_unique<World>(s.world);
    for (const auto& m : s.materials) world->add_material(m);
    try {
        for (const auto& w : s.walls) world->add_wall(w);
    } catch (const std::invalid_argument& e) {
        throw ScenarioError(s.file, 0, "walls", e.what());
    }
    // what the world refuses (a material without density for a particle without mass, a
    // repeated id) is an error in this scenario file; each rank checks its share
    std::optional<ScenarioError> error;
    try {
        world->add_particles(s.particles);
        // particles must start inside the walls: clear of them, or, from a saved bed
        // (allow_overlap), at least with their centres inside
        const auto& p = world->particles();
        for (const auto& w : world->walls())
            for (std::size_t i = 0; i < p.size(); ++i) {
                const double d = w.proximity(p.position[i]).distance;
                const bool allowed = i < s.overlap_allowed.size() && s.overlap_allowed[i];
                if (allowed ? !(d > 0) : d < p.radius[i] * (1 - 1e-9))
                    throw ScenarioError(
                        s.file, 0, "particles",
                        fmt::format("particle id {} at ({:.6g}, {:.6g}, {:.6g}) with radius {:.4g} m starts "
                                    "{} wall '{}' (distance {:.4g} m): particles must start clear of the walls",
                                    p.id[i], p.position[i].x, p.position[i].y, p.position[i].z, p.radius[i],
                                    d < 0 ? "beyond" : "overlapping", clipped(w.name()), d));
            }
    } catch (const std::invalid_argument& e) {
        error.emplace(s.file, 0, "particles", e.what());
    } catch (const ScenarioError& e) {
        error = e;
    }
    agree_on(s.world.comm, error);
    return world;
}

}  // namespace demmat::io
