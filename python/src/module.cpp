// The demmat Python module (docs/python.md): scenarios, whole runs as `demmat run` makes them,
// worlds driven step by step, and the particle state as NumPy views of the engine's arrays.
//
// Rules kept here:
//  - the engine owns every rule: scenarios go through io::parse_scenario (a dict is written as
//    TOML text first, so it meets the same validation and messages), the time step through
//    run::resolve_time_step and run::assess, whole runs through run::run_scenario;
//  - the GIL is released while the engine computes; a long step(n) or stage run takes it back
//    every twentieth of a second to let Python see Ctrl-C (PyErr_CheckSignals), and a run() in
//    the main thread takes SIGINT and SIGTERM itself, as the command line does, and stops
//    cleanly with its checkpoint (demmat.run then raises KeyboardInterrupt, or ends the script
//    for SIGTERM);
//  - views are made on every access (a property) and never reach freed memory: while one is
//    alive (a slice or np.asarray of it counts), a call that could move the arrays (adding
//    particles, a pour, any step of a world with ghosts) raises BufferError, as bytearray does
//    while exported. Writable views are those the engine reads fresh each step (velocities,
//    angular velocities); the rest are read-only (a position moved by hand would bypass the
//    neighbour lists' displacement check unless state_changed() is called; mass and radius feed
//    cached constants);
//  - every number Python hands the engine is checked finite, the argument named; thread counts
//    are bounded as the command line bounds them.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <memory>
#include <sstream>
#include <thread>
#include <unordered_map>
#include <unordered_set>
#include <toml++/toml.h>

#include "demmat/io/checkpoint.hpp"
#include "demmat/io/scenario.hpp"
#include "demmat/model/law_registry.hpp"
#include "demmat/parallel/comm.hpp"
#include "demmat/run/assessment.hpp"
#include "demmat/run/driver.hpp"
#include "demmat/sim/observables.hpp"
#include "demmat/sim/stage_runner.hpp"
#include "demmat/sim/world.hpp"

namespace py = pybind11;
using namespace demmat;

static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 must be three packed doubles for the (N, 3) views");

namespace {

struct RunFailure : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// ---- dict -> TOML text ------------------------------------------------------------------

// The dicts and lists being written, outermost first: a scenario is a tree, so a container met
// again on its own path (a dict holding itself) or a path deeper than any scenario needs is
// refused before the recursion could exhaust the C stack.
class OpenContainers {
public:
    static constexpr std::size_t kMostNested = 64;

    class Entered {
    public:
        Entered(OpenContainers& open, const py::handle& container, const std::string& where) : open_(open) {
            const std::string at = where.empty() ? "scenario" : where;
            if (open.path_.size() >= kMostNested)
                throw py::value_error(at.substr(0, 200) + ": nested more than " + std::to_string(kMostNested) +
                                      " deep (a scenario's tables and lists nest a few levels)");
            if (std::find(open.path_.begin(), open.path_.end(), container.ptr()) != open.path_.end())
                throw py::value_error(at + ": contains itself (a scenario is a tree of dicts and lists)");
            open.path_.push_back(container.ptr());
        }
        ~Entered() { open_.path_.pop_back(); }
        Entered(const Entered&) = delete;
        Entered& operator=(const Entered&) = delete;

    private:
        OpenContainers& open_;
    };

private:
    std::vector<const PyObject*> path_;
};

toml::array to_toml_array(const py::sequence& seq, const std::string& where, OpenContainers& open);

toml::table to_toml_table(const py::dict& d, const std::string& where, OpenContainers& open);

template <class Put>
void put_value(const py::handle& v, const std::string& where, OpenContainers& open, Put&& put) {
    if (py::isinstance<py::bool_>(v)) put(v.cast<bool>());
    else if (py::isinstance<py::int_>(v)) put(v.cast<std::int64_t>());
    else if (py::isinstance<py::float_>(v)) put(v.cast<double>());
    else if (py::isinstance<py::str>(v)) put(v.cast<std::string>());
    else if (py::isinstance<py::dict>(v)) put(to_toml_table(v.cast<py::dict>(), where, open));
    else if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v)) put(to_toml_array(v.cast<py::sequence>(), where, open));
    else if (py::hasattr(v, "tolist")) put_value(v.attr("tolist")(), where, open, put);  // NumPy arrays and scalars
    else throw py::type_error(where + ": cannot be written as TOML: " + std::string(py::repr(v)));
}

toml::table to_toml_table(const py::dict& d, const std::string& where, OpenContainers& open) {
    const OpenContainers::Entered entered(open, d, where);
    toml::table t;
    for (auto item : d) {
        if (!py::isinstance<py::str>(item.first))
            throw py::type_error(where + ": keys must be strings, got " + std::string(py::repr(item.first)));
        const std::string key = item.first.cast<std::string>();
        put_value(item.second, where.empty() ? key : where + "." + key, open,
                  [&](auto&& x) { t.insert_or_assign(key, std::forward<decltype(x)>(x)); });
    }
    return t;
}

toml::array to_toml_array(const py::sequence& seq, const std::string& where, OpenContainers& open) {
    const OpenContainers::Entered entered(open, seq, where);
    toml::array a;
    std::size_t k = 0;
    for (auto v : seq)
        put_value(v, where + "." + std::to_string(k++), open, [&](auto&& x) { a.push_back(std::forward<decltype(x)>(x)); });
    return a;
}

std::string dict_to_toml(const py::dict& d) {
    OpenContainers open;
    std::ostringstream text;
    text << toml::toml_formatter{to_toml_table(d, "", open)};
    return text.str();
}

// ---- scenarios --------------------------------------------------------------------------

struct PyScenario {
    io::Scenario scenario;
    std::string source_text;  // the file's or the dict's TOML, for run()
};

