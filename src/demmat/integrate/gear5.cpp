#include "demmat/integrate/gear5.hpp"

#include <algorithm>

#include "demmat/core/vector_clones.hpp"

namespace demmat {

namespace {

// The predictor and the corrector treat every component alike: they run over the arrays'
// components (vec3.hpp: components), which the compiler vectorises (the loops over Vec3 it did
// not: 18 % of a 600-particle keel step was the Gear passes), to the Vec3 code's bits.
double* flat(std::vector<Vec3>& v) { return components(v.data()); }

// x and its derivatives: translation (x, v, a, b3..b5) or rotation (the same for the angles)
struct Derivatives {
    double *x, *v, *a, *b3, *b4, *b5;
};

// components [begin, end) of eqs 33-38 (restrict parameters: GCC ignores restrict locals)
DEMMAT_VECTOR_CLONES void predict(double* __restrict x, double* __restrict v, double* __restrict a, double* __restrict b3,
             double* __restrict b4, const double* __restrict b5, std::size_t begin, std::size_t end, double dt) {
    const double inv_dt = 1.0 / dt, half_dt2 = 0.5 * dt * dt, inv_dt2 = inv_dt * inv_dt;
    for (std::size_t k = begin; k < end; ++k) {
        x[k] += dt * v[k] + half_dt2 * a[k] + b3[k] + b4[k] + b5[k];
        v[k] += dt * a[k] + inv_dt * (3.0 * b3[k] + 4.0 * b4[k] + 5.0 * b5[k]);
        a[k] += inv_dt2 * (6.0 * b3[k] + 12.0 * b4[k] + 20.0 * b5[k]);
        b3[k] += 4.0 * b4[k] + 10.0 * b5[k];
        b4[k] += 5.0 * b5[k];
    }
}

void predict_range(const Derivatives& d, std::size_t begin, std::size_t end, double dt) {
    predict(d.x, d.v, d.a, d.b3, d.b4, d.b5, begin, end, dt);
}

// particles [begin, end) of eqs 40-41, the corrected acceleration a_c = f / m (or torque / I).
// In chunks: da = a_c - a_p per component first (the one step that needs the particle's
// 1/m), then the six updates in a flat loop over the components, which vectorises whole.
DEMMAT_VECTOR_CLONES void correct(double* __restrict x, double* __restrict v, double* __restrict a,
                                  double* __restrict b3, double* __restrict b4, double* __restrict b5,
                                  const double* __restrict f, const double* __restrict inv_m, std::size_t begin,
                                  std::size_t end, double dt) {
    const double half_dt2 = 0.5 * dt * dt, velocity_factor = Gear5::c1 * 0.5 * dt;
    constexpr std::size_t chunk = 128;  // particles: da is 3 KB on the stack
    double da[3 * chunk];
    for (std::size_t first = begin; first < end; first += chunk) {
        const std::size_t last = std::min(end, first + chunk);
        for (std::size_t i = first; i < last; ++i)
            for (std::size_t c = 0; c < 3; ++c) {
                const std::size_t k = 3 * i + c;
                da[k - 3 * first] = f[k] * inv_m[i] - a[k];
            }
        const std::size_t k0 = 3 * first, count = 3 * (last - first);
        for (std::size_t q = 0; q < count; ++q) {
            const std::size_t k = k0 + q;
            const double r2 = half_dt2 * da[q];  // the correction in units of the scaled derivatives
            x[k] += Gear5::c0 * r2;
            v[k] += velocity_factor * da[q];
            a[k] += Gear5::c2 * da[q];
            b3[k] += Gear5::c3 * r2;
            b4[k] += Gear5::c4 * r2;
            b5[k] += Gear5::c5 * r2;
        }
    }
}

void correct_range(const Derivatives& d, const double* f, const double* inv_m, std::size_t begin, std::size_t end,
                   double dt) {
    correct(d.x, d.v, d.a, d.b3, d.b4, d.b5, f, inv_m, begin, end, dt);
}

Derivatives translation(ParticleStore& p) {
    return {flat(p.position), flat(p.velocity), flat(p.acceleration), flat(p.b3), flat(p.b4), flat(p.b5)};
}
Derivatives rotation(ParticleStore& p) {
    return {flat(p.rotation), flat(p.angular_velocity), flat(p.angular_acceleration),
            flat(p.rot_b3),   flat(p.rot_b4),           flat(p.rot_b5)};
}

}  // namespace

void Gear5::prepare(ParticleStore& p) const {
    if (!p.has_gear_state()) p.enable_gear_state();
}

void Gear5::predict(ParticleStore& p, double dt, std::size_t begin, std::size_t end) const {
    predict_range(translation(p), 3 * begin, 3 * end, dt);
    predict_range(rotation(p), 3 * begin, 3 * end, dt);
}

void Gear5::correct(ParticleStore& p, double dt, std::size_t begin, std::size_t end) const {
    correct_range(translation(p), components(p.force.data()), p.inv_mass.data(), begin, end, dt);
    correct_range(rotation(p), components(p.torque.data()), p.inv_inertia.data(), begin, end, dt);
}

void Gear5::change_time_step(ParticleStore& p, double old_dt, double new_dt) const {
    const double s = new_dt / old_dt, s3 = s * s * s, s4 = s3 * s, s5 = s4 * s;
    for_each_index(threads_, p.owned, [&](std::size_t i) {
        p.b3[i] *= s3; p.b4[i] *= s4; p.b5[i] *= s5;
        p.rot_b3[i] *= s3; p.rot_b4[i] *= s4; p.rot_b5[i] *= s5;
    });
}

}  // namespace demmat
