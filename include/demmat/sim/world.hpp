#pragma once
// The simulated world: materials, particles, walls, body forces, the contact law, the
// integrator and the neighbour search, and the step loop of section 3.3:
//   predict/drift -> walls to the force time -> contact search (when the skin is used up) ->
//   contact and body forces -> correct/kick -> t += dt.
// Built from plain definition structs (add_material, add_particle, add_wall), stepped, read:
// that is the whole public surface, which a Python binding can mirror one to one.
#include <array>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "demmat/core/binary_io.hpp"
#include "demmat/geometry/wall.hpp"
#include "demmat/integrate/integrator.hpp"
#include "demmat/model/law_choice.hpp"
#include "demmat/model/material.hpp"
#include "demmat/neighbor/history_keeping.hpp"
#include "demmat/neighbor/neighbor_search.hpp"
#include "demmat/parallel/comm.hpp"
#include "demmat/parallel/domain_exchange.hpp"
#include "demmat/parallel/halo.hpp"
#include "demmat/sim/body_force.hpp"
#include "demmat/sim/contact_arrays.hpp"
#include "demmat/sim/contact_stats.hpp"
#include "demmat/particles/particles.hpp"

namespace demmat {

struct ContactPassScratch;  // the force pass's per-thread memory (sim/contact_pass.hpp, private)

struct WorldConfig {
    double dt = 1e-5;  // s
    Vec3 gravity;      // m/s^2
    LawChoice law;
    IntegratorKind integrator = IntegratorKind::gear5;
    double skin = -1.0;               // m; < 0: 0.3 x the smallest radius, fixed at the first step
    double max_overlap_ratio = 1.0;   // an overlap beyond this fraction of a radius stops the run
    int threads = 1;                  // OpenMP threads of the force loop and the integrators
    // Particles whose centre leaves [domain_min, domain_max] are removed (or stop the run);
    // no domain when domain_min > domain_max on any axis.
    Vec3 domain_min{1, 1, 1}, domain_max{-1, -1, -1};
    bool stop_on_leaving = false;
    // Every this many steps the particles are reordered into spatial order (0: never), so that
    // neighbours sit close in memory as the packing rearranges (see World::sort_spatially).
    std::uint64_t sort_interval = 1000;
    // Integrate the energy budget (EnergyBudget): the force pass then measures the rate of each
    // dissipation and of the walls' work (off: they are not measured, and cost nothing).
    bool energy_budget = false;
    // The vectorised pair kernel for the laws it covers (sim/pair_tile.hpp): the same bits as
    // the scalar loop, which false selects (for comparisons and benchmarks).
    bool vectorised_kernel = true;
    // Periodic axes: space wraps over [domain_min, domain_max) along them (which must then be
    // set on that axis), through ghost images of the particles near the faces (parallel/halo.hpp);
    // no particle leaves the domain along a periodic axis.
    std::array<bool, 3> periodic{false, false, false};
    // The ranks this world is distributed over (parallel/comm.hpp): each rank adds its share of
    // the bed (any share, the ids given and unique over all: io::Scenario keeps every size-th
    // definition), and the first step sends every particle to the rank of its sub-box. One
    // process: the serial program.
    Comm comm;
    // Every balance_interval steps (0: only at the start) the cut planes between ranks are moved
    // to equalise the particle counts, when the most loaded rank holds more than
    // balance_threshold x the least loaded one's.
    std::uint64_t balance_interval = 1000;
    double balance_threshold = 1.1;
    // The grid of ranks, px x py x pz (simulation.ranks), or {0, 0, 0}: chosen at the first step
    // from the region the particles can reach (the bed, reach_min..reach_max, the axis-aligned
    // planes beyond them, within the domain; periodic axes their period), and chosen again at
    // the balancing cadence once the bed's shape favours another grid clearly.
    std::array<int, 3> rank_grid{0, 0, 0};
    Vec3 reach_min{1, 1, 1}, reach_max{-1, -1, -1};  // where pours place particles; none when min > max
};

// Thrown when the state stops being physical: a NaN or infinite value, or an overlap beyond
// WorldConfig::max_overlap_ratio. what() says which particle, where, and with which neighbour.
class SimulationUnstable : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

struct EnergyReport {
    double kinetic = 0, rotational = 0, gravitational = 0, elastic = 0;  // elastic: the normal springs
    double tangential_spring = 0, rolling_spring = 0;  // 1/2 k_t |delta_t|^2, 1/2 |M_k|^2 / k_r
    // kinetic, gravitational and the normal springs (what the paper's energy plots hold)
    double total() const { return kinetic + rotational + gravitational + elastic; }
};

// The energy budget (docs/models.md "Energy budget"): what the contacts have taken from the
// bodies' motion since the start, by where it went, and what the walls have put in, J. Each is
// the integral over the steps of a rate the force pass measures (ContactPower), one rate per
// step times dt. With the stored energies of EnergyReport,
//   kinetic + rotational + gravitational + springs + dissipated - wall work - stiffening
// stays constant to within the integrator's own error (`balance`); stiffening is the energy
// the springs gained from their stiffness changing with the overlap (Mindlin's k_t, EPSD's k_r),
// which no force did (ContactPower::stiffening).
struct EnergyBudget {
    double normal_damping = 0, tangential_damping = 0, friction = 0, rolling = 0, wall_work = 0;
    double stiffening = 0;
    double dissipated() const { return normal_damping + tangential_damping + friction + rolling; }
};

class World {
public:
    explicit World(const WorldConfig& config);
    World(World&&) noexcept;
    World& operator=(World&&) noexcept;
    ~World();