py::dict assessment_dict(World& world, const io::Scenario& s) {
    const run::RunAssessment a = run::assess(world, s);
    py::dict d;
    d["particles"] = world.particle_count();
    d["walls"] = world.walls().size();
    d["total_mass_kg"] = a.total_mass;
    d["dt_s"] = a.dt;
    d["stiffest_pair"] = a.advice.stiffest_pair;
    d["collision_time_s"] = a.advice.collision_time;
    d["critical_step_s"] = a.advice.critical_step;
    d["rayleigh_step_s"] = a.advice.rayleigh_step;
    d["recommended_dt_s"] = a.advice.recommended();
    d["estimated_steps"] = a.estimated_steps;
    d["memory_bytes"] = a.memory_bytes;
    d["warnings"] = a.warnings;
    d["refusals"] = a.refusals;
    d["report"] = run::check_report(world, s, a);
    return d;
}

// ---- views ------------------------------------------------------------------------------

// The views of each world's arrays that are alive. The engine's World has no room for the
// count, nor pybind11's wrapper of it, so it is kept here, keyed by the world; it is touched with
// the GIL held only, and an entry goes with its world's last view (a view keeps its world alive,
// so no entry outlives the world it counts).
std::unordered_map<const World*, std::size_t>& live_views() {
    // never destroyed: a view that Python frees late in its shutdown still finds it
    static auto* counts = new std::unordered_map<const World*, std::size_t>;
    return *counts;
}

// The base object of a view: it keeps the world alive and counted as viewed for as long as
// anything made from the view (a slice, np.asarray, a memoryview) exists.
class ViewGuard {
public:
    explicit ViewGuard(py::object world) : world_object_(std::move(world)), world_(&world_object_.cast<const World&>()) {
        ++live_views()[world_];
    }
    ~ViewGuard() {
        if (--live_views()[world_] == 0) live_views().erase(world_);
    }
    ViewGuard(const ViewGuard&) = delete;
    ViewGuard& operator=(const ViewGuard&) = delete;

    static py::capsule for_world(py::object world) {
        return py::capsule(new ViewGuard(std::move(world)), [](void* guard) { delete static_cast<ViewGuard*>(guard); });
    }

private:
    py::object world_object_;
    const World* world_;
};

// Whether the world's steps may move its arrays: ghosts (periodic images, another rank's
// particles) are appended behind the owned particles at every rebuild, and migration under
// mpirun brings particles in.
bool steps_may_move_arrays(const World& w) {
    const auto& periodic = w.config().periodic;
    return w.halo() != nullptr || w.comm().distributed() || periodic[0] || periodic[1] || periodic[2];
}

bool stages_pour(const io::Scenario& s) {
    return std::any_of(s.stages.begin(), s.stages.end(), [](const StageSpec& st) { return !st.insert.empty(); });
}

std::string views_alive_message(const World& w, const std::string& call) {
    const auto live = live_views().find(&w);
    const std::size_t n = live == live_views().end() ? 0 : live->second;
    return call + " could move the particle arrays, and " + std::to_string(n) + (n == 1 ? " view" : " views") +
           " of them (world.positions and the like, or slices of them) " + (n == 1 ? "is" : "are") +
           " alive: del them, or keep copies (world.positions.copy()), first";
}

bool has_live_views(const World& w) { return live_views().count(&w) != 0; }

// Refuses a call that could reallocate the arrays while views of them are alive (BufferError,
// as bytearray refuses to resize while exported): a view must never reach freed memory.
void refuse_while_viewed(const World& w, const std::string& call) {
    if (has_live_views(w)) throw py::buffer_error(views_alive_message(w, call));
}

py::array vec3_view(std::vector<Vec3>& v, std::size_t n, py::object world, bool writable) {
    py::array a(py::dtype::of<double>(), {n, std::size_t{3}}, {sizeof(Vec3), sizeof(double)},
                n ? &v[0].x : nullptr, ViewGuard::for_world(std::move(world)));
    if (!writable) a.attr("flags").attr("writeable") = false;
    return a;
}

template <class T>
py::array scalar_view(std::vector<T>& v, std::size_t n, py::object world, bool writable) {
    py::array a(py::dtype::of<T>(), {n}, {sizeof(T)}, n ? v.data() : nullptr, ViewGuard::for_world(std::move(world)));
    if (!writable) a.attr("flags").attr("writeable") = false;
    return a;
}

// ---- numbers from Python ----------------------------------------------------------------

double finite_number(const py::handle& v, const std::string& name) {
    double x = 0;
    try {
        if (py::isinstance<py::str>(v) || py::isinstance<py::bool_>(v)) throw py::cast_error();
        x = v.cast<double>();
    } catch (const py::cast_error&) {
        throw py::type_error(name + ": expected a number, got " + std::string(py::repr(v)));
    }
    if (!std::isfinite(x)) throw py::value_error(name + ": expected a finite number, got " + std::string(py::repr(v)));
    return x;
}

Vec3 vec3_of(const py::handle& v, const std::string& name) {
    std::vector<double> t;
    try {
        if (py::isinstance<py::str>(v)) throw py::cast_error();
        t = v.cast<std::vector<double>>();
    } catch (const py::cast_error&) {
        throw py::type_error(name + ": expected three numbers (x, y, z), got " + std::string(py::repr(v)));
    }
    if (t.size() != 3)
        throw py::value_error(name + ": expected three numbers (x, y, z), got " + std::to_string(t.size()));
    if (!std::all_of(t.begin(), t.end(), [](double x) { return std::isfinite(x); }))
        throw py::value_error(name + ": expected finite numbers, got " + std::string(py::repr(v)));
    return {t[0], t[1], t[2]};
}

