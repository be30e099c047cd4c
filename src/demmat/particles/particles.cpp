#include "demmat/particles/particles.hpp"

#include <algorithm>
#include <cstring>
#include <memory>
#include <type_traits>

namespace demmat {

void ParticleStore::enable_gear_state() {
    gear_enabled_ = true;
    visit_gear_fields(*this, [&](const char*, auto& a) { a.assign(size(), Vec3{}); });
}

std::size_t ParticleStore::append(ParticleId pid, double r, double m, int mat, const Vec3& x, const Vec3& v,
                                  const Vec3& w) {
    const std::size_t slot = size();
    for_each_array([](auto& a) { a.emplace_back(); });
    id[slot] = pid;
    radius[slot] = r;
    mass[slot] = m;
    inv_mass[slot] = 1.0 / m;
    inertia[slot] = 0.4 * m * r * r;
    inv_inertia[slot] = 1.0 / inertia[slot];
    material[slot] = mat;
    position[slot] = x;
    velocity[slot] = v;
    angular_velocity[slot] = w;
    owned = size();
    return slot;
}

void ParticleStore::swap_remove(std::size_t i) {
    const std::size_t last = size() - 1;
    for_each_array([&](auto& a) {
        if (i != last) a[i] = a[last];
        a.pop_back();
    });
    owned = size();
}

void ParticleStore::reserve(std::size_t n) {
    for_each_array([&](auto& a) { a.reserve(n); });
}

// Each array is copied into one buffer, allocated once for all of them, and gathered back: a
// copy of each array was fresh memory 23 times a sort, and on the VM we measure on its page
// faults (some 8 us per 4 KB) cost more than the copying; following the permutation's cycles in
// place needs no buffer but makes every load wait for the one before (twice as slow at 10^5).
void ParticleStore::permute(const std::vector<std::size_t>& order) {
    const std::size_t n = order.size();
    if (n == 0) return;  // memcpy of an empty vector's data() would be given a null pointer
    const auto buffer = std::make_unique_for_overwrite<unsigned char[]>(n * sizeof(Vec3));
    for_each_array([&](auto& a) {
        using T = typename std::decay_t<decltype(a)>::value_type;
        static_assert(std::is_trivially_copyable_v<T> && sizeof(T) <= sizeof(Vec3));
        std::memcpy(buffer.get(), a.data(), n * sizeof(T));
        for (std::size_t k = 0; k < n; ++k) std::memcpy(&a[k], buffer.get() + order[k] * sizeof(T), sizeof(T));
    });
}

}  // namespace demmat