    int add_material(const MaterialDef& def) { return materials_.add(def); }
    // Material i's new definition, from the next force evaluation on (MaterialTable::replace
    // says what may change); a checkpoint keeps it. The time step is not re-resolved: a stiffer
    // material may want a shorter dt (time_step_warning, sim/time_step.hpp).
    void set_material(int i, const MaterialDef& def);
    // How the pairs are evaluated: the vectorised kernel's instruction set on this CPU (e.g.
    // "AVX2", sim/pair_tile.hpp), or "scalar" (a law it does not cover, the energy budget, or
    // WorldConfig::vectorised_kernel off).
    std::string pair_kernel() const;
    // Why the pairs take the scalar loop (the law is not one the vectorised kernel covers, the
    // energy budget is measured, or it was asked for), or empty when they take the kernel.
    std::string scalar_kernel_reason() const;
    ParticleId add_particle(const ParticleDef& def);  // throws std::invalid_argument
    // All of them or none (throws std::invalid_argument, the world unchanged): a whole bed in
    // O(n log n), whatever the order of its ids. Ids are given as add_particle would, in order.
    // Distributed, this rank's share only (not collective): give every id, unique over all ranks.
    void add_particles(const std::vector<ParticleDef>& defs);
    // add_particles for particles poured in during the run (sim/inserter.hpp), counted apart
    // (inserted(), the series' `inserted` column). Distributed, it is collective: every rank
    // passes the same list, keeps every size-th definition, and the next step's rebuild sends
    // them to their owners; ids are given by the rule above from the bed's highest.
    void insert_particles(const std::vector<ParticleDef>& defs);
    std::size_t add_wall(const WallDef& def);         // throws std::invalid_argument
    void add_body_force(std::unique_ptr<BodyForce> force);

    void step();
    void run(std::uint64_t steps);
    // What the first step does first (the decomposition over the ranks, the initial forces):
    // for readers of the state before any step. Collective when distributed.
    void prepare() { ensure_ready(); }
    // Decomposes a distributed or periodic world now rather than at its first step (collective),
    // so that a bed too thin for its ranks or a period too short for the ghost reach is found
    // before a run starts: throws std::runtime_error saying which axis. Nothing else changes.
    void decompose();

