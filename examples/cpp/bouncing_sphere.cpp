// A world built in code: a glass bead dropped on a floor, damped, until it rests on it. Checks
// what it can against closed forms and says so: the fall before contact (free fall, to 1e-9 m)
// and the resting overlap (Hertz's static deflection under m g, eq 18 solved for h, to 1 %).
// Exit 0 when both hold.
#include <cmath>
#include <cstdio>

#include "demmat/sim/world.hpp"

int main() {
    using namespace demmat;
    WorldConfig config;
    config.dt = 1e-6;                 // s: T_c / 30 of this bead at 1 m/s is about 2e-6 s
    config.gravity = {0.0, 0.0, -9.81};
    World world(config);

    MaterialDef glass;
    glass.name = "glass";
    glass.youngs_modulus = 1e8;       // Pa
    glass.poisson_ratio = 0.25;
    glass.gamma_n = 5000.0;           // 1/s: damped strongly, so that it comes to rest within the run
    glass.friction = 0.3;
    glass.density = 2500.0;           // kg/m^3
    const int m = world.add_material(glass);
    world.add_wall(WallDef::plane(0.0, 0.0, 1.0, 0.0, m));  // the floor z = 0

    const double radius = 0.002, height = 0.004;
    ParticleDef bead;
    bead.radius = radius;
    bead.material = m;
    bead.position = {0.0, 0.0, height};
    world.add_particle(bead);

    // free fall until just before contact: z = z0 - g t^2 / 2
    const double fall = std::sqrt(2.0 * (height - radius - 1e-4) / 9.81);
    const auto steps = static_cast<std::uint64_t>(fall / config.dt);
    world.run(steps);
    const double t = world.time();
    const double z_expected = height - 0.5 * 9.81 * t * t;
    const double z = world.particles().position[0].z;
    std::printf("free fall: z = %.9f m after %.6f s, closed form %.9f m\n", z, t, z_expected);

    for (int k = 0; k < 200 && (k < 10 || std::abs(world.particles().velocity[0].z) > 1e-7); ++k)
        world.run(10000);  // 10 ms at a time until the bounces have died out (at most 2 s)
    const ParticleStore& p = world.particles();
    const double overlap = radius - p.position[0].z;
    // Hertz: F = 4/3 E* sqrt(R) h^(3/2) = m g, with the wall's E* = E / (2 (1 - nu^2)) mixed
    // like two spheres of the material (docs/models.md)
    const double e_star = glass.youngs_modulus / (2.0 * (1.0 - glass.poisson_ratio * glass.poisson_ratio));
    const double weight = p.mass[0] * 9.81;
    const double h_static = std::pow(weight / (4.0 / 3.0 * e_star * std::sqrt(radius)), 2.0 / 3.0);
    std::printf("at rest: overlap %.4e m, Hertz's static deflection %.4e m, speed %.2e m/s\n", overlap, h_static,
                p.velocity[0].z);
    const bool fall_ok = std::abs(z - z_expected) < 1e-9;
    const bool rest_ok = std::abs(overlap / h_static - 1.0) < 0.01 && std::abs(p.velocity[0].z) < 1e-6;
    std::printf("%s\n", fall_ok && rest_ok ? "ok" : "FAILED");
    return fall_ok && rest_ok ? 0 : 1;
}