// The command line's bound (app/main.cpp, thread_count): 0 (one thread) to 4 x the hardware
// threads; far more made OpenMP fail to start its threads and crash.
int checked_threads(int threads) {
    const unsigned hardware = std::max(1u, std::thread::hardware_concurrency());
    const long most = 4L * hardware;
    if (threads < 0 || threads > most)
        throw py::value_error("threads: expected a whole number from 0 to " + std::to_string(most) + " (4 x the " +
                              std::to_string(hardware) + " hardware threads of this machine), got " +
                              std::to_string(threads));
    return threads;
}

// ---- Ctrl-C while the engine computes -----------------------------------------------------

// Python's signal handlers run (PyErr_CheckSignals) and whether one raised; distributed, every
// rank stops when any one's did, the others with KeyboardInterrupt, so that none is left
// waiting in the next step's exchange.
bool interrupted(const World& w) {
    const bool mine = PyErr_CheckSignals() != 0;
    const bool any = w.comm().distributed() ? w.comm().any(mine) : mine;
    if (any && !mine) PyErr_SetNone(PyExc_KeyboardInterrupt);
    return any;
}

// World.step(n): chunks of about a twentieth of a second of wall time run with the GIL released,
// Ctrl-C seen between them, so that it stops a step(n) within a tenth of a second whatever the
// bed's size (fixed chunks of 2000 steps took 2 s at 20,000 spheres). A chunk is sized from the
// last one's time per step, at most twice the last (a first step that builds the lists is slow);
// distributed, every rank takes the smallest rank's size, so that all check at the same step.
void step_in_chunks(World& w, std::uint64_t steps) {
    constexpr double kChunkSeconds = 0.05;
    std::uint64_t chunk = 1;
    for (std::uint64_t done = 0; done < steps;) {
        const std::uint64_t n = std::min(chunk, steps - done);
        const auto start = std::chrono::steady_clock::now();
        {
            py::gil_scoped_release release;
            w.run(n);
        }
        done += n;
        if (interrupted(w)) throw py::error_already_set();
        const double per_step =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() / static_cast<double>(n);
        double next = std::clamp(kChunkSeconds / std::max(per_step, 1e-9), 1.0, 2.0 * static_cast<double>(n));
        if (w.comm().distributed()) next = -w.comm().max(-next);
        chunk = static_cast<std::uint64_t>(next);
    }
}

// Stage runs from Python: a callback every N steps (it may stop the run by returning False),
// Ctrl-C seen every twentieth of a second (distributed: every 2000 steps, at the same step on
// every rank), and a view kept from the callback stops a run that could move the arrays.
class PyObserver final : public StageObserver {
public:
    PyObserver(py::object callback, std::uint64_t every, bool may_move_arrays)
        : callback_(std::move(callback)), every_(every), may_move_arrays_(may_move_arrays) {}
    bool after_step(World& world, std::size_t, const StageSpec& st) override {
        const bool call = !callback_.is_none() && world.step_count() % every_ == 0;
        if (!call && !time_to_check_signals(world)) return true;
        py::gil_scoped_acquire gil;
        if (interrupted(world)) {
            stopped_by_python_ = true;
            return false;
        }
        if (call) {
            py::object r = callback_(st.name, world.time());
            bool kept = may_move_arrays_ && has_live_views(world);
            if (world.comm().distributed()) kept = world.comm().any(kept);
            if (kept) {
                kept_view_ = views_alive_message(world, "the next step of run_stages");
                return false;
            }
            if (!r.is_none() && !r.cast<bool>()) return false;
        }
        return true;
    }
    // Raises what stopped the run from Python: Ctrl-C's KeyboardInterrupt, or BufferError for a
    // view the callback kept.
    void raise_if_stopped() const {
        if (stopped_by_python_) throw py::error_already_set();
        if (!kept_view_.empty()) throw py::buffer_error(kept_view_);
    }

private:
    bool time_to_check_signals(const World& world) {
        if (world.comm().distributed()) return world.step_count() % 2000 == 0;
        const auto now = std::chrono::steady_clock::now();
        if (now - last_check_ < std::chrono::milliseconds(50)) return false;
        last_check_ = now;
        return true;
    }

    py::object callback_;
    std::uint64_t every_;
    bool may_move_arrays_;
    bool stopped_by_python_ = false;
    std::string kept_view_;
    std::chrono::steady_clock::time_point last_check_ = std::chrono::steady_clock::now();
};

py::list stage_records(const std::vector<StageRecord>& records) {
    py::list out;
    for (const auto& r : records) {
        py::dict d;
        d["name"] = r.name;
        d["start_s"] = r.start;
        d["end_s"] = r.end;
        d["steps"] = r.steps;
        d["ended_by"] = r.reason;
        out.append(d);
    }
    return out;
}

// Every current contact as columns (docs/python.md): ids of i and j (j < 0: -1 - wall index),
// the normal and tangential force on i, the overlap and the contact point.
py::dict contacts_of(World& world) {
    const ContactArrays c = world.contacts();
    const ParticleStore& p = world.particles();
    const auto n = static_cast<py::ssize_t>(c.size());
    py::array_t<std::int64_t> id_i(n), id_j(n);
    py::array_t<double> normal({n, py::ssize_t{3}}), tangential({n, py::ssize_t{3}}), point({n, py::ssize_t{3}});
    py::array_t<double> overlap(n);
    std::int64_t *ii = id_i.mutable_data(), *jj = id_j.mutable_data();
    double *fn = normal.mutable_data(), *ft = tangential.mutable_data(), *x = point.mutable_data();
    double* h = overlap.mutable_data();
    const auto put = [](double* rows, std::size_t k, const Vec3& v) {
        rows[3 * k] = v.x, rows[3 * k + 1] = v.y, rows[3 * k + 2] = v.z;
    };
    for (std::size_t k = 0; k < c.size(); ++k) {
        const std::ptrdiff_t j = c.partner[k];
        ii[k] = p.id[c.particle[k]];
        jj[k] = j >= 0 ? p.id[static_cast<std::size_t>(j)] : j;
        put(fn, k, c.normal_part(k));
        put(ft, k, c.tangential_part(k));
        put(x, k, c.point[k]);
        h[k] = c.overlap[k];
    }
    py::dict d;
    d["i"] = id_i;
    d["j"] = id_j;
    d["normal_force"] = normal;
    d["tangential_force"] = tangential;
    d["overlap"] = overlap;
    d["point"] = point;
    return d;
}

