#include "demmat/io/particle_sources.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fmt/format.h>
#include <fstream>
#include <map>
#include <stdexcept>
#include <unordered_map>

#include "demmat/io/input_file.hpp"

namespace demmat::io {


std::size_t lattice_fill(const Vec3& lo, const Vec3& hi, const RadiusDistribution& radius, double spacing,
                         int material, Rng& rng, std::size_t max_count, double jitter, int up, const ParticleSink& emit,
                         std::size_t limit) {
    const double rmax = radius.largest();
    std::size_t n[3];
    double first[3];
    for (int a = 0; a < 3; ++a) {
        const double room = hi[a] - lo[a] - 2 * rmax;
        if (room < -1e-12 * rmax)
            throw std::runtime_error(fmt::format("the region is thinner ({:g} m) than the largest diameter ({:g} m) "
                                                 "along axis {}", hi[a] - lo[a], 2 * rmax, "xyz"[a]));
        n[a] = static_cast<std::size_t>(std::floor(std::max(0.0, room) / spacing + 1e-9)) + 1;
        first[a] = 0.5 * (lo[a] + hi[a]) - 0.5 * static_cast<double>(n[a] - 1) * spacing;
    }
    const double sites = static_cast<double>(n[0]) * static_cast<double>(n[1]) * static_cast<double>(n[2]);
    if (std::min(sites, max_count ? static_cast<double>(max_count) : sites) > static_cast<double>(limit))
        throw std::runtime_error(fmt::format("the lattice would hold {:.3g} particles, more than the limit of {}",
                                             sites, limit));
    // a count beyond the sites was cut to them without a word: the bed would hold fewer
    // particles than the scenario says
    if (max_count && static_cast<double>(max_count) > sites)
        throw std::runtime_error(fmt::format("count = {} does not fit: the region holds {} x {} x {} = {:.0f} lattice sites "
                                             "of spacing {:g} m (enlarge the region, or give count = 0 to fill it)",
                                             max_count, n[0], n[1], n[2], sites, spacing));
    // fill along the up axis last, so a count limit leaves complete lower layers
    const int a0 = (up + 1) % 3, a1 = (up + 2) % 3;
    std::size_t made = 0;
    for (std::size_t k = 0; k < n[up]; ++k)
        for (std::size_t j = 0; j < n[a1]; ++j)
            for (std::size_t i = 0; i < n[a0]; ++i) {
                if (max_count && made >= max_count) return made;
                double c[3];
                c[a0] = first[a0] + static_cast<double>(i) * spacing;
                c[a1] = first[a1] + static_cast<double>(j) * spacing;
                c[up] = first[up] + static_cast<double>(k) * spacing;
                ParticleDef d;
                d.position = {c[0], c[1], c[2]};
                d.radius = radius.sample(rng);
                d.material = material;
                d.velocity = {rng.uniform(-jitter, jitter), rng.uniform(-jitter, jitter), rng.uniform(-jitter, jitter)};
                emit(d);
                ++made;
            }
    return made;
}

std::vector<ParticleDef> random_fill(const Vec3& lo, const Vec3& hi, std::size_t count,
                                     const RadiusDistribution& radius, int material, Rng& rng, std::size_t attempts,
                                     const GenerationLimits& limits) {
    const double rmax = radius.largest(), cell = 2 * rmax;
    if (count > limits.max_particles)
        throw std::runtime_error(fmt::format("{} particles is more than the limit of {}", count, limits.max_particles));
    // random sequential insertion jams near a solid fraction of 0.38 (Feder 1980): refuse what cannot fit
    const double rmin = radius.kind == RadiusDistribution::Kind::constant ? radius.value : radius.min;
    const double volume = (hi.x - lo.x) * (hi.y - lo.y) * (hi.z - lo.z);
    if (static_cast<double>(count) * 4.0 / 3.0 * M_PI * rmin * rmin * rmin > 0.38 * volume)
        throw std::runtime_error(fmt::format("{} particles of radius >= {:g} m cannot be placed at random in a region of "
                                             "{:.4g} m^3 (random insertion jams near a solid fraction of 0.38)",
                                             count, rmin, volume));
    std::unordered_map<std::int64_t, std::vector<std::size_t>> grid;
    const auto key = [&](long x, long y, long z) { return (x * 73856093L) ^ (y * 19349663L) ^ (z * 83492791L); };
    const auto coord = [&](double v, int a) { return static_cast<long>(std::floor((v - lo[a]) / cell)); };
    std::vector<ParticleDef> out;
    std::size_t tries = 0;
    const std::size_t limit = std::min<std::size_t>(attempts * std::max<std::size_t>(count, 1), limits.max_insertion_tries);
    while (out.size() < count) {
        if (++tries > limit)
            throw std::runtime_error(fmt::format("placed only {} of {} particles without overlap after {} attempts: "
                                                 "the region is too small for them", out.size(), count, limit));
        const double r = radius.sample(rng);
        Vec3 x;
        bool fits = true;
        for (int a = 0; a < 3 && fits; ++a) fits = hi[a] - lo[a] >= 2 * r;
        if (!fits) throw std::runtime_error("the region is thinner than a particle diameter");
        x = {rng.uniform(lo.x + r, hi.x - r), rng.uniform(lo.y + r, hi.y - r), rng.uniform(lo.z + r, hi.z - r)};
        const long cx = coord(x.x, 0), cy = coord(x.y, 1), cz = coord(x.z, 2);
        bool free = true;
        for (long dz = -1; dz <= 1 && free; ++dz)
            for (long dy = -1; dy <= 1 && free; ++dy)
                for (long dx = -1; dx <= 1 && free; ++dx) {
                    const auto it = grid.find(key(cx + dx, cy + dy, cz + dz));
                    if (it == grid.end()) continue;
                    for (std::size_t k : it->second) {
                        const double reach = r + out[k].radius;
                        if (norm2(out[k].position - x) < reach * reach) {
                            free = false;
                            break;
                        }
                    }
                }
        if (!free) continue;
        ParticleDef d;
        d.position = x;
        d.radius = r;
        d.material = material;
        grid[key(cx, cy, cz)].push_back(out.size());
        out.push_back(d);
    }
    return out;
}

namespace {

// A row's fields: split at commas (blanks around a field dropped), or, in a file whose header
// has no comma, at runs of blanks (the whitespace-separated exchange format, `Radius X Y Z`).
std::vector<std::string> split_fields(const std::string& line, bool commas) {
    std::vector<std::string> out;
    std::string cur;
    bool in_field = false;
    for (char c : line) {
        const bool blank = c == ' ' || c == '\t' || c == '\r';
        if (commas ? c == ',' : (blank && in_field)) {
            out.push_back(cur);
            cur.clear();
            in_field = false;
        } else if (!blank) {
            cur += c;
            in_field = true;
        }
    }
    if (commas || in_field) out.push_back(cur);
    return out;
}

std::string lower(std::string s) {
    for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

}  // namespace

std::size_t read_particle_csv(const std::string& path, int material, const ParticleSink& emit) {
    if (exists_but_not_regular(path))
        throw std::runtime_error(fmt::format("{}: not a regular file", path));
    std::ifstream in(path);
    if (!in) throw std::runtime_error(fmt::format("{}: cannot open the particle file", path));
    std::string line;
    int lineno = 0;
    std::map<std::string, std::size_t> col;
    bool commas = true;
    while (std::getline(in, line)) {
        ++lineno;
        if (line.empty() || line[0] == '#') continue;
        commas = line.find(',') != std::string::npos;
        const auto names = split_fields(line, commas);
        for (std::size_t k = 0; k < names.size(); ++k) col[lower(names[k])] = k;  // `Radius` is `radius`
        break;
    }
    for (const char* required : {"x", "y", "z", "radius"})
        if (!col.count(required))
            throw std::runtime_error(fmt::format("{}:{}: the header must name the column '{}' (x, y, z, radius required; "
                                                 "vx, vy, vz, wx, wy, wz, id optional; separated by commas, or by "
                                                 "blanks in a file whose header has no comma)", path, lineno, required));
    std::size_t made = 0;
    while (std::getline(in, line)) {
        ++lineno;
        if (line.empty() || line[0] == '#') continue;
        const auto fields = split_fields(line, commas);
        const auto value = [&](const std::string& name, double fallback) {
            const auto it = col.find(name);
            if (it == col.end()) return fallback;
            if (it->second >= fields.size())
                throw std::runtime_error(fmt::format("{}:{}: missing column '{}'", path, lineno, name));
            const std::string& f = fields[it->second];
            double v = 0;
            const auto [ptr, ec] = std::from_chars(f.data(), f.data() + f.size(), v);
            if (ec != std::errc{} || ptr != f.data() + f.size() || !std::isfinite(v))
                throw std::runtime_error(fmt::format("{}:{}: column '{}': expected a finite number, got '{}'", path,
                                                     lineno, name, clipped(f)));
            return v;
        };
        ParticleDef d;
        d.position = {value("x", 0), value("y", 0), value("z", 0)};
        d.radius = value("radius", 0);
        if (!(d.radius > 0))
            throw std::runtime_error(fmt::format("{}:{}: radius must be > 0 m, got {}", path, lineno, d.radius));
        d.velocity = {value("vx", 0), value("vy", 0), value("vz", 0)};
        d.angular_velocity = {value("wx", 0), value("wy", 0), value("wz", 0)};
        d.id = static_cast<ParticleId>(value("id", -1));
        d.material = material;
        emit(d);
        ++made;
    }
    if (made == 0) throw std::runtime_error(fmt::format("{}: no particles in the file", path));
    return made;
}

}  // namespace demmat::io
