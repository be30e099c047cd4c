#include "demmat/io/run_output.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>
#include <stdexcept>

#include "demmat/io/frame_format.hpp"
#include "demmat/io/series_format.hpp"
#include "demmat/sim/observables.hpp"

namespace demmat::io {

namespace fs = std::filesystem;

namespace {
// output.energy_budget's columns (docs/models.md "Energy budget"), J
constexpr const char* kBudgetColumns[] = {
    "gravitational_energy", "normal_spring_energy", "tangential_spring_energy", "rolling_spring_energy",
    "dissipated_normal_damping", "dissipated_tangential_damping", "dissipated_friction", "dissipated_rolling",
    "wall_work", "stiffening_work", "energy_balance"};

// A scenario that pours particles has an `insert_shortfall` column beside `inserted`.
bool pours(const Scenario& s) {
    return std::any_of(s.stages.begin(), s.stages.end(), [](const StageSpec& st) { return !st.insert.empty(); });
}
// One that pours or removes (a domain) has the masses of both, `removed_mass` and `inserted_mass`.
bool exchanges_mass(const Scenario& s) {
    const WorldConfig& w = s.world;
    return pours(s) || (w.domain_min.x <= w.domain_max.x && w.domain_min.y <= w.domain_max.y &&
                        w.domain_min.z <= w.domain_max.z);
}
}  // namespace

RunOutput::RunOutput(std::string directory, const Scenario& scenario, const World& world, bool resume)
    : dir_(std::move(directory)),
      scenario_(scenario),
      comm_(world.comm()),
      series_(csv_series(dir_, comm_.is_root())) {
    for (auto& format : frame_formats()) {
        const std::string pvd = (fs::path(dir_) / (format->name() + ".pvd")).string();
        const bool enabled = format->enabled(scenario);
        frame_kinds_.push_back({std::move(format), PvdCollection(pvd), enabled});
    }
    // a mesh, an STL file or a tool of several polygons alike, is one wall with one set of columns
    for (const auto& w : world.walls()) {
        auto it = std::find(wall_bases_.begin(), wall_bases_.end(), w.name());
        if (it == wall_bases_.end()) {
            wall_bases_.push_back(w.name());
            it = wall_bases_.end() - 1;
        }
        wall_base_of_.push_back(static_cast<std::size_t>(it - wall_bases_.begin()));
    }
    // a wall that turns has a column more: its torque about its axis (Wall::axis_torque)
    wall_turns_.assign(wall_bases_.size(), false);
    for (std::size_t w = 0; w < world.walls().size(); ++w)
        if (!(world.walls()[w].def().axis == Vec3{})) wall_turns_[wall_base_of_[w]] = true;
    for (const auto& [group, members] : scenario.output.wall_groups) {
        const bool is_wall = std::find(wall_bases_.begin(), wall_bases_.end(), group) != wall_bases_.end();
        // a group that is just the wall of its name already has its columns
        if (is_wall && members.size() == 1 && members.front() == group) continue;
        if (is_wall)
            throw std::invalid_argument(fmt::format("output.groups: '{}' is a wall's name; a group needs a name of its own",
                                                    group));
        std::vector<std::size_t> idx;
        for (const auto& m : members)
            idx.push_back(static_cast<std::size_t>(std::find(wall_bases_.begin(), wall_bases_.end(), m) - wall_bases_.begin()));
        groups_.emplace_back(group, idx);
    }
    for (ParticleId id : scenario.output.track) {
        // distributed, the particle is on one rank (found there at the first row)
        const auto slot = world.find(id);
        if (comm_.sum(std::uint64_t{slot >= 0}) == 0)
            throw std::invalid_argument(fmt::format("output.track: no particle with id {}", id));
        tracked_.push_back(id);
        tracked_slot_.push_back(slot);
    }
    crossed_.assign(2 * scenario.output.counters.size(), 0.0);
    if (resume) return;  // restore() reopens the series where the checkpoint left it
    std::vector<std::string> columns = {"time", "step", "stage", "dt", "kinetic_energy", "rotational_energy",
                                        "contacts", "sliding", "max_overlap_ratio", "stiffness_scale", "removed",
                                        "inserted"};
    if (pours(scenario)) columns.push_back("insert_shortfall");
    if (exchanges_mass(scenario)) columns.insert(columns.end(), {"removed_mass", "inserted_mass"});
    const auto vector_columns = [&](const std::string& name) {
        for (const char* c : {"fx", "fy", "fz", "tx", "ty", "tz"}) columns.push_back(fmt::format("{}_{}", name, c));
    };
    for (std::size_t b = 0; b < wall_bases_.size(); ++b) {
        vector_columns(wall_bases_[b]);
        if (wall_turns_[b]) columns.push_back(fmt::format("{}_taxis", wall_bases_[b]));
    }
    for (const auto& g : groups_) vector_columns(g.first);
    for (const auto& c : scenario.output.counters)
        columns.insert(columns.end(), {fmt::format("{}_crossed", c.name), fmt::format("{}_crossed_mass", c.name)});
    for (ParticleId id : scenario.output.track)
        for (const char* c : {"x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz"})
            columns.push_back(fmt::format("p{}_{}", id, c));
    if (scenario.output.energy_budget) columns.insert(columns.end(), std::begin(kBudgetColumns), std::end(kBudgetColumns));
    series_->begin(columns);
}

RunOutput::~RunOutput() = default;

void RunOutput::stage_begin(World& world, const std::string& stage, std::optional<double> frame_interval) {
    stage_ = stage;
    if (resumed_) {  // the same stage, continued: the schedule was restored
        resumed_ = false;
        return;
    }
    frame_interval_ = frame_interval.value_or(scenario_.output.vtk_interval);
    const double t = world.time();
    if (frames_ == 0) {
        write_frame(world);
        write_series_row(world);
    }
    next_frame_ = frame_interval_ > 0 ? last_frame_time_ + frame_interval_ : std::numeric_limits<double>::infinity();
    if (next_frame_ <= t) next_frame_ = t + frame_interval_;
    next_row_ = scenario_.output.series_interval > 0 ? last_row_time_ + scenario_.output.series_interval : 0;
}

// A particle crossed a counter's plane in the last step when its centre now and a step back along
// its velocity, x - v dt, lie on the two sides: +1 (and its mass) along the normal, -1 against.
// Stateless, so a resumed run counts as the uninterrupted one; a particle that crosses and
// leaves the domain in the same step is removed before it is seen (keep the plane a step's
// travel inside the domain).
void RunOutput::count_crossings(const World& world) {
    const auto& p = world.particles();
    const double dt = world.dt();
    for (std::size_t c = 0; c < scenario_.output.counters.size(); ++c) {
        const auto& plane = scenario_.output.counters[c];
        double count = 0, mass = 0;
        for (std::size_t i = 0; i < p.owned; ++i) {
            const double now = dot(p.position[i] - plane.point, plane.normal);
            const double before = now - dt * dot(p.velocity[i], plane.normal);
            const int side = (now >= 0) - (before >= 0);
            count += side;
            mass += side * p.mass[i];
        }
        crossed_[2 * c] += count;
        crossed_[2 * c + 1] += mass;
    }
}

void RunOutput::after_step(World& world) {
    if (!crossed_.empty()) count_crossings(world);
    const double t = world.time(), half = 0.5 * world.dt();
    ++steps_since_row_;
    const double si = scenario_.output.series_interval;
    if (si > 0 ? t >= next_row_ - half : steps_since_row_ >= 100) {
        write_series_row(world);
        if (si > 0) next_row_ += si * std::max(1.0, std::floor((t - next_row_ + half) / si) + 1);
    }
    if (t >= next_frame_ - half) {
        write_frame(world);
        next_frame_ += frame_interval_ * std::max(1.0, std::floor((t - next_frame_ + half) / frame_interval_) + 1);
    }
}

void RunOutput::stage_end(World& world, std::optional<bool> frame_at_end) {
    if (frame_at_end.value_or(scenario_.output.frame_at_stage_end) && world.time() != last_frame_time_)
        write_frame(world);
}

void RunOutput::finish(World& world) {
    if (world.time() != last_row_time_) write_series_row(world);
    if (world.time() != last_frame_time_) write_frame(world);
    series_->close();
}

void RunOutput::write_series_row(World& world) {
    world.prepare();  // distributed: each rank its own particles from here on
    const auto& p = world.particles();
    const Observables o = observe(world);
    using V = SeriesValue;
    std::vector<V> row = {V::of(world.time()),
                          V::of_count(world.step_count()),
                          V::of_word(stage_),
                          V::of(world.dt(), 6),
                          V::of(o.kinetic),
                          V::of(o.rotational),
                          V::of_count(o.contacts),
                          V::of_count(o.sliding),
                          V::of(o.max_overlap_ratio, 6),
                          V::of(world.stiffness_scale(), 6),
                          V::of_count(world.removed()),
                          V::of_count(world.inserted())};
    if (pours(scenario_)) row.push_back(V::of_count(world.insertion_shortfall()));
    if (exchanges_mass(scenario_)) row.insert(row.end(), {V::of(world.removed_mass()), V::of(world.inserted_mass())});
    std::vector<Vec3> force(wall_bases_.size()), torque(wall_bases_.size());
    std::vector<double> axis_torque(wall_bases_.size(), 0.0);
    for (std::size_t w = 0; w < world.walls().size(); ++w) {
        force[wall_base_of_[w]] += world.walls()[w].force;
        torque[wall_base_of_[w]] += world.walls()[w].torque;
        axis_torque[wall_base_of_[w]] += world.walls()[w].axis_torque();
    }
    const auto put = [&](const Vec3& f, const Vec3& t) {
        for (double x : {f.x, f.y, f.z, t.x, t.y, t.z}) row.push_back(V::of(x));
    };
    for (std::size_t b = 0; b < wall_bases_.size(); ++b) {
        put(force[b], torque[b]);
        if (wall_turns_[b]) row.push_back(V::of(axis_torque[b]));
    }
    for (const auto& [name, members] : groups_) {
        Vec3 f, t;
        for (std::size_t b : members) {
            f += force[b];
            t += torque[b];
        }
        put(f, t);
    }
    if (!crossed_.empty()) {  // each rank counted its own particles
        std::vector<double> total = crossed_;
        comm_.sum(total);
        for (std::size_t c = 0; c < total.size(); c += 2)
            row.insert(row.end(), {V::whole_number(total[c]), V::of(total[c + 1])});
    }
    // a tracked particle's state from the rank that owns it (a sum: the others add zeros)
    std::vector<double> track(10 * tracked_.size(), 0.0);
    for (std::size_t k = 0; k < tracked_.size(); ++k) {
        auto& slot = tracked_slot_[k];
        if (slot < 0 || static_cast<std::size_t>(slot) >= p.owned || p.id[static_cast<std::size_t>(slot)] != tracked_[k])
            slot = world.find(tracked_[k]);
        if (slot < 0) continue;  // elsewhere, or it left the domain
        const auto i = static_cast<std::size_t>(slot);
        const Vec3 &x = p.position[i], &v = p.velocity[i], &w = p.angular_velocity[i];
        const double values[10] = {1.0, x.x, x.y, x.z, v.x, v.y, v.z, w.x, w.y, w.z};
        std::copy(values, values + 10, track.begin() + static_cast<std::ptrdiff_t>(10 * k));
    }
    comm_.sum(track);
    for (std::size_t k = 0; k < tracked_.size(); ++k) {
        const double* t = &track[10 * k];
        const bool left = t[0] == 0.0;  // it left the domain: nan
        for (int c = 1; c < 10; ++c) row.push_back(V::of(left ? std::numeric_limits<double>::quiet_NaN() : t[c]));
    }
    if (scenario_.output.energy_budget) {
        // 15 digits: the balance is read as its change, a small difference of large terms
        const EnergyReport e = world.energies();
        const EnergyBudget& b = world.energy_budget();
        const double balance = world.energy_balance();
        for (double x : {e.gravitational, e.elastic, e.tangential_spring, e.rolling_spring, b.normal_damping,
                         b.tangential_damping, b.friction, b.rolling, b.wall_work, b.stiffening, balance})
            row.push_back(V::of(x, 15));
    }
    series_->row(row);
    last_row_time_ = world.time();
    steps_since_row_ = 0;
    ++rows_;
}


// One frame of one kind: on one process NAME_NNNNNN.EXT; distributed, a piece a rank
// (NAME_NNNNNN_rK.EXT) and, once every rank has written its own, the root's index over them
// (NAME_NNNNNN.INDEX), which the .pvd lists; or the root's whole file, for a kind written whole.
void RunOutput::write_frame(FrameKind& kind, const Frame& frame) {
    const FrameFormat& format = *kind.format;
    const std::string stem = fmt::format("{}_{:06d}", format.name(), frames_), ext = format.extension();
    if (!comm_.distributed() || !format.per_rank()) {
        if (!comm_.is_root()) return;
        format.write((fs::path(dir_) / (stem + "." + ext)).string(), frame);
        kind.pvd.add(frame.time, stem + "." + ext);
        return;
    }
    const auto piece = [&](int r) { return fmt::format("{}_r{}.{}", stem, r, ext); };
    format.write((fs::path(dir_) / piece(comm_.rank())).string(), frame);
    comm_.barrier();
    if (!comm_.is_root()) return;
    std::vector<std::string> pieces;
    for (int r = 0; r < comm_.size(); ++r) pieces.push_back(piece(r));
    const std::string index = stem + "." + format.index_extension();
    format.write_index((fs::path(dir_) / index).string(), pieces);
    kind.pvd.add(frame.time, index);
}

void RunOutput::write_frame(World& world) {
    world.prepare();
    const auto& p = world.particles();
    // planes are drawn across the particles' bounding box (owned particles: ghosts are copies)
    const Observables o = observe(world);
    const Vec3 lo = o.lo, hi = o.hi;
    // the contacts are evaluated for the first kind that reads them, after the kinds before it
    // are written (the lists' refresh may move particles between slots), and freed after the
    // frame: at 10^6 particles they are a third of the run's memory
    std::optional<ContactArrays> contacts;
    for (FrameKind& kind : frame_kinds_) {
        if (!kind.enabled) continue;
        if (kind.format->reads_contacts() && !contacts) contacts = world.contacts();
        write_frame(kind, Frame{world.time(), p, world.walls(), lo, hi, contacts ? &*contacts : nullptr});
    }
    last_frame_time_ = world.time();
    ++frames_;
}

namespace {

void put_entries(BinaryWriter& out, const PvdCollection& pvd) {
    out.put<std::uint64_t>(pvd.entries().size());
    for (const auto& [t, f] : pvd.entries()) {
        out.put(t);
        out.put_string(f);
    }
}

void get_entries(BinaryReader& in, PvdCollection& pvd) {
    std::vector<std::pair<double, std::string>> e(static_cast<std::size_t>(in.get<std::uint64_t>()));
    for (auto& [t, f] : e) {
        t = in.get<double>();
        f = in.get_string();
    }
    pvd.restore(std::move(e));
}

}  // namespace

void RunOutput::save_state(BinaryWriter& out) const {
    series_->flush();
    out.put_string(stage_);
    for (double v : {frame_interval_, next_frame_, next_row_, last_frame_time_, last_row_time_}) out.put(v);
    out.put<std::uint64_t>(frames_);
    out.put<std::uint64_t>(rows_);
    out.put(steps_since_row_);
    out.put(series_->position());
    for (const FrameKind& kind : frame_kinds_) put_entries(out, kind.pvd);
    // the counters over all ranks (collective: every rank saves), held by the root on restore
    if (!crossed_.empty()) {
        std::vector<double> total = crossed_;
        comm_.sum(total);
        for (double v : total) out.put(v);
    }
}

void RunOutput::restore(BinaryReader& in) {
    stage_ = in.get_string();
    for (double* v : {&frame_interval_, &next_frame_, &next_row_, &last_frame_time_, &last_row_time_}) *v = in.get<double>();
    frames_ = static_cast<std::size_t>(in.get<std::uint64_t>());
    rows_ = static_cast<std::size_t>(in.get<std::uint64_t>());
    steps_since_row_ = in.get<std::uint64_t>();
    series_->restore_position(in.get<std::uint64_t>());
    for (FrameKind& kind : frame_kinds_) get_entries(in, kind.pvd);
    for (double& v : crossed_) v = comm_.is_root() ? in.get<double>() : (in.get<double>(), 0.0);
    resumed_ = true;
}

// The frames numbered `first` and later: written after the checkpoint by the attempt that
// died. The continued run writes them again, but under another rank count by other names (a
// .vtu for a .pvtu and its pieces _rK, or fewer pieces), which would stay beside the new ones.
void RunOutput::remove_frames_from(std::size_t first) const {
    // the names and extensions of every kind (a kind the scenario no longer writes included)
    std::vector<std::string> stems, extensions;
    for (const FrameKind& kind : frame_kinds_) {
        stems.push_back(kind.format->name() + "_");
        for (const std::string& e : {kind.format->extension(), kind.format->index_extension()})
            if (!e.empty()) extensions.push_back("." + e);
    }
    std::error_code ec;
    std::vector<fs::path> stale;
    for (const auto& entry : fs::directory_iterator(dir_, ec)) {
        const std::string name = entry.path().filename().string();
        std::size_t prefix = 0;
        for (const std::string& stem : stems)
            if (name.rfind(stem, 0) == 0) prefix = stem.size();
        if (prefix == 0 || name.size() < prefix + 6) continue;
        const std::string digits = name.substr(prefix, 6), rest = name.substr(prefix + 6);
        if (!std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) continue;
        // NNNNNN.ext, or NNNNNN_rK.ext (a rank's piece)
        const auto dot = rest.find('.');
        const std::string ext = dot == std::string::npos ? "" : rest.substr(dot), piece = rest.substr(0, std::min(dot, rest.size()));
        if (!piece.empty() && piece.rfind("_r", 0) != 0) continue;
        if (std::find(extensions.begin(), extensions.end(), ext) == extensions.end()) continue;
        if (std::stoul(digits) >= first) stale.push_back(entry.path());
    }
    for (const auto& path : stale) {
        fs::remove(path, ec);
        if (ec) throw std::runtime_error(fmt::format("{}: cannot remove a frame the checkpoint made stale: {}",
                                                     path.string(), ec.message()));
    }
}

void RunOutput::continue_files() {
    if (!comm_.is_root()) return;
    series_->continue_at_position();
    remove_frames_from(frames_);
    // only the lists of the kinds the run writes (a resumed run made an empty contacts.pvd before)
    for (const FrameKind& kind : frame_kinds_)
        if (kind.enabled) kind.pvd.rewrite();
}

}  // namespace demmat::io