std::size_t wall_index(const World& world, const py::handle& which) {
    if (py::isinstance<py::int_>(which)) {
        const auto k = which.cast<std::size_t>();
        if (k >= world.walls().size()) throw py::index_error("no wall " + std::to_string(k));
        return k;
    }
    const auto name = which.cast<std::string>();
    for (std::size_t k = 0; k < world.walls().size(); ++k)
        if (world.walls()[k].name() == name) return k;
    std::string names;
    for (const auto& w : world.walls()) names += (names.empty() ? "" : ", ") + w.name();
    throw py::key_error("no wall named '" + name + "' (walls: " + names + ")");
}

int material_index(const World& world, const py::handle& which) {
    const MaterialTable& t = world.materials();
    if (py::isinstance<py::int_>(which)) {
        const int k = which.cast<int>();
        if (k < 0 || k >= t.size()) throw py::index_error("no material " + std::to_string(k));
        return k;
    }
    const auto name = which.cast<std::string>();
    if (const int k = t.find(name); k >= 0) return k;
    std::string names;
    for (int k = 0; k < t.size(); ++k) names += (names.empty() ? "" : ", ") + t[k].def.name;
    throw py::key_error("no material named '" + name + "' (materials: " + names + ")");
}

// A material as the scenario's keys ([materials.NAME]); G is the resolved one, e None when
// the material gives gamma_n.
py::dict material_dict(const Material& m) {
    const MaterialDef& d = m.def;
    py::dict out;
    out["name"] = d.name;
    out["E"] = d.youngs_modulus;
    out["nu"] = d.poisson_ratio;
    out["G"] = m.shear_modulus;
    out["gamma_n"] = d.gamma_n;
    out["gamma_t"] = d.gamma_t;
    out["e"] = d.restitution >= 0 ? py::object(py::float_(d.restitution)) : py::object(py::none());
    out["mu"] = d.friction;
    out["density"] = d.density;
    out["mu_r"] = d.rolling_friction;
    out["rolling_damping"] = d.rolling_damping;
    out["surface_energy"] = d.surface_energy;
    // the laws' own parameters (model/law_registry.hpp): None where not given
    for (std::size_t k = 0; k < registered_parameters.size(); ++k)
        out[py::str(std::string(registered_parameters[k].parameter.key))] =
            std::isnan(d.law_values[k]) ? py::object(py::none()) : py::object(py::float_(d.law_values[k]));
    return out;
}

// set_material's keyword arguments onto a copy of the definition, by the scenario's keys.
void change_material(MaterialDef& d, const py::kwargs& values) {
    static const std::vector<std::pair<const char*, double MaterialDef::*>> keys = {
        {"E", &MaterialDef::youngs_modulus},    {"nu", &MaterialDef::poisson_ratio},
        {"G", &MaterialDef::shear_modulus},      {"gamma_n", &MaterialDef::gamma_n},
        {"gamma_t", &MaterialDef::gamma_t},      {"e", &MaterialDef::restitution},
        {"mu", &MaterialDef::friction},          {"density", &MaterialDef::density},
        {"mu_r", &MaterialDef::rolling_friction}, {"rolling_damping", &MaterialDef::rolling_damping},
        {"surface_energy", &MaterialDef::surface_energy}};
    for (const auto& [key, value] : values) {
        const auto name = key.cast<std::string>();
        const auto known = std::find_if(keys.begin(), keys.end(), [&](const auto& k) { return name == k.first; });
        const auto law_value = std::find_if(registered_parameters.begin(), registered_parameters.end(),
                                            [&](const RegisteredParameter& rp) { return name == rp.parameter.key; });
        if (law_value != registered_parameters.end()) {
            d.law_values[static_cast<std::size_t>(law_value - registered_parameters.begin())] =
                finite_number(value, "material '" + d.name + "': " + name);
            continue;
        }
        if (known == keys.end()) {
            std::string message = "material '" + d.name + "': no key '" + name + "' (keys:";
            for (const auto& k : keys) message.append(" ").append(k.first);
            for (const auto& rp : registered_parameters) message.append(" ").append(rp.parameter.key);
            throw py::value_error(message + ")");
        }
        d.*(known->second) = finite_number(value, "material '" + d.name + "': " + name);
    }
}

// A hand-driven world's checkpoint: the world's state behind the engine's checkpoint header,
// tied to the scenario it was built from (its resolved text's hash), as a run's are.
std::uint64_t hash_of(const io::Scenario& s) {
    return io::fnv1a64(reinterpret_cast<const unsigned char*>(s.resolved.data()), s.resolved.size());
}

// One sphere of add_particles, from its dict (spheres[k]): its keys checked, so that a
// misspelt one is not ignored, and its numbers finite.
ParticleDef sphere_of(const World& w, const py::handle& item, std::size_t k) {
    static const std::vector<std::string> keys = {"position", "radius", "material", "velocity", "angular_velocity"};
    const std::string where = "spheres[" + std::to_string(k) + "]";
    if (!py::isinstance<py::dict>(item))
        throw py::type_error(where + ": expected a dict with position and radius, got " + std::string(py::repr(item)));
    const auto d = item.cast<py::dict>();
    for (auto entry : d) {
        const std::string key = py::str(entry.first);
        if (std::find(keys.begin(), keys.end(), key) == keys.end())
            throw py::value_error(where + ": no key '" + key +
                                  "' (keys: position, radius, material, velocity, angular_velocity)");
    }
    for (const char* required : {"position", "radius"})
        if (!d.contains(required)) throw py::value_error(where + ": " + required + " is required");
    ParticleDef def;
    def.position = vec3_of(d["position"], where + ".position");
    def.radius = finite_number(d["radius"], where + ".radius");
    def.material = d.contains("material") ? material_index(w, d["material"]) : 0;
    if (d.contains("velocity")) def.velocity = vec3_of(d["velocity"], where + ".velocity");
    if (d.contains("angular_velocity")) def.angular_velocity = vec3_of(d["angular_velocity"], where + ".angular_velocity");
    return def;
}