    double time() const { return time_; }
    std::uint64_t step_count() const { return steps_; }
    double dt() const { return config_.dt; }
    void set_dt(double dt);
    const WorldConfig& config() const { return config_; }
    const MaterialTable& materials() const { return materials_; }
    const ParticleStore& particles() const { return particles_; }
    ParticleStore& particles() { return particles_; }  // for setting state; call state_changed() after
    const std::vector<Wall>& walls() const { return walls_; }
    Wall& wall(std::size_t w) { return walls_[w]; }
    const ContactStats& contact_stats() const { return stats_; }
    const NeighborSearch& neighbor_search() const { return search_; }
    const Integrator& integrator() const { return *integrator_; }
    const Gravity* gravity() const { return gravity_; }
    // Particles removed so far for leaving the domain.
    std::uint64_t removed() const { return removed_; }
    double removed_mass() const { return removed_mass_; }    // kg, of those
    double inserted_mass() const { return inserted_mass_; }  // kg, of inserted()
    // Particles poured in so far, and those due that found no free place yet (set by whoever
    // runs the inserters before each step; both are checkpoint state).
    std::uint64_t inserted() const { return inserted_; }
    std::uint64_t insertion_shortfall() const { return insertion_shortfall_; }
    void set_insertion_shortfall(std::uint64_t n) { insertion_shortfall_ = n; }

    // Slot of a particle id among the owned ones, or -1.
    std::ptrdiff_t find(ParticleId id) const;
    // Particles in the whole world (over all ranks; particles().owned is this rank's share).
    // Collective when distributed and decomposed (before the first step every rank holds all).
    std::size_t particle_count() const;
    const Comm& comm() const { return config_.comm; }
    // The ghosts and the decomposition, when the world has either (periodic axes, or more than
    // one rank); null otherwise.
    const Halo* halo() const { return exchange_.halo(); }
    // The most over the least particle count of the ranks (1 on one rank). Collective.
    double imbalance() const;
    // Wall-clock seconds this rank has spent in ghost communication (refresh, reverse forces,
    // the global sums) and in the rebuilds with migration, for the performance report.
    double halo_seconds() const { return exchange_.halo_seconds(); }
    double rebuild_seconds() const { return exchange_.rebuild_seconds(); }
    // Call after editing positions or velocities directly: accelerations are recomputed before
    // the next step and the neighbour lists rebuilt.
    void state_changed();

    EnergyReport energies();
    // Zero unless WorldConfig::energy_budget is on.
    const EnergyBudget& energy_budget() const { return budget_; }
    // kinetic + rotational + gravitational + every spring + dissipated - wall work - stiffening, J
    double energy_balance();

    // Settling aids (not the paper's model): a background drag rate (1/s, 0 = off) and a factor
    // on every contact's E* and G* (1 = the materials as defined).
    void set_drag(double rate);
    double drag() const { return drag_ ? drag_->rate() : 0.0; }
    void set_stiffness_scale(double scale) { materials_.set_stiffness_scale(scale); }
    void set_stiffness_scale(double e_scale, double g_scale) { materials_.set_stiffness_scale(e_scale, g_scale); }
    double stiffness_scale() const { return materials_.stiffness_scale(); }
    double shear_stiffness_scale() const { return materials_.shear_stiffness_scale(); }

    // Everything a continued run needs, for checkpoints: time, step, dt, settling aids, every
    // particle field (Gear's derivatives included), wall motions and their last force and torque
    // (a frame written before the first step after a resume shows them), contact histories, and
    // the material table once set_material has changed it (flag 8 of the third field; a
    // scenario's run never sets it, so its checkpoints are as before). load_state expects a world built from the same scenario; it continues bitwise as the
    // saved one would have (for the same thread count).
    void save_state(BinaryWriter& out) const;
    void load_state(BinaryReader& in);

    // The ids of a pair at zero distance seen by the last list build (no contact normal: the
    // step refuses it), if any; this rank's.
    std::optional<std::pair<ParticleId, ParticleId>> coincident_pair() const {
        const auto c = search_.pairs().coincident();
        if (!c) return std::nullopt;
        return std::pair{particles_.id[c.i], particles_.id[c.j]};
    }

