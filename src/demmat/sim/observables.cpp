#include "demmat/sim/observables.hpp"

#include <algorithm>
#include <vector>

#include "demmat/sim/world.hpp"

namespace demmat {

MotionSums motion_sums(const ParticleStore& p) {
    MotionSums s;
    for (std::size_t i = 0; i < p.owned; ++i) {
        s.kinetic += 0.5 * p.mass[i] * norm2(p.velocity[i]);
        s.rotational += 0.5 * p.inertia[i] * norm2(p.angular_velocity[i]);
        s.mass += p.mass[i];
        const Vec3& x = p.position[i];
        const double r = p.radius[i];
        s.lo = {std::min(s.lo.x, x.x - r), std::min(s.lo.y, x.y - r), std::min(s.lo.z, x.z - r)};
        s.hi = {std::max(s.hi.x, x.x + r), std::max(s.hi.y, x.y + r), std::max(s.hi.z, x.z + r)};
    }
    s.particles = p.owned;
    return s;
}

Observables observe(const World& world) {
    const MotionSums m = motion_sums(world.particles());
    // the sums first, then the bounds as minima (a maximum negated: -max(a, b) is min(-a, -b))
    std::vector<double> v{m.kinetic, m.rotational, m.mass, static_cast<double>(m.particles),
                          m.lo.x,    m.lo.y,       m.lo.z, -m.hi.x, -m.hi.y, -m.hi.z};
    world.comm().sum_and_min(v, 4);
    Observables o;
    o.kinetic = v[0];
    o.rotational = v[1];
    o.mass = v[2];
    o.particles = static_cast<std::uint64_t>(v[3]);
    if (o.particles > 0) {
        o.lo = {v[4], v[5], v[6]};
        o.hi = {-v[7], -v[8], -v[9]};
    }
    const ContactStats& st = world.contact_stats();
    o.contacts = st.contacts();
    o.sliding = st.sliding;
    o.max_overlap_ratio = st.max_overlap_ratio;
    return o;
}

}  // namespace demmat
