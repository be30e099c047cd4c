#include "demmat/sim/inserter.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include "demmat/sim/world.hpp"

namespace demmat {

namespace {

// The particles near the region and those placed this step, binned in cells at least as wide
// as the largest sum of two radii, so that a candidate is checked against 27 cells only.
class LocalGrid {
public:
    LocalGrid(const Vec3& lo, const Vec3& hi, double reach) : lo_(lo - Vec3{reach, reach, reach}) {
        const Vec3 extent = hi - lo + Vec3{2 * reach, 2 * reach, 2 * reach};
        double h = reach;
        // at most about 2^21 cells, whatever the region (a wide region of small grains)
        for (;;) {
            std::size_t total = 1;
            for (int a = 0; a < 3; ++a) {
                n_[a] = std::max<std::size_t>(1, static_cast<std::size_t>(extent[a] / h));
                total *= n_[a];
            }
            if (total <= (std::size_t{1} << 21)) break;
            h *= 1.5;
        }
        for (int a = 0; a < 3; ++a) width_[a] = extent[a] / static_cast<double>(n_[a]);
        cells_.resize(n_[0] * n_[1] * n_[2]);
    }
    void add(const Vec3& x, double r) {
        cells_[cell(x)].push_back(static_cast<std::uint32_t>(position_.size()));
        position_.push_back(x);
        radius_.push_back(r);
    }
    // true when a sphere (x, r) overlaps none of the particles held
    bool clear(const Vec3& x, double r) const {
        std::size_t c[3];
        for (int a = 0; a < 3; ++a) c[a] = coordinate(x, a);
        for (std::size_t i = c[0] > 0 ? c[0] - 1 : 0; i <= std::min(c[0] + 1, n_[0] - 1); ++i)
            for (std::size_t j = c[1] > 0 ? c[1] - 1 : 0; j <= std::min(c[1] + 1, n_[1] - 1); ++j)
                for (std::size_t k = c[2] > 0 ? c[2] - 1 : 0; k <= std::min(c[2] + 1, n_[2] - 1); ++k)
                    for (std::uint32_t q : cells_[(i * n_[1] + j) * n_[2] + k]) {
                        const double s = r + radius_[q];
                        if (norm2(x - position_[q]) < s * s) return false;
                    }
        return true;
    }

private:
    std::size_t coordinate(const Vec3& x, int a) const {
        const double f = std::floor((x[a] - lo_[a]) / width_[a]);
        if (!(f > 0)) return 0;
        return std::min(static_cast<std::size_t>(f), n_[a] - 1);
    }
    std::size_t cell(const Vec3& x) const {
        return (coordinate(x, 0) * n_[1] + coordinate(x, 1)) * n_[2] + coordinate(x, 2);
    }
    Vec3 lo_;
    std::size_t n_[3] = {1, 1, 1};
    double width_[3] = {1, 1, 1};
    std::vector<std::vector<std::uint32_t>> cells_;
    std::vector<Vec3> position_;
    std::vector<double> radius_;
};

struct Sphere {
    Vec3 centre;
    double radius;
};

}  // namespace

Inserter::Inserter(const InsertSpec& spec, std::uint64_t stage, std::uint64_t entry)
    : spec_(spec), rng_([&] {
          std::seed_seq seq{static_cast<std::uint32_t>(spec.seed), static_cast<std::uint32_t>(spec.seed >> 32),
                            static_cast<std::uint32_t>(stage), static_cast<std::uint32_t>(entry)};
          return Rng(seq);
      }()) {}

// The world's own expression (World::checked_mass), so that the mass counted is the mass added.
double Inserter::mass_of(double r) const { return spec_.density * 4.0 / 3.0 * M_PI * r * r * r; }

bool Inserter::finished() const {
    if (spec_.max_count > 0 && inserted_ >= spec_.max_count) return true;
    return spec_.max_mass > 0 && pending_radius_ > 0 && inserted_mass_ + mass_of(pending_radius_) > spec_.max_mass;
}

void Inserter::before_step(World& world, std::uint64_t stage_step) {
    const double t_end = world.dt() * static_cast<double>(stage_step + 1);
    // 1e-9: a rate and step whose product is an integer (500/s for 2000 steps of 1e-6 s) count it
    // whatever the rounding of the product
    const double due = spec_.count_rate > 0 ? std::floor(spec_.count_rate * t_end + 1e-9) : 0.0;
    const double target_mass = spec_.mass_rate * t_end;
    const auto wants_more = [&] {
        if (spec_.count_rate > 0) {
            if (!(static_cast<double>(inserted_) < due)) return false;
            if (pending_radius_ == 0) pending_radius_ = spec_.radius.sample(rng_);
        } else {
            if (pending_radius_ == 0) pending_radius_ = spec_.radius.sample(rng_);
            if (!(inserted_mass_ + mass_of(pending_radius_) <= target_mass * (1 + 1e-12))) return false;
        }
        return !finished();
    };
    shortfall_ = 0;
    if (!wants_more()) return;

    const Vec3 lo = spec_.region_min, hi = spec_.region_max;
    const auto& p = world.particles();
    const Comm& comm = world.comm();
    double largest = 0;
    for (std::size_t i = 0; i < p.size(); ++i) largest = std::max(largest, p.radius[i]);
    const double reach = std::max(2 * spec_.radius.largest(), comm.max(largest) + spec_.radius.largest());
    LocalGrid grid(lo, hi, reach);
    // the spheres near the region, every rank's when distributed, so that every rank draws and
    // places the same particles: owned ones only (a ghost's position is the one of the last
    // force evaluation, behind its owner's after a corrector), with their images across the
    // periodic faces made here
    const WorldConfig& config = world.config();
    std::vector<Sphere> near;
    const double margin = largest + spec_.radius.largest();
    const auto add_if_near = [&](const Vec3& x, double r) {
        if (x.x > lo.x - margin && x.x < hi.x + margin && x.y > lo.y - margin && x.y < hi.y + margin &&
            x.z > lo.z - margin && x.z < hi.z + margin)
            near.push_back({x, r});
    };
    for (std::size_t i = 0; i < p.owned; ++i)
        for (int sx = -1; sx <= 1; ++sx)
            for (int sy = -1; sy <= 1; ++sy)
                for (int sz = -1; sz <= 1; ++sz) {
                    const int shift[3] = {sx, sy, sz};
                    Vec3 x = p.position[i];
                    bool image = true;
                    for (int a = 0; a < 3 && image; ++a) {
                        if (shift[a] == 0) continue;
                        image = config.periodic[a];
                        x[a] += shift[a] * (config.domain_max[a] - config.domain_min[a]);
                    }
                    if (image) add_if_near(x, p.radius[i]);
                }
    if (comm.distributed()) {
        const auto* bytes = reinterpret_cast<const char*>(near.data());
        Bytes all;
        comm.gather(Bytes(bytes, bytes + near.size() * sizeof(Sphere)),
                    [&](int, const Bytes& b) { all.insert(all.end(), b.begin(), b.end()); });
        comm.broadcast(all);
        near.resize(all.size() / sizeof(Sphere));
        if (!all.empty()) std::memcpy(static_cast<void*>(near.data()), all.data(), all.size());
    }
    for (const Sphere& q : near) grid.add(q.centre, q.radius);
    const auto walls_clear = [&](const Vec3& x, double r) {
        for (const auto& w : world.walls())
            if (w.proximity(x).distance < r) return false;
        return true;
    };

    std::vector<ParticleDef> made;
    bool blocked = false;
    do {
        const double r = pending_radius_;
        bool placed = false;
        Vec3 x;
        for (std::uint64_t a = 0; a < spec_.attempts && !placed; ++a) {
            const double u0 = rng_.uniform(), u1 = rng_.uniform(), u2 = rng_.uniform();
            x = Vec3{lo.x + r + (hi.x - lo.x - 2 * r) * u0, lo.y + r + (hi.y - lo.y - 2 * r) * u1,
                     lo.z + r + (hi.z - lo.z - 2 * r) * u2};
            placed = grid.clear(x, r) && walls_clear(x, r);
        }
        if (!placed) {
            blocked = true;  // the region is full for now: the rest waits for the next step
            break;
        }
        ParticleDef d;
        d.position = x;
        d.radius = r;
        d.material = spec_.material;
        d.velocity = spec_.velocity;
        if (spec_.velocity_jitter > 0) {
            const double j0 = rng_.uniform(), j1 = rng_.uniform(), j2 = rng_.uniform();
            d.velocity += spec_.velocity_jitter * Vec3{2 * j0 - 1, 2 * j1 - 1, 2 * j2 - 1};
        }
        made.push_back(d);
        grid.add(x, r);
        ++inserted_;
        inserted_mass_ += mass_of(r);
        pending_radius_ = 0;
    } while (wants_more());
    if (!made.empty()) world.insert_particles(made);
    if (blocked) {
        if (spec_.count_rate > 0) {
            double left = due - static_cast<double>(inserted_);
            if (spec_.max_count > 0) left = std::min(left, static_cast<double>(spec_.max_count - inserted_));
            shortfall_ = static_cast<std::uint64_t>(std::max(left, 1.0));
        } else {
            double goal = target_mass;
            if (spec_.max_mass > 0) goal = std::min(goal, spec_.max_mass);
            shortfall_ = std::max<std::uint64_t>(
                1, static_cast<std::uint64_t>((goal - inserted_mass_) / mass_of(pending_radius_)));
        }
    }
}

void Inserter::save_state(BinaryWriter& out) const {
    out.put_string(rng_.state());
    out.put(inserted_);
    out.put(inserted_mass_);
    out.put(pending_radius_);
    out.put(shortfall_);
}

void Inserter::load_state(BinaryReader& in) {
    try {
        rng_.restore(in.get_string());
    } catch (const std::runtime_error& e) {
        throw std::runtime_error(std::string("checkpoint: an inserter's ") + e.what());
    }
    inserted_ = in.get<std::uint64_t>();
    inserted_mass_ = in.get<double>();
    pending_radius_ = in.get<double>();
    shortfall_ = in.get<std::uint64_t>();
}

}  // namespace demmat
