// World::save_state and World::load_state: the checkpoint's record of a world. The
// particles' arrays are written and read through the field registry
// (ParticleStore::for_each_field), the contact histories as records keyed by global ids; the
// layout is format version 3's (io/checkpoint.cpp holds the header): checkpoints written by
// earlier builds load, and a new field goes at the end behind a flag.
#include <algorithm>
#include <fmt/format.h>

#include "demmat/sim/world.hpp"

namespace demmat {

namespace {

// A wall's motion state, field by field: its profiles hold tables of any length. The first
// fields are those of the constant-velocity motion that was once written raw.
void put_profile(BinaryWriter& out, const RateProfile& p) {
    out.put(static_cast<std::uint8_t>(p.kind));
    out.put(p.amplitude);
    out.put(p.frequency);
    out.put(p.phase);
    out.put_vector(p.times);
    out.put_vector(p.rates);
}

void put_motion_state(BinaryWriter& out, const Wall::MotionState& s) {
    out.put(s.motion.velocity);
    out.put(s.motion.start);
    out.put(s.motion.stop);
    out.put(s.anchor_time);
    out.put(s.anchor_displacement);
    out.put(s.motion.angular_velocity);
    out.put(s.motion.origin);
    put_profile(out, s.motion.translation);
    put_profile(out, s.motion.rotation);
    out.put(s.anchor_rotation);
}

RateProfile get_profile(BinaryReader& in) {
    RateProfile p;
    const auto kind = in.get<std::uint8_t>();
    if (kind > static_cast<std::uint8_t>(RateProfile::Kind::table))
        throw std::runtime_error("checkpoint: corrupt wall motion profile");
    p.kind = static_cast<RateProfile::Kind>(kind);
    p.amplitude = in.get<Vec3>();
    p.frequency = in.get<double>();
    p.phase = in.get<double>();
    in.get_vector(p.times);
    in.get_vector(p.rates);
    return p;
}

Wall::MotionState get_motion_state(BinaryReader& in) {
    Wall::MotionState s;
    s.motion.velocity = in.get<Vec3>();
    s.motion.start = in.get<double>();
    s.motion.stop = in.get<double>();
    s.anchor_time = in.get<double>();
    s.anchor_displacement = in.get<Vec3>();
    s.motion.angular_velocity = in.get<Vec3>();
    s.motion.origin = in.get<double>();
    s.motion.translation = get_profile(in);
    s.motion.rotation = get_profile(in);
    s.anchor_rotation = in.get<Quat>();
    if (auto err = validate(s.motion); !err.empty()) throw std::runtime_error("checkpoint: corrupt wall motion: " + err);
    return s;
}

// A material's definition, every field (World::set_material's table in a checkpoint).
void put_material(BinaryWriter& out, const MaterialDef& d) {
    out.put_string(d.name);
    for (double x : {d.youngs_modulus, d.poisson_ratio, d.shear_modulus, d.gamma_n, d.gamma_t, d.friction, d.density,
                     d.restitution, d.rolling_friction, d.rolling_damping, d.surface_energy})
        out.put(x);
    out.put<std::uint64_t>(d.pair_restitution.size());
    for (const auto& pr : d.pair_restitution) {
        out.put_string(pr.partner);
        for (double x : {pr.restitution, pr.rolling_friction, pr.surface_energy, pr.friction, pr.gamma_n, pr.gamma_t,
                         pr.rolling_damping})
            out.put(x);
    }
    // flag 64: the laws' own parameters (law_registry.hpp), the material's then each pair's
    for (std::size_t k = 0; k < registered_parameters.size(); ++k) out.put(d.law_values[k]);
    for (const auto& pr : d.pair_restitution)
        for (std::size_t k = 0; k < registered_parameters.size(); ++k) out.put(pr.law_values[k]);
}

// wide: the pairs' seven values (flag 16 of the checkpoint); else the three that came first;
// law_values: the laws' own parameters follow (flag 64)
MaterialDef get_material(BinaryReader& in, bool wide, bool law_values) {
    MaterialDef d;
    d.name = in.get_string();
    for (double* x : {&d.youngs_modulus, &d.poisson_ratio, &d.shear_modulus, &d.gamma_n, &d.gamma_t, &d.friction,
                      &d.density, &d.restitution, &d.rolling_friction, &d.rolling_damping, &d.surface_energy})
        *x = in.get<double>();
    const auto pairs = in.get<std::uint64_t>();
    if (pairs > in.remaining() / 32) throw std::runtime_error("checkpoint: corrupt material table");
    for (std::uint64_t k = 0; k < pairs; ++k) {
        MaterialDef::PairRestitution pr{in.get_string()};
        for (double* x : {&pr.restitution, &pr.rolling_friction, &pr.surface_energy}) *x = in.get<double>();
        if (wide)
            for (double* x : {&pr.friction, &pr.gamma_n, &pr.gamma_t, &pr.rolling_damping}) *x = in.get<double>();
        d.pair_restitution.push_back(pr);
    }
    if (law_values) {
        for (std::size_t k = 0; k < registered_parameters.size(); ++k) d.law_values[k] = in.get<double>();
        for (auto& pr : d.pair_restitution)
            for (std::size_t k = 0; k < registered_parameters.size(); ++k) pr.law_values[k] = in.get<double>();
    }
    return d;
}


// Each rank's bytes, in rank order, as one array of `element` byte records: written at the root
// as put_vector would write their concatenation (other ranks write nothing; their writer is
// not a file).
void put_gathered(BinaryWriter& out, const Comm& comm, const Bytes& mine, std::size_t element) {
    const std::uint64_t bytes = comm.sum(std::uint64_t{mine.size()});
    if (comm.is_root()) out.put<std::uint64_t>(bytes / element);
    comm.gather(mine, [&](int, const Bytes& b) { out.put_raw(b.data(), b.size()); });
}

template <class T>
Bytes bytes_of(const T* data, std::size_t n) {
    const auto* c = reinterpret_cast<const char*>(data);
    return Bytes(c, c + n * sizeof(T));
}

// Raw values appended to a rank's bytes, as BinaryWriter::put would write them: the one
// record writer below serves the file (one process) and the gathered bytes (with ghosts).
struct ByteSink {
    Bytes& bytes;
    template <class T>
    void put(const T& v) {
        const auto* c = reinterpret_cast<const char*>(&v);
        bytes.insert(bytes.end(), c, c + sizeof(T));
    }
};

// A contact's record: its ids and history_width vectors (one: the layout of earlier versions).
constexpr std::size_t contact_record_bytes(std::size_t width) { return 16 + 24 * width; }
template <class Out>
void put_contact(Out& out, const KeyedHistory& k, std::size_t width) {
    out.put(k.particle);
    out.put(k.partner);
    for (std::size_t v = 0; v < width; ++v) out.put(k.history[v]);
}
KeyedHistory get_contact(BinaryReader& in, std::size_t width) {
    KeyedHistory k;
    k.particle = in.get<ParticleId>();
    k.partner = in.get<ParticleId>();
    for (std::size_t v = 0; v < width; ++v) k.history[v] = in.get<Vec3>();
    return k;
}

// A mesh wall's contact slot: the particle's id, the wall and slot, the first history vector,
// the contact normal, then the other history vectors.
constexpr std::size_t mesh_record_bytes(std::size_t width) { return 24 + 24 * (width + 1); }
template <class Out>
void put_mesh_slot(Out& out, const KeyedMeshSlot& k, std::size_t width) {
    out.put(k.particle);
    out.put(k.wall);
    out.put(k.slot);
    out.put(k.state.history[0]);
    out.put(k.state.normal);
    for (std::size_t v = 1; v < width; ++v) out.put(k.state.history[v]);
}
KeyedMeshSlot get_mesh_slot(BinaryReader& in, std::size_t width) {
    KeyedMeshSlot k;
    k.particle = in.get<ParticleId>();
    k.wall = in.get<std::int64_t>();
    k.slot = in.get<std::int64_t>();
    k.state.history[0] = in.get<Vec3>();
    k.state.normal = in.get<Vec3>();
    for (std::size_t v = 1; v < width; ++v) k.state.history[v] = in.get<Vec3>();
    return k;
}

}  // namespace

void World::save_state(BinaryWriter& out) const {
    // With ghosts (periodic, or distributed) the owned particles only, every rank's in rank
    // order (gathered at the root, which writes), and a block at the end that lets a run on the
    // same ranks continue bitwise (flag 2 of the third field says it is there).
    const bool halo = exchange_.active();
    const Comm& comm = config_.comm;
    const std::size_t owned = particles_.owned;
    out.put<std::uint64_t>(halo ? comm.sum(std::uint64_t{owned}) : particles_.size());
    out.put<std::uint64_t>(walls_.size());
    // flag 4 with 2: the ranks' counts come before the arrays (a checkpoint of the first
    // distributed format, 2 alone, is refused)
    // flag 8: the material table follows (a driver changed a material; a scenario's run does
    // not, and its checkpoints stay as they were)
    // flag 32: the walls' force and torque follow their motion states (a frame written before the
    // first step of a resumed run, at a stage's end, shows the forces of the step before)
    // flag 64 with 8: each material's law values follow its definition (registry order)
    out.put<std::uint8_t>((particles_.has_gear_state() ? 1 : 0) | (halo ? 6 : 0) |
                          (materials_replaced_ ? 8 | 16 | 64 : 0) | 32);
    out.put(time_);
    out.put(steps_);
    out.put(time_origin_);
    out.put(origin_step_);
    out.put(config_.dt);
    out.put(config_.skin);
    out.put(materials_.stiffness_scale());
    out.put(materials_.shear_stiffness_scale());
    out.put(drag());
    out.put<std::uint8_t>(ready_);
    if (materials_replaced_) {
        out.put<std::uint64_t>(static_cast<std::uint64_t>(materials_.size()));
        for (int m = 0; m < materials_.size(); ++m) put_material(out, materials_[m].def);
    }
    if (halo) {  // each rank's count: a rank resuming takes its slice of every array by it
        out.put<std::uint64_t>(static_cast<std::uint64_t>(comm.size()));
        const std::uint64_t mine = owned;
        put_gathered(out, comm, bytes_of(&mine, 1), sizeof mine);
    }
    // every field of the registry, in its order
    if (halo)
        particles_.for_each_field([&](const char*, const auto& a) {
            using T = typename std::decay_t<decltype(a)>::value_type;
            put_gathered(out, comm, bytes_of(a.data(), owned), sizeof(T));
        });
    else
        particles_.for_each_field([&](const char*, const auto& a) { out.put_vector(a); });
    out.put(removed_);
    for (const auto& w : walls_) put_motion_state(out, w.motion_state());
    for (const auto& w : walls_) {  // summed over the ranks: the same on every one
        out.put(w.force);
        out.put(w.torque);
    }
    out.put(removed_mass_);
    out.put(inserted_mass_);
    const std::size_t width = history_width();
    if (halo) {
        const Histories h = exchange_.pending() ? *exchange_.pending() : collect_histories();
        Bytes contacts, mesh;
        ByteSink to_contacts{contacts}, to_mesh{mesh};
        for (const auto& k : h.contacts) put_contact(to_contacts, k, width);
        for (const auto& k : h.mesh) put_mesh_slot(to_mesh, k, width);
        put_gathered(out, comm, contacts, contact_record_bytes(width));
        put_gathered(out, comm, mesh, mesh_record_bytes(width));
    } else {
        // the layout of put_vector(collect_histories().contacts) and then of .mesh, streamed
        // without collecting them
        std::uint64_t count = 0;
        for_each_keyed_history(particles_, search_, [&](const KeyedHistory&) { ++count; });
        out.put(count);
        for_each_keyed_history(particles_, search_, [&](const KeyedHistory& k) { put_contact(out, k, width); });
        count = 0;
        for_each_keyed_mesh_slot(particles_, search_, [&](const KeyedMeshSlot&) { ++count; });
        out.put(count);
        for_each_keyed_mesh_slot(particles_, search_, [&](const KeyedMeshSlot& k) { put_mesh_slot(out, k, width); });
    }
    // appended for insertion: the next free id (poured particles take ids above every other)
    // and the inserted counts
    out.put(next_id_);
    out.put(inserted_);
    out.put(insertion_shortfall_);
    // appended in format version 3: the energy budget's integrals
    for (double x : {budget_.normal_damping, budget_.tangential_damping, budget_.friction, budget_.rolling,
                     budget_.wall_work, budget_.stiffening})
        out.put(x);
    if (!halo) return;
    // the decomposition and the lists' build state: the cuts, the positions at the last build
    // and the walls' placements then (a run on as many ranks rebuilds from them the same ghosts
    // and lists, and rebuilds again when the uninterrupted run would)
    const Decomposition& d = exchange_.halo()->decomposition();
    const bool lists = !exchange_.pending() && search_.valid() && particles_.size() == search_.positions_at_build().size();
    for (int a = 0; a < 3; ++a) out.put<std::int64_t>(d.dims(a));
    for (int a = 0; a < 3; ++a) out.put_vector(d.cuts(a));
    out.put<std::uint8_t>(comm.sum(std::uint64_t{lists ? 0u : 1u}) == 0);
    out.put(exchange_.max_radius());
    put_gathered(out, comm, lists ? bytes_of(search_.positions_at_build().data(), owned) : Bytes(owned * sizeof(Vec3)),
                 sizeof(Vec3));
    out.put_vector(search_.wall_placements_at_build());
}

void World::load_state(BinaryReader& in) {
    const auto n = in.get<std::uint64_t>(), nw = in.get<std::uint64_t>();
    const auto flags = in.get<std::uint8_t>();
    if (flags > 127 || (flags & 6) == 4 || (flags & 24) == 16 || (flags & 72) == 64) throw std::runtime_error("checkpoint: corrupt integrator flag");
    if ((flags & 6) == 2)
        throw std::runtime_error("checkpoint: written by an earlier demmat's distributed run (the first format, "
                                 "before each rank read its own slice); resume it with that version");
    const bool gear = (flags & 1) != 0, halo_block = (flags & 2) != 0;
    // fewer or more particles than the scenario builds is fine: some left the domain, some
    // were poured in (the scenario's hash has made sure that it is the same scenario)
    if (nw != walls_.size())
        throw std::runtime_error(fmt::format("checkpoint holds {} particles and {} walls, the scenario builds {} and {}",
                                             n, nw, particle_count(), walls_.size()));
    integrator_->prepare(particles_);
    if (gear != particles_.has_gear_state())
        throw std::runtime_error("checkpoint was written with another integrator");
    time_ = in.get<double>();
    steps_ = in.get<std::uint64_t>();
    time_origin_ = in.get<double>();
    origin_step_ = in.get<std::uint64_t>();
    config_.dt = in.get<double>();
    config_.skin = in.get<double>();
    const double e_scale = in.get<double>();
    materials_.set_stiffness_scale(e_scale, in.get<double>());
    set_drag(in.get<double>());
    const bool was_ready = in.get<std::uint8_t>() != 0;
    if ((flags & 8) != 0) {
        if (in.get<std::uint64_t>() != static_cast<std::uint64_t>(materials_.size()))
            throw std::runtime_error("checkpoint: its material table is not the scenario's");
        for (int m = 0; m < materials_.size(); ++m) {
            try {
                materials_.replace(m, get_material(in, (flags & 16) != 0, (flags & 64) != 0));
            } catch (const std::invalid_argument& e) {
                throw std::runtime_error(fmt::format("checkpoint: {}", e.what()));
            }
        }
        materials_replaced_ = true;
    }
    // the ranks it was written on, with their counts
    std::uint64_t ranks = 0;
    std::vector<std::uint64_t> counts;
    if (halo_block) {
        ranks = in.get<std::uint64_t>();
        in.get_vector(counts);
        std::uint64_t sum = 0;
        for (auto c : counts) sum += c;
        if (ranks == 0 || counts.size() != ranks || sum != n)
            throw std::runtime_error("checkpoint: corrupt decomposition block");
    }
    // This rank's slice of the particles: on as many ranks as wrote it, the particles it had
    // then; else an even share, which the first step sends to the owners. No rank reads the
    // others' into memory. One process without ghosts: all.
    const Comm& comm = config_.comm;
    const bool same_ranks = halo_block && ranks == static_cast<std::uint64_t>(comm.size());
    const auto r = static_cast<std::uint64_t>(comm.rank()), size = static_cast<std::uint64_t>(comm.size());
    std::uint64_t first = n * r / size, mine = n * (r + 1) / size - first;
    if (same_ranks) {
        first = 0;
        for (std::uint64_t k = 0; k < r; ++k) first += counts[static_cast<std::size_t>(k)];
        mine = counts[static_cast<std::size_t>(r)];
    }
    exchange_.reset();
    particles_.drop_ghosts();
    search_.discard();  // the lists name the slots of the world before: none of theirs carries over
    particles_.for_each_field([&](const char* name, auto& a) {
        try {
            in.get_vector_slice(a, first, mine);
        } catch (const std::runtime_error&) {
            throw std::runtime_error(fmt::format("checkpoint: truncated or corrupt particle array '{}'", name));
        }
    });
    particles_.owned = static_cast<std::size_t>(mine);
    removed_ = in.get<std::uint64_t>();
    for (auto& w : walls_) w.restore_motion_state(get_motion_state(in), time_);
    if ((flags & 32) != 0) {
        for (auto& w : walls_) {
            w.force = in.get<Vec3>();
            w.torque = in.get<Vec3>();
        }
        removed_mass_ = in.get<double>();
        inserted_mass_ = in.get<double>();
    }
    // the histories carried by this slice's particles (keyed_history.hpp: a pair's by its lower id)
    std::vector<ParticleId> ids(particles_.id.begin(), particles_.id.end());
    std::sort(ids.begin(), ids.end());
    const auto here = [&](ParticleId id) { return mine == n || std::binary_search(ids.begin(), ids.end(), id); };
    Histories histories;
    const std::size_t width = history_width();
    const auto count = [&](std::size_t record_bytes) {
        const auto c = in.get<std::uint64_t>();
        if (c > in.remaining() / record_bytes) throw std::runtime_error("checkpoint: corrupt contact history count");
        return static_cast<std::size_t>(c);
    };
    for (std::size_t c = count(contact_record_bytes(width)); c > 0; --c)
        if (const KeyedHistory k = get_contact(in, width); here(k.carrier())) histories.contacts.push_back(k);
    for (std::size_t c = count(mesh_record_bytes(width)); c > 0; --c)
        if (const KeyedMeshSlot k = get_mesh_slot(in, width); here(k.carrier())) histories.mesh.push_back(k);
    next_id_ = in.get<ParticleId>();
    inserted_ = in.get<std::uint64_t>();
    insertion_shortfall_ = in.get<std::uint64_t>();
    for (double* x : {&budget_.normal_damping, &budget_.tangential_damping, &budget_.friction, &budget_.rolling,
                      &budget_.wall_work, &budget_.stiffening})
        *x = in.get<double>();
    if (config_.skin >= 0) search_.set_skin(config_.skin);
    ready_ = was_ready;
    // the decomposition it was written with, if any
    std::array<int, 3> dims{1, 1, 1};
    std::vector<double> cuts[3];
    bool lists = false;
    std::vector<Vec3> built;
    std::vector<Wall::Placement> placements;
    if (halo_block) {
        for (auto& d : dims) d = static_cast<int>(in.get<std::int64_t>());
        for (auto& c : cuts) in.get_vector(c);
        lists = in.get<std::uint8_t>() != 0;
        exchange_.set_max_radius(in.get<double>());
        in.get_vector_slice(built, first, mine);
        in.get_vector(placements);
        if (placements.size() != walls_.size() || static_cast<std::uint64_t>(dims[0]) * dims[1] * dims[2] != ranks)
            throw std::runtime_error("checkpoint: corrupt decomposition block");
    }
    if (!exchange_.needed()) {  // one process, no periodic axis: every particle here
        restore_histories(histories, true);
        return;
    }
    if (!same_ranks) {
        // on another number of ranks: the decomposition is made afresh at the first step, and
        // the particles go to their owners with the histories they carry
        exchange_.keep_pending(std::move(histories));
        search_.discard();
        return;
    }
    // as many ranks: this rank's particles in their saved order, the saved cuts
    Decomposition d(comm, config_.periodic, config_.domain_min, config_.domain_max, dims);
    for (int a = 0; a < 3; ++a) {
        if (cuts[a].size() != static_cast<std::size_t>(dims[a]) + 1)
            throw std::runtime_error("checkpoint: corrupt decomposition cuts");
        d.set_cuts(a, cuts[a]);
    }
    exchange_.adopt(std::move(d));
    if (!lists) {
        exchange_.keep_pending(std::move(histories));
        search_.discard();
        return;
    }
    // the ghosts and lists the uninterrupted run has: made from the positions at its last
    // build, then given the current positions
    update_contact_reach();
    std::swap_ranges(built.begin(), built.end(), particles_.position.begin());
    exchange_.halo()->borders(particles_, exchange_.reach(search_, config_.skin));
    search_.discard();
    search_.rebuild(particles_, walls_, exchange_.max_radius());
    search_.set_wall_placements_at_build(placements);
    restore_histories(histories, false);
    std::swap_ranges(built.begin(), built.end(), particles_.position.begin());
    exchange_.halo()->forward(particles_);
}

}  // namespace demmat
