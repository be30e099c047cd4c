#include "demmat/parallel/halo.hpp"

#include <algorithm>
#include <cstring>
#include <type_traits>

namespace demmat {

namespace {


template <class T>
void put(Bytes& b, const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const std::size_t at = b.size();
    b.resize(at + sizeof(T));
    std::memcpy(b.data() + at, &v, sizeof(T));
}

template <class T>
T take(const Bytes& b, std::size_t& at) {
    T v;
    std::memcpy(&v, b.data() + at, sizeof(T));
    at += sizeof(T);
    return v;
}

// The bytes of one particle's every field, in for_each_array order.
void put_particle(Bytes& b, ParticleStore& p, std::size_t i) {
    p.for_each_array([&](auto& a) { put(b, a[i]); });
}

void take_particle(const Bytes& b, std::size_t& at, ParticleStore& p) {
    p.for_each_array([&](auto& a) { a.push_back(take<typename std::decay_t<decltype(a)>::value_type>(b, at)); });
    p.owned = p.size();
}

// What a ghost needs: the geometry's inputs; the rest follows from them as for the owner.
struct GhostState {
    ParticleId id;
    double radius, mass;
    std::int64_t material;
    Vec3 position, velocity, angular_velocity;
};

}  // namespace

bool Halo::settled(const ParticleStore& p) const {
    bool out = false;
    for (int a = 0; a < 3 && !out; ++a) {
        if (!dec_.exchanges_along(a)) continue;
        const double lo = dec_.lower(a), hi = dec_.upper(a);
        for (std::size_t i = 0; i < p.owned && !out; ++i) out = p.position[i][a] < lo || p.position[i][a] >= hi;
    }
    return !comm_.any(out);
}

void Halo::exchange(ParticleStore& p, std::vector<KeyedHistory>& contacts, std::vector<KeyedMeshSlot>& mesh) {
    for (int a = 0; a < 3; ++a) {
        if (!dec_.exchanges_along(a)) continue;
        const double lo = dec_.lower(a), hi = dec_.upper(a);
        if (dec_.dims(a) == 1) {  // periodic onto itself: wrap in place
            const double period = dec_.period(a);
            for (std::size_t i = 0; i < p.owned; ++i) {
                double& x = p.position[i][a];
                if (x < lo) x += period;
                else if (x >= hi) x -= period;
            }
            continue;
        }
        // who leaves, and which way (sorted by id, to find the records each one carries)
        std::vector<std::pair<ParticleId, int>> leaving;
        std::vector<std::size_t> slots;
        for (std::size_t i = 0; i < p.owned; ++i) {
            const double x = p.position[i][a];
            if (x < lo || x >= hi) {
                leaving.emplace_back(p.id[i], x < lo ? 0 : 1);
                slots.push_back(i);
            }
        }
        Bytes out[2];
        std::uint64_t n_out[2] = {0, 0};
        for (int dir = 0; dir < 2; ++dir) put<std::uint64_t>(out[dir], 0);  // particle count, set below
        for (std::size_t k = 0; k < slots.size(); ++k) {
            const std::size_t i = slots[k];
            const int dir = leaving[k].second;
            p.position[i][a] += dec_.shift(a, dir);
            put_particle(out[dir], p, i);
            ++n_out[dir];
        }
        std::sort(leaving.begin(), leaving.end());
        const auto direction_of = [&](ParticleId id) {
            const auto it = std::lower_bound(leaving.begin(), leaving.end(), std::pair<ParticleId, int>{id, -1});
            return it != leaving.end() && it->first == id ? it->second : -1;
        };
        // the records that go with them, taken out of this rank's
        const auto move_records = [&](auto& records) {
            std::uint64_t n[2] = {0, 0};
            Bytes part[2];
            std::size_t kept = 0;
            for (std::size_t r = 0; r < records.size(); ++r) {
                const int dir = direction_of(records[r].carrier());
                if (dir < 0) {
                    records[kept++] = records[r];
                    continue;
                }
                put(part[dir], records[r]);
                ++n[dir];
            }
            records.resize(kept);
            for (int dir = 0; dir < 2; ++dir) {
                put(out[dir], n[dir]);
                out[dir].insert(out[dir].end(), part[dir].begin(), part[dir].end());
            }
        };
        move_records(contacts);
        move_records(mesh);
        for (int dir = 0; dir < 2; ++dir) std::memcpy(out[dir].data(), &n_out[dir], sizeof(std::uint64_t));
        std::sort(slots.begin(), slots.end(), std::greater<>());
        for (std::size_t i : slots) p.swap_remove(i);
        // to the rank below, from the rank above; then the other way
        for (int dir = 0; dir < 2; ++dir) {
            Bytes in;
            comm_.exchange(dec_.neighbor(a, dir), out[dir], dec_.neighbor(a, 1 - dir), in);
            if (in.empty()) continue;  // an open end: nothing from there
            std::size_t at = 0;
            const auto n = take<std::uint64_t>(in, at);
            for (std::uint64_t k = 0; k < n; ++k) take_particle(in, at, p);
            for (std::uint64_t k = 0, m = take<std::uint64_t>(in, at); k < m; ++k)
                contacts.push_back(take<KeyedHistory>(in, at));
            for (std::uint64_t k = 0, m = take<std::uint64_t>(in, at); k < m; ++k)
                mesh.push_back(take<KeyedMeshSlot>(in, at));
        }
    }
}

void Halo::borders(ParticleStore& p, double reach) {
    swaps_.clear();
    for (int a = 0; a < 3; ++a) {
        if (!dec_.exchanges_along(a)) continue;
        const std::size_t last = p.size();  // ghosts received along this axis are not sent on along it
        const double lo = dec_.lower(a), hi = dec_.upper(a);
        for (int dir = 0; dir < 2; ++dir) {
            Swap s;
            s.axis = a;
            s.dir = dir;
            s.to = dec_.neighbor(a, dir);
            s.from = dec_.neighbor(a, 1 - dir);
            s.shift = dec_.shift(a, dir);
            s.self = s.to == comm_.rank() && s.from == comm_.rank();
            if (s.to >= 0)
                for (std::size_t i = 0; i < last; ++i) {
                    const double x = p.position[i][a];
                    if (dir == 0 ? x < lo + reach : x >= hi - reach) s.send.push_back(static_cast<std::uint32_t>(i));
                }
            s.first = p.size();
            const auto ghost_of = [&](const GhostState& g) {
                p.append_ghost(g.id, g.radius, g.mass, static_cast<int>(g.material), g.position, g.velocity,
                               g.angular_velocity);
            };
            const auto state_of = [&](std::uint32_t i) {
                GhostState g{p.id[i], p.radius[i], p.mass[i], p.material[i], p.position[i], p.velocity[i],
                             p.angular_velocity[i]};
                g.position[a] += s.shift;
                return g;
            };
            if (s.self) {
                for (std::uint32_t i : s.send) ghost_of(state_of(i));
            } else {
                Bytes out, in;
                out.reserve(s.send.size() * sizeof(GhostState));
                for (std::uint32_t i : s.send) put(out, state_of(i));
                comm_.exchange(s.to, out, s.from, in);
                std::size_t at = 0;
                while (at < in.size()) ghost_of(take<GhostState>(in, at));
            }
            s.count = p.size() - s.first;
            swaps_.push_back(std::move(s));
        }
    }
    ghosts_ = p.size() - p.owned;
}

void Halo::forward(ParticleStore& p) const {
    for (const Swap& s : swaps_) {
        if (s.self) {  // images of this rank's own particles: a shifted copy
            for (std::size_t k = 0; k < s.send.size(); ++k) {
                const std::uint32_t i = s.send[k];
                const std::size_t g = s.first + k;
                p.position[g] = p.position[i];
                p.position[g][s.axis] += s.shift;
                p.velocity[g] = p.velocity[i];
                p.angular_velocity[g] = p.angular_velocity[i];
            }
            continue;
        }
        motion_out_.resize(s.send.size());
        motion_in_.resize(s.count);
        Motion* out = motion_out_.data();
        for (std::size_t k = 0; k < s.send.size(); ++k) {
            const std::uint32_t i = s.send[k];
            out[k] = Motion{p.position[i], p.velocity[i], p.angular_velocity[i]};
            out[k].position[s.axis] += s.shift;
        }
        comm_.exchange_known(s.to, out, motion_out_.size() * sizeof(Motion), s.from, motion_in_.data(),
                             motion_in_.size() * sizeof(Motion));
        const Motion* in = motion_in_.data();
        for (std::size_t k = 0; k < s.count; ++k) {
            p.position[s.first + k] = in[k].position;
            p.velocity[s.first + k] = in[k].velocity;
            p.angular_velocity[s.first + k] = in[k].angular_velocity;
        }
    }
}

void Halo::reverse(ParticleStore& p) const {
    for (auto it = swaps_.rbegin(); it != swaps_.rend(); ++it) {
        const Swap& s = *it;
        const auto add = [&](std::uint32_t i, const Load& l) {
            p.force[i] += l.force;
            p.torque[i] += l.torque;
            p.force_sum[i] += l.force_sum;
            p.contact_count[i] += static_cast<int>(l.contact_count);
        };
        const auto load_of = [&](std::size_t g) {
            return Load{p.force[g], p.torque[g], p.force_sum[g], p.contact_count[g]};
        };
        if (s.self) {
            for (std::size_t k = 0; k < s.send.size(); ++k) add(s.send[k], load_of(s.first + k));
            continue;
        }
        load_out_.resize(s.count);
        load_in_.resize(s.send.size());
        Load* out = load_out_.data();
        for (std::size_t k = 0; k < s.count; ++k) out[k] = load_of(s.first + k);
        comm_.exchange_known(s.from, out, load_out_.size() * sizeof(Load), s.to, load_in_.data(),
                             load_in_.size() * sizeof(Load));
        const Load* in = load_in_.data();
        for (std::size_t k = 0; k < s.send.size(); ++k) add(s.send[k], in[k]);
    }
}

std::size_t Halo::sent_per_step() const {
    std::size_t n = 0;
    for (const Swap& s : swaps_)
        if (!s.self) n += s.send.size();
    return n;
}

std::size_t Halo::messages_per_step() const {
    std::size_t n = 0;
    for (const Swap& s : swaps_) n += !s.self && s.to >= 0;
    return n;
}

}  // namespace demmat
