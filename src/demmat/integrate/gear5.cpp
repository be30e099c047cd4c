#include "demmat/integrate/gear5.hpp"

namespace demmat {

namespace {

inline void predict(Vec3& x, Vec3& v, Vec3& a, Vec3& b3, Vec3& b4, Vec3& b5, double dt) {
    const double inv_dt = 1.0 / dt;
    x += dt * v + (0.5 * dt * dt) * a + b3 + b4 + b5;
    v += dt * a + inv_dt * (3.0 * b3 + 4.0 * b4 + 5.0 * b5);
    a += (inv_dt * inv_dt) * (6.0 * b3 + 12.0 * b4 + 20.0 * b5);
    b3 += 4.0 * b4 + 10.0 * b5;
    b4 += 5.0 * b5;
}

inline void correct(Vec3& x, Vec3& v, Vec3& a, Vec3& b3, Vec3& b4, Vec3& b5, const Vec3& a_corrected,
                    double dt) {
    const Vec3 da = a_corrected - a;
    const Vec3 r2 = (0.5 * dt * dt) * da;  // the correction in units of the scaled derivatives
    x += Gear5::c0 * r2;
    v += (Gear5::c1 * 0.5 * dt) * da;
    a += Gear5::c2 * da;
    b3 += Gear5::c3 * r2;
    b4 += Gear5::c4 * r2;
    b5 += Gear5::c5 * r2;
}

}  // namespace

void Gear5::prepare(ParticleStore& p) const {
    if (!p.has_gear_state()) p.enable_gear_state();
}

void Gear5::begin_step(ParticleStore& p, double dt) const {
    #pragma omp parallel for num_threads(threads_) if (threads_ > 1 && p.owned >= kParallelMinimum) schedule(static)
    for (std::size_t i = 0; i < p.owned; ++i) {
        predict(p.position[i], p.velocity[i], p.acceleration[i], p.b3[i], p.b4[i], p.b5[i], dt);
        predict(p.rotation[i], p.angular_velocity[i], p.angular_acceleration[i], p.rot_b3[i], p.rot_b4[i],
                p.rot_b5[i], dt);
    }
}

void Gear5::end_step(ParticleStore& p, double dt) const {
    #pragma omp parallel for num_threads(threads_) if (threads_ > 1 && p.owned >= kParallelMinimum) schedule(static)
    for (std::size_t i = 0; i < p.owned; ++i) {
        correct(p.position[i], p.velocity[i], p.acceleration[i], p.b3[i], p.b4[i], p.b5[i],
                p.force[i] * p.inv_mass[i], dt);
        correct(p.rotation[i], p.angular_velocity[i], p.angular_acceleration[i], p.rot_b3[i], p.rot_b4[i],
                p.rot_b5[i], p.torque[i] * p.inv_inertia[i], dt);
    }
}

void Gear5::change_time_step(ParticleStore& p, double old_dt, double new_dt) const {
    const double s = new_dt / old_dt, s3 = s * s * s, s4 = s3 * s, s5 = s4 * s;
    #pragma omp parallel for num_threads(threads_) if (threads_ > 1 && p.owned >= kParallelMinimum) schedule(static)
    for (std::size_t i = 0; i < p.owned; ++i) {
        p.b3[i] *= s3; p.b4[i] *= s4; p.b5[i] *= s5;
        p.rot_b3[i] *= s3; p.rot_b4[i] *= s4; p.rot_b5[i] *= s5;
    }
}

}  // namespace demmat
