#include "demmat/sim/time_step.hpp"

#include <cmath>
#include <fmt/format.h>
#include <limits>

#include "demmat/model/normal_hertz.hpp"
#include "demmat/model/normal_hooke.hpp"
#include "demmat/sim/world.hpp"

namespace demmat {

double cundall_strack_step(double mass, double stiffness) { return 2.0 * std::sqrt(mass / stiffness); }

double hooke_collision_time(const PairParams& p, double r_eff, double m_eff, bool with_damping) {
    return HookeNormal::collision_time(p, r_eff, m_eff, 0.0, with_damping);
}

double hertz_max_overlap(const PairParams& p, double r_eff, double m_eff, double v) {
    return HertzNormal::max_overlap(p, r_eff, m_eff, v);
}

double hertz_collision_time(const PairParams& p, double r_eff, double m_eff, double v) {
    return HertzNormal::collision_time(p, r_eff, m_eff, v);
}

double rayleigh_step(double radius, double density, double shear_modulus, double nu) {
    return M_PI * radius * std::sqrt(density / shear_modulus) / (0.1631 * nu + 0.8766);
}

double collision_time(const LawChoice& law, const PairParams& p, double r_eff, double m_eff, double v) {
    return with_normal_slot(law, [&]<class N>(std::type_identity<N>) { return N::collision_time(p, r_eff, m_eff, v); });
}

double collision_time(NormalModel normal, const PairParams& p, double r_eff, double m_eff, double v) {
    LawChoice law;
    law.normal = normal;
    return collision_time(law, p, r_eff, m_eff, v);
}

TimeStepAdvice advise_time_step(const World& world, double v, bool this_rank_only,
                                const std::vector<IncomingSphere>& incoming) {
    const auto& mats = world.materials();
    const auto& p = world.particles();
    const double inf = std::numeric_limits<double>::infinity();
    // the smallest particle of each material, with its mass
    std::vector<double> rmin(static_cast<std::size_t>(mats.size()), inf), mmin(rmin.size(), inf);
    for (std::size_t i = 0; i < p.size(); ++i) {
        const auto m = static_cast<std::size_t>(p.material[i]);
        if (p.radius[i] < rmin[m] || (p.radius[i] == rmin[m] && p.mass[i] < mmin[m])) {
            rmin[m] = p.radius[i];
            mmin[m] = p.mass[i];
        }
    }
    if (const Comm& comm = world.comm(); comm.distributed() && !this_rank_only)
        for (std::size_t m = 0; m < rmin.size(); ++m) {
            const double r = comm.min(rmin[m]);
            mmin[m] = comm.min(rmin[m] == r ? mmin[m] : inf);
            rmin[m] = r;
        }
    for (const auto& in : incoming) {  // the same on every rank
        const auto m = static_cast<std::size_t>(in.material);
        const double mass = mats[in.material].def.density * 4.0 / 3.0 * M_PI * in.radius * in.radius * in.radius;
        if (m < rmin.size() && mass > 0 && (in.radius < rmin[m] || (in.radius == rmin[m] && mass < mmin[m]))) {
            rmin[m] = in.radius;
            mmin[m] = mass;
        }
    }
    TimeStepAdvice a;
    a.impact_speed = v;
    a.collision_time = inf;
    a.critical_step = inf;
    a.rayleigh_step = inf;
    // the run's normal law's own estimates (NormalSlot: collision_time, peak_stiffness)
    const auto consider = [&](const PairParams& pp, double r_eff, double m_eff, std::string name) {
        with_normal_slot(world.config().law, [&]<class N>(std::type_identity<N>) {
            const double tc = N::collision_time(pp, r_eff, m_eff, v);
            if (tc < a.collision_time) {
                a.collision_time = tc;
                a.stiffest_pair = std::move(name);
                a.critical_step = cundall_strack_step(m_eff, N::peak_stiffness(pp, r_eff, m_eff, v));
            }
        });
    };
    for (int ma = 0; ma < mats.size(); ++ma) {
        const auto ua = static_cast<std::size_t>(ma);
        if (rmin[ua] == inf) continue;
        const auto& mat = mats[ma];
        if (mat.def.density > 0)
            a.rayleigh_step = std::min(a.rayleigh_step,
                                       rayleigh_step(rmin[ua], mat.def.density, mat.shear_modulus, mat.def.poisson_ratio));
        for (int mb = ma; mb < mats.size(); ++mb) {
            const auto ub = static_cast<std::size_t>(mb);
            if (rmin[ub] == inf) continue;
            consider(mats.pair(ma, mb), rmin[ua] * rmin[ub] / (rmin[ua] + rmin[ub]),
                     mmin[ua] * mmin[ub] / (mmin[ua] + mmin[ub]), mat.def.name + "-" + mats[mb].def.name);
        }
        for (const auto& w : world.walls())
            consider(mats.pair(ma, w.material()), rmin[ua], mmin[ua], mat.def.name + "-wall:" + w.name());
    }
    return a;
}

std::vector<std::string> slot_time_step_warnings(const LawChoice& law, const MaterialTable& materials, double dt,
                                                 double collision_time) {
    std::vector<std::string> out;
    with_law(law, [&](auto l) {
        using Law = decltype(l);
        const auto ask = [&]<class Slot>(std::type_identity<Slot>) {
            if constexpr (requires { Slot::time_step_warning(materials, dt, collision_time); })
                if (auto w = Slot::time_step_warning(materials, dt, collision_time); !w.empty()) out.push_back(w);
        };
        ask(std::type_identity<typename Law::normal_model>{});
        ask(std::type_identity<typename Law::damping_model>{});
        ask(std::type_identity<typename Law::tangential_model>{});
        ask(std::type_identity<typename Law::rolling_model>{});
    });
    return out;
}

std::optional<std::string> time_step_warning(const World& world, double dt, double v) {
    const auto a = advise_time_step(world, v);
    if (!(dt > a.recommended())) return std::nullopt;
    return fmt::format(
        "warning: dt = {:.4g} s exceeds T_c/30 = {:.4g} s of the stiffest pair ({}: T_c = {:.4g} s at an impact "
        "speed of {:g} m/s); the paper finds dt <= T_c/30 needed for accuracy. Cundall-Strack critical step: {:.4g} s",
        dt, a.recommended(), a.stiffest_pair, a.collision_time, v, a.critical_step);
}

}  // namespace demmat