    // The current contacts as columns (sim/contact_arrays.hpp): each contact's particle and
    // partner slots, contact point, normal, overlap, relative velocity and force, with the force
    // the law gives now (histories read, not advanced). For output, not for the step.
    // Distributed: the contacts this rank evaluates (each contact on one rank; a partner may be
    // a ghost slot, >= particles().owned). Collective.
    // Filled in the engine (sim/contact_arrays.cpp) for every law: a program using World does not
    // instantiate the force loop, so it builds with its own flags and gets the engine's bits.
    ContactArrays contacts();

private:
    double checked_mass(const ParticleDef& def) const;  // validates def; throws std::invalid_argument
    void ensure_ready();
    // The forces at time t: the contacts' and, unless body_forces is false (a step adds them in
    // its corrector pass), the body forces. owned_move2: the skin rule's scan, if already made.
    void evaluate_forces(double t, double history_dt, bool body_forces = true,
                         std::optional<double> owned_move2 = std::nullopt);
    void update_contact_reach();  // a cohesive law's reach for the lists, from the current stiffness
    // search_.update, or with ghosts the distribution's hook before the forces (the ghosts'
    // refresh, or the collective rebuild)
    void refresh_lists(std::optional<double> owned_move2 = std::nullopt);
    // the force pass's sums over the ranks, packed for the one collective and unpacked
    std::vector<double> contact_sums() const;
    void take_contact_sums(const std::vector<double>& sums);
    std::size_t history_width() const { return search_.pairs().history_width(); }
    // Throws SimulationUnstable if the state is not finite (state_finite: the step's scan of every
    // owned particle) or an overlap is past the limit.
    void check_stability(bool state_finite) const;
    void remove_escaped();
    // Removes the given slots, keeping every other contact's history.
    void remove_slots(std::vector<std::size_t> slots);
    // Reorders the particle slots into the spatial order (neighbor/spatial_order.hpp) of the current
    // positions, keeping every contact's history.
    void sort_spatially();

    // Non-zero contact histories keyed by global ids (neighbor/history_keeping.hpp), the form
    // in which they survive a change of slots (removal, sorting, migration) or a rebuild from a
    // checkpoint.
    using Histories = KeyedHistories;
    Histories collect_histories() const { return demmat::collect_histories(particles_, search_); }
    void append_particles(const std::vector<ParticleDef>& defs);  // add_particles without its guard
    // Rebuilds the lists and puts the histories back; require_all throws if one is not listed.
    void restore_histories(const Histories& histories, bool require_all);

    WorldConfig config_;
    MaterialTable materials_;
    ParticleStore particles_;
    std::vector<Wall> walls_;
    std::vector<std::unique_ptr<BodyForce>> body_forces_;
    const Gravity* gravity_ = nullptr;
    BackgroundDrag* drag_ = nullptr;
    std::unique_ptr<Integrator> integrator_;
    NeighborSearch search_;
    ContactStats stats_;
    std::unique_ptr<ContactPassScratch> scratch_;  // per-thread force bands and wall sums of the force pass
    CellGrid sort_grid_;          // kept to reuse its memory
    // per block of the integrator's passes: the largest squared move since the list build and
    // whether the state is finite (World::step's StepPasses), kept to reuse their memory
    std::vector<double> block_moves_;
    std::vector<char> block_finite_;
    double time_ = 0.0;
    std::uint64_t steps_ = 0;
    // time_ = time_origin_ + (steps_ - origin_step_) dt: the time and step at the last change of dt
    double time_origin_ = 0.0;
    std::uint64_t origin_step_ = 0;
    std::uint64_t removed_ = 0;
    double removed_mass_ = 0, inserted_mass_ = 0;  // kg, over all ranks
    std::uint64_t inserted_ = 0, insertion_shortfall_ = 0;
    EnergyBudget budget_;
    ParticleId next_id_ = 0;
    bool ready_ = false;
    bool materials_replaced_ = false;  // set_material was called: checkpoints carry the table
    // the ranks and the periodic images: decomposition, ghosts, migration, balance, the sums
    DomainExchange exchange_;
    double local_max_overlap_ratio_ = 0;  // this rank's, whose worst pair stats_ names
    std::string local_instability(bool state_finite) const;  // what check_stability would report here, or 
};

}  // namespace demmat
