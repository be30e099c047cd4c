// Particles leaving the domain: removed and counted (the others carry on exactly as if the
// leaver had never been there, contact histories included), or the run stops naming it.
#include <gtest/gtest.h>

#include <cstring>

#include "demmat/sim/world.hpp"

using namespace demmat;

namespace {

// A small frictional pile on a floor; with `bullet`, one more particle (added last, so removing
// it moves no other slot) flies off sideways and leaves the domain.
World make(bool bullet, bool stop) {
    WorldConfig cfg;
    cfg.dt = 1e-5;
    cfg.gravity = {0, 0, -9.81};
    cfg.integrator = IntegratorKind::gear5;
    cfg.domain_min = {-0.05, -0.05, -0.01};
    cfg.domain_max = {0.05, 0.05, 0.1};
    cfg.stop_on_leaving = stop;
    World w(cfg);
    MaterialDef m;
    m.name = "grain";
    m.youngs_modulus = 1e7;
    m.gamma_n = 200;
    m.gamma_t = 100;
    m.friction = 0.5;
    m.density = 2500;
    const int mat = w.add_material(m);
    w.add_wall(WallDef::plane(0, 0, 1, 0, mat));
    for (int i = 0; i < 5; ++i)
        for (int j = 0; j < 5; ++j)
            for (int k = 0; k < 3; ++k)
                w.add_particle({{0.0041 * i, 0.0041 * j + 0.0003 * k, 0.002 + 0.0041 * k}, {0.01 * (k - 1), 0, 0}, {}, 0.002,
                                mat, -1, 0});
    if (bullet) w.add_particle({{0.03, 0.0, 0.02}, {1.0, 0.0, 0.0}, {}, 0.002, mat, 1000, 0});
    return w;
}

}  // namespace

TEST(Domain, LeaversAreRemovedAndTheRestIsUntouched) {
    World a = make(true, false), b = make(false, false);
    std::size_t contacts_at_removal = 0;
    for (int s = 0; s < 3000; ++s) {
        a.step();
        b.step();
        if (a.removed() == 1 && contacts_at_removal == 0) contacts_at_removal = a.contact_stats().contacts() + 1;
    }
    EXPECT_EQ(a.removed(), 1u);  // the bullet crossed x = 0.05 after about 0.02 s
    EXPECT_EQ(a.find(1000), -1);
    ASSERT_EQ(a.particles().size(), b.particles().size());
    EXPECT_GT(contacts_at_removal, 20u) << "the pile should be in contact, with histories, when the bullet leaves";
    const auto& pa = a.particles();
    const auto& pb = b.particles();
    EXPECT_EQ(std::memcmp(pa.position.data(), pb.position.data(), pa.size() * sizeof(Vec3)), 0);
    EXPECT_EQ(std::memcmp(pa.angular_velocity.data(), pb.angular_velocity.data(), pa.size() * sizeof(Vec3)), 0);
}

TEST(Domain, StopPolicyNamesTheParticle) {
    World a = make(true, true);
    try {
        a.run(3000);
        FAIL() << "the run did not stop";
    } catch (const SimulationUnstable& e) {
        EXPECT_NE(std::string(e.what()).find("particle id 1000 left the domain"), std::string::npos) << e.what();
    }
}