// A world's ParticleForces as Python holds it: the forces and the world whose particles its ids
// must name.
struct PyParticleForces {
    ParticleForces* forces;
    World* world;
};

// Each id once, each naming a particle of the world: a force for an id that no particle has
// would be lost without a word, and a repeated id's first force replaced by its last.
// Distributed, collective: every rank passes the same ids, and each must be owned by some rank.
void check_force_ids(const World& w, const std::vector<ParticleId>& ids) {
    std::vector<ParticleId> sorted(ids);
    std::sort(sorted.begin(), sorted.end());
    if (const auto twin = std::adjacent_find(sorted.begin(), sorted.end()); twin != sorted.end())
        throw py::value_error("ids: particle id " + std::to_string(*twin) + " is given more than once");
    const ParticleStore& p = w.particles();
    const std::unordered_set<ParticleId> owned(p.id.begin(), p.id.begin() + static_cast<std::ptrdiff_t>(p.owned));
    std::vector<std::uint64_t> found(ids.size());
    for (std::size_t k = 0; k < ids.size(); ++k) found[k] = owned.count(ids[k]);
    if (w.comm().distributed()) w.comm().sum(found);
    for (std::size_t k = 0; k < ids.size(); ++k)
        if (found[k] == 0)
            throw py::value_error("ids: no particle has id " + std::to_string(ids[k]) + " (ids[" + std::to_string(k) +
                                  "]; world.ids lists them)");
}

std::string vec3_text(const Vec3& v) {
    std::ostringstream out;
    out << "(" << v.x << ", " << v.y << ", " << v.z << ")";
    return out.str();
}

}  // namespace

PYBIND11_MODULE(_demmat, m) {
    m.doc() = "demmat: discrete element simulation of granular media (the compiled core; import demmat).";
    m.attr("__version__") = DEMMAT_VERSION;

    // Under mpirun (`mpirun -np N python3 script.py`): MPI starts at import, as the command line
    // starts it in main(), and ends at the interpreter's exit; run() and resume() then run
    // distributed over the ranks. Run plainly: nothing happens.
    static std::unique_ptr<MpiSession> mpi;
    if (!mpi) {
        int argc = 0;
        char** argv = nullptr;
        mpi = std::make_unique<MpiSession>(argc, argv);
        py::module_::import("atexit").attr("register")(py::cpp_function([] { mpi.reset(); }));
    }
    m.def("mpi_rank", [] { return Comm::world().rank(); },
          "This process's rank under mpirun (0 when run plainly).");
    m.def("mpi_size", [] { return Comm::world().size(); },
          "The number of ranks under mpirun (1 when run plainly, or in a build without MPI).");

    static auto scenario_error = py::register_exception<io::ScenarioError>(m, "ScenarioError", PyExc_ValueError);
    static auto unstable = py::register_exception<SimulationUnstable>(m, "Unstable", PyExc_RuntimeError);
    // raised from Python (demmat.run) for a run that fails otherwise; no C++ type maps to it
    static auto run_error = py::register_exception<RunFailure>(m, "RunError", PyExc_RuntimeError);
    scenario_error.doc() = "Bad scenario input: the message names the file, the key path and what was expected.";
    unstable.doc() = "The simulation went unstable: the message names the particle, the step and what to change.";
    run_error.doc() = "A run that could not start or finish (the message is the command line's).";

    // declared first, so that the signatures of Scenario's methods name demmat.World
    py::class_<World> world_class(m, "World", R"(A simulation: particles, walls, materials and the integrator.

Particle arrays are NumPy views of the engine's memory (no copy), one row per storage slot
(slots are reordered by the spatial sort: use `ids`). While a view is alive, the calls that
could move the arrays (add_particles, run_stages of stages that pour, and step, run_stages,
contacts and energies of a world with ghosts) raise BufferError: del the view or keep a copy.
Writable: velocities, angular_velocities. Read-only: the rest.)");
    py::class_<PyScenario>(m, "Scenario", R"(A validated scenario (docs/scenario.md lists its keys).

Make one with demmat.load_scenario(path) or demmat.scenario_from_dict(d).)")
        .def_property_readonly("file", [](const PyScenario& s) { return s.scenario.file; },
                               "The file it was read from (or the name given to a dict).")
        .def_property_readonly("resolved_toml", [](const PyScenario& s) { return s.scenario.resolved; },
                               "Every setting as used, defaults included, as TOML text (run.json's 'scenario').")
        .def_property_readonly("dt", [](const PyScenario& s) { return s.scenario.world.dt; },
                               "The run's time step in s as given (before dt_fraction is resolved).")
        .def_property_readonly("stage_names", [](const PyScenario& s) {
            std::vector<std::string> names;
            for (const auto& st : s.scenario.stages) names.push_back(st.name);
            return names;
        }, "The stages' names, in order.")
        .def("check", [](PyScenario& s) {
            io::Scenario copy = s.scenario;
            auto world = run::prepare_world(copy, 1);
            return assessment_dict(*world, copy);
        }, R"(What `demmat check` reports, as a dict: particles, walls, total_mass_kg, dt_s, stiffest_pair,
collision_time_s, critical_step_s, rayleigh_step_s, recommended_dt_s, estimated_steps, memory_bytes,
warnings (list), refusals (list: a stage whose dt is above T_c/5) and report (the printed text).)")
        .def("save_world", [](PyScenario& s, World& w, const std::filesystem::path& path) {
            // distributed: every rank takes part (the state is gathered), the root writes, and
            // every rank learns how that went (so none waits on a root that failed)
            std::string failure;
            try {
                if (w.comm().is_root()) {
                    io::write_checkpoint(path.string(), hash_of(s.scenario), [&](BinaryWriter& out) { w.save_state(out); });
                } else {
                    BinaryWriter discard([](const unsigned char*, std::size_t) {});
                    w.save_state(discard);
                }
            } catch (const std::exception& e) {
                failure = e.what();
            }
            w.comm().broadcast(failure);
            if (!failure.empty()) throw std::runtime_error(failure);
        }, py::arg("world"), py::arg("path"), R"(Writes a checkpoint of a world built from this scenario (atomically). load_world
continues it bit for bit.)")
        .def("load_world", [](PyScenario& s, const std::filesystem::path& path, int threads) {
            io::Scenario copy = s.scenario;
            auto world = run::prepare_world(copy, checked_threads(threads));
            std::string failure;
            try {
                io::read_checkpoint(path.string(), hash_of(s.scenario), [&](BinaryReader& in) { world->load_state(in); });
            } catch (const std::exception& e) {
                failure = e.what();
            }
            // distributed: one rank's failure (the file is the same for all) stops every rank
            const int failed = world->comm().first_with(!failure.empty());
            if (failed >= 0) {
                world->comm().broadcast(failure, failed);
                throw std::runtime_error(failure);
            }
            return world;
        }, py::arg("path"), py::arg("threads") = 1, R"(A world of this scenario in the state save_world wrote (the file is checked whole
first: another scenario's checkpoint, a truncated or corrupt file raise RuntimeError).)")
        .def("build_world", [](PyScenario& s, int threads) {
            io::Scenario copy = s.scenario;
            return run::prepare_world(copy, checked_threads(threads));
        }, py::arg("threads") = 1, R"(A World holding the scenario's particles, walls and materials at t = 0, its dt
resolved as a run resolves it. Drive it with World.step() or demmat.run_stages().)")
        .def("__repr__", [](const PyScenario& s) {
            return "<demmat.Scenario " + s.scenario.file + ": " + std::to_string(s.scenario.bed_size) + " particles, " +
                   std::to_string(s.scenario.stages.size()) + " stages>";
        });

    m.def("load_scenario", [](const std::filesystem::path& path, const std::vector<std::string>& overrides) {
        PyScenario s;
        s.scenario = io::load_scenario(path.string(), overrides, Comm::world());
        return s;
    }, py::arg("path"), py::arg("overrides") = std::vector<std::string>{},
       R"(Reads and validates a scenario file; overrides are `--set` strings ("materials.grain.E=1e8").
Raises demmat.ScenarioError (a ValueError) naming the file, line and key.)");

    m.def("scenario_from_dict", [](const py::dict& d, const std::string& name, const std::vector<std::string>& overrides) {
        PyScenario s;
        s.source_text = dict_to_toml(d);
        try {
            s.scenario = io::parse_scenario(s.source_text, name, overrides, {}, Comm::world());
        } catch (const io::ScenarioError& e) {
            // the key path alone: the line would be one of TOML text that the user never wrote
            throw io::ScenarioError(e.file(), 0, e.key(), e.message());
        }
        return s;
    }, py::arg("scenario"), py::arg("name") = "<dict>", py::arg("overrides") = std::vector<std::string>{},
       R"(A scenario from a dict with the TOML's keys and tables ({"simulation": {"dt": 1e-5}, "particles": [{...}]}),
validated as a file is. Values may be bool, int, float, str, lists, dicts and NumPy arrays.)");

    m.def("scenario_to_toml", &dict_to_toml, py::arg("scenario"),
          "The TOML text a scenario dict stands for (what scenario_from_dict validates).");

    m.def("_run", [](const std::string& scenario, const std::string& output_dir, const std::vector<std::string>& overrides,
                     int threads, bool force, bool overwrite, bool quiet, std::uint64_t checkpoint_every,
                     const std::string& resume_dir) {
        run::RunOptions o;
        o.scenario = scenario;
        o.output_dir = output_dir;
        o.overrides = overrides;
        o.threads = checked_threads(threads);
        o.force = force;
        o.overwrite = overwrite;
        o.quiet = quiet;
        o.checkpoint_every = checkpoint_every;
        std::string err, out;
        o.print_err = [&](const std::string& text) { err += text; };
        o.print_out = [&](const std::string& text) { out += text; };
        // progress through sys.stderr, which a notebook shows (the C stream it does not)
        if (!quiet)
            o.print_progress = [](const std::string& line) {
                py::gil_scoped_acquire gil;
                const auto stream = py::module_::import("sys").attr("stderr");
                stream.attr("write")(line);
                stream.attr("flush")();
            };
        int status;
        {
            py::gil_scoped_release release;
            status = resume_dir.empty() ? run::run_scenario(o) : run::resume_run(resume_dir, o);
        }
        return py::make_tuple(status, out, err);
    }, py::arg("scenario"), py::arg("output_dir"), py::arg("overrides"), py::arg("threads"), py::arg("force"),
       py::arg("overwrite"), py::arg("quiet"), py::arg("checkpoint_every"), py::arg("resume_dir"),
       "The run driver of `demmat run` / `demmat resume`: (exit status, stdout text, stderr text). Use demmat.run().");

    py::class_<PyParticleForces>(m, "ParticleForces", R"(Forces the engine adds to chosen particles at every force evaluation, by id (from
World.add_particle_forces()). Not saved in checkpoints: set them again after load_world.)")
        .def("set", [](PyParticleForces& f, py::array_t<std::int64_t, py::array::c_style | py::array::forcecast> ids,
                       py::array_t<double, py::array::c_style | py::array::forcecast> forces) {
            if (forces.ndim() != 2 || forces.shape(1) != 3) throw py::value_error("forces: expected shape (N, 3)");
            if (ids.ndim() != 1) throw py::value_error("ids: expected shape (N,)");
            if (ids.shape(0) != forces.shape(0))
                throw py::value_error("ids and forces: " + std::to_string(ids.shape(0)) + " ids but " +
                                      std::to_string(forces.shape(0)) + " forces");
            std::vector<ParticleId> id(ids.data(), ids.data() + ids.shape(0));
            std::vector<Vec3> force(static_cast<std::size_t>(forces.shape(0)));
            std::copy(forces.data(), forces.data() + 3 * forces.shape(0), &force[0].x);
            for (std::size_t k = 0; k < force.size(); ++k)
                if (!std::isfinite(force[k].x) || !std::isfinite(force[k].y) || !std::isfinite(force[k].z))
                    throw py::value_error("forces[" + std::to_string(k) + "]: expected finite numbers, got " +
                                          vec3_text(force[k]));
            check_force_ids(*f.world, id);
            f.forces->set(id, force);
        }, py::arg("ids"), py::arg("forces"), R"(Replaces every force: forces[k] (N, 3 array, N) on the particle with id ids[k].
Each id must name a particle of the world, once; raises ValueError otherwise, the forces unchanged.)")
        .def("clear", [](PyParticleForces& f) { f.forces->clear(); }, "Removes every force.")
        .def("__len__", [](const PyParticleForces& f) { return f.forces->size(); }, "The number of particles given a force.");

    py::class_<Wall>(m, "Wall", "A wall: its name, the force and torque the particles exert on it, and its motion.")
        .def_property_readonly("name", &Wall::name, "The scenario's name of the wall.")
        .def_property_readonly("force", [](const Wall& w) { return py::make_tuple(w.force.x, w.force.y, w.force.z); },
                               "N, summed over the last force evaluation (the keel reaction of eqs 45-46).")
        .def_property_readonly("torque", [](const Wall& w) { return py::make_tuple(w.torque.x, w.torque.y, w.torque.z); },
                               "N m, about the wall's reference point.")
        .def_property_readonly("velocity", [](const Wall& w) {
            return py::make_tuple(w.velocity().x, w.velocity().y, w.velocity().z); }, "m/s, now.")
        .def("__repr__", [](const Wall& w) {
            return "<demmat.Wall '" + w.name() + "': force " + vec3_text(w.force) + " N, velocity " +
                   vec3_text(w.velocity()) + " m/s>";
        });

    // one view property per particle array: (name, field, writable, doc)
    const auto vec3_property = [&](const char* name, std::vector<Vec3> ParticleStore::*field, bool writable,
                                   const char* doc) {
        world_class.def_property_readonly(name, [field, writable](py::object self) {
            auto& w = self.cast<World&>();
            return vec3_view(w.particles().*field, w.particles().owned, self, writable);
        }, doc);
    };
    const auto scalar_property = [&](const char* name, auto field, const char* doc) {
        world_class.def_property_readonly(name, [field](py::object self) {
            auto& w = self.cast<World&>();
            return scalar_view(w.particles().*field, w.particles().owned, self, false);
        }, doc);
    };
    scalar_property("ids", &ParticleStore::id, "int64 (N,), read-only: each slot's particle id");
    vec3_property("positions", &ParticleStore::position, false, "m (N, 3), read-only");
    vec3_property("velocities", &ParticleStore::velocity, true, "m/s (N, 3), writable");
    vec3_property("angular_velocities", &ParticleStore::angular_velocity, true, "rad/s (N, 3), writable");
    scalar_property("radii", &ParticleStore::radius, "m (N,), read-only");
    scalar_property("masses", &ParticleStore::mass, "kg (N,), read-only");
    vec3_property("forces", &ParticleStore::force, false,
                  "N (N, 3), read-only: the last force evaluation's total force on each particle");
    scalar_property("force_sums", &ParticleStore::force_sum, "N (N,), read-only: f_i = sum_j |F_ij| of eq 44, walls included");
    world_class
        .def("step", [](World& w, std::uint64_t n) {
            if (steps_may_move_arrays(w)) refuse_while_viewed(w, "step() of a world with ghosts (periodic or under mpirun)");
            step_in_chunks(w, n);
        }, py::arg("n") = 1, R"(Advances n steps of dt (the GIL released; Ctrl-C raises KeyboardInterrupt within a tenth of a second).
In a world with ghosts (periodic axes, or under mpirun) raises BufferError while a view is alive.)")
        .def_property_readonly("time", &World::time, "s")
        .def_property("dt", &World::dt, &World::set_dt, "s, the time step")
        .def_property_readonly("step_count", &World::step_count, "Steps taken since t = 0.")
        .def_property_readonly("particle_count", &World::particle_count,
                               "Particles in the world (under mpirun: on every rank together).")
        .def_property_readonly("walls", [](py::object self) {
            auto& w = self.cast<World&>();
            py::list out;
            for (std::size_t k = 0; k < w.walls().size(); ++k) out.append(py::cast(&w.wall(k), py::return_value_policy::reference_internal, self));
            return out;
        }, "The walls, in the scenario's order (a body's faces are one wall).")
        .def("add_particle_forces", [](World& w) {
            auto forces = std::make_unique<ParticleForces>();
            PyParticleForces handle{forces.get(), &w};
            w.add_body_force(std::move(forces));
            return handle;
        }, py::keep_alive<0, 1>(), R"(A ParticleForces of this world (it lives as long as the world): set(ids, forces) gives
particles forces the engine adds every step, after the contacts and gravity.)")
        .def_property_readonly("materials", [](const World& w) {
            py::list out;
            for (int k = 0; k < w.materials().size(); ++k) out.append(material_dict(w.materials()[k]));
            return out;
        }, "The materials now, in the scenario's order: dicts with the scenario's keys (G resolved; e None when gamma_n is given).")
        .def("set_material", [](World& w, const py::handle& which, const py::kwargs& values) {
            const int k = material_index(w, which);
            try {
                MaterialDef def(w.materials()[k].def);
                change_material(def, values);
                w.set_material(k, def);
            } catch (const std::invalid_argument& e) {
                throw py::value_error(e.what());
            }
        }, py::arg("material"), R"(Changes a material (a name or an index) from the next step on, by the scenario's keys:
set_material("grain", E=1e9, mu=0.5). The contact law reads the new values at once (the mixing
rules of eq 19 and 26 are applied again); a checkpoint (save_world) keeps them. density cannot
change (the particles' masses were set from it), nor can e replace gamma_n unless the run's law
reads e. The time step is not re-resolved: set dt if the stiffer material needs a shorter one.
Raises ValueError, the material unchanged, for a value that is not physical.)")
        .def("contacts", [](World& w) {
            if (steps_may_move_arrays(w)) refuse_while_viewed(w, "contacts() of a world with ghosts (periodic or under mpirun)");
            return contacts_of(w);
        }, R"(Every current contact as NumPy columns: i, j (particle ids; j = -1 - wall index for a
wall), normal_force and tangential_force (N, 3: the force on i), overlap (m), point (m, 3).)")
        .def("set_wall_velocity", [](World& w, const py::handle& which, const py::handle& velocity,
                                     const py::handle& angular_velocity) {
            const std::size_t k = wall_index(w, which);
            WallMotion motion;
            motion.velocity = vec3_of(velocity, "velocity");
            if (!angular_velocity.is_none()) motion.angular_velocity = vec3_of(angular_velocity, "angular_velocity");
            w.wall(k).set_motion(motion, w.time());
            w.state_changed();
        }, py::arg("wall"), py::arg("velocity"), py::arg("angular_velocity") = py::none(),
           "From now on the wall (a name or an index) moves at this velocity (m/s), turning at angular_velocity (rad/s).")
        .def("add_particles", [](World& w, const py::list& spheres) {
            std::vector<ParticleDef> defs;
            for (std::size_t k = 0; k < spheres.size(); ++k) defs.push_back(sphere_of(w, spheres[k], k));
            refuse_while_viewed(w, "add_particles()");
            w.insert_particles(defs);
            return w.particle_count();
        }, py::arg("spheres"), R"(Adds spheres between steps: a list of dicts with position and radius (m), and optionally
material (a name or an index, default 0), velocity and angular_velocity. They get fresh ids. Raises ValueError
for a sphere that cannot be added (an unknown key, no radius, a number not finite, no mass), and
BufferError while a view of the world's arrays is alive.)")
        .def("energies", [](World& w) {
            if (steps_may_move_arrays(w)) refuse_while_viewed(w, "energies() of a world with ghosts (periodic or under mpirun)");
            const EnergyReport e = w.energies();
            py::dict d;
            d["kinetic"] = e.kinetic;
            d["rotational"] = e.rotational;
            d["gravitational"] = e.gravitational;
            d["elastic"] = e.elastic;
            d["tangential_spring"] = e.tangential_spring;
            d["rolling_spring"] = e.rolling_spring;
            d["total"] = e.total();
            return d;
        }, "J: kinetic, rotational, gravitational, elastic (normal springs), tangential_spring, rolling_spring, total")
        .def("observables", [](World& w) {
            w.prepare();
            const Observables o = observe(w);
            py::dict d;
            d["kinetic"] = o.kinetic;
            d["rotational"] = o.rotational;
            d["mass"] = o.mass;
            d["particles"] = o.particles;
            d["bounds"] = py::make_tuple(py::make_tuple(o.lo.x, o.lo.y, o.lo.z), py::make_tuple(o.hi.x, o.hi.y, o.hi.z));
            d["contacts"] = o.contacts;
            d["sliding"] = o.sliding;
            d["max_overlap_ratio"] = o.max_overlap_ratio;
            return d;
        }, R"(The bed as series.csv sees it, over every rank (one reduction): kinetic and rotational
energy (J), mass (kg), particle count, bounds ((x, y, z) low, (x, y, z) high: the spheres' box, zeros
without particles), and of the last step contacts, sliding and max_overlap_ratio.)")
        .def("state_changed", &World::state_changed,
             "Call after changing velocities by hand between steps where the integrator keeps derivatives (Gear).")
        .def("__repr__", [](const World& w) {
            return "<demmat.World " + std::to_string(w.particle_count()) + " particles, " + std::to_string(w.walls().size()) +
                   " walls, t = " + std::to_string(w.time()) + " s>";
        });

    m.def("run_stages", [](World& world, PyScenario& s, py::object callback, std::uint64_t every) {
        if (!callback.is_none() && every == 0)
            throw py::value_error("every: expected at least 1 (steps between the callback's calls), got 0");
        const bool may_move_arrays = stages_pour(s.scenario) || steps_may_move_arrays(world);
        if (may_move_arrays) refuse_while_viewed(world, "run_stages() of stages that pour, or of a world with ghosts,");
        StageRunner runner(world, s.scenario.stages, world.dt());
        PyObserver observer(callback, every, may_move_arrays);
        std::vector<StageRecord> records;
        {
            py::gil_scoped_release release;
            records = runner.run(observer);
        }
        observer.raise_if_stopped();
        return stage_records(records);
    }, py::arg("world"), py::arg("scenario"), py::arg("callback") = py::none(), py::arg("every") = 100,
       R"(Runs the scenario's stages on a world built from it, without writing outputs. callback(stage_name, time)
is called every `every` steps (100 unless given); returning False stops the run. Returns each
stage's record (name, start_s, end_s, steps, ended_by). Stages that pour, or a world with ghosts,
raise BufferError while a view is alive, and stop with it when the callback keeps one.)");
}
