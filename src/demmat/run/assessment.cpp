#include "demmat/run/assessment.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <iterator>

#include "demmat/model/normal_cohesive.hpp"

namespace demmat::run {

namespace {

// The spheres the pours will add: the smallest of each, the stiffest collision they can make.
std::vector<IncomingSphere> poured(const io::Scenario& s) {
    std::vector<IncomingSphere> in;
    for (const auto& st : s.stages)
        for (const auto& spec : st.insert) in.push_back({spec.material, spec.radius.smallest()});
    return in;
}

}  // namespace

void resolve_time_step(World& world, io::Scenario& s) {
    if (!s.dt_fraction) return;
    const auto a = advise_time_step(world, s.impact_speed, false, poured(s));
    s.world.dt = a.collision_time / *s.dt_fraction;
    world.set_dt(s.world.dt);
}

std::unique_ptr<World> prepare_world(io::Scenario& s, int threads, bool decompose) {
    s.world.threads = threads > 0 ? threads : 1;
    auto world = io::build_world(s);
    resolve_time_step(*world, s);
    if (decompose) world->decompose();
    return world;
}

RunAssessment assess(World& world, const io::Scenario& s) {
    RunAssessment d;
    d.advice = advise_time_step(world, s.impact_speed, false, poured(s));
    d.dt = world.dt();
    for (double m : world.particles().mass) d.total_mass += m;
    d.total_mass = world.comm().sum(d.total_mass);
    double max_e = 0;
    for (int m = 0; m < world.materials().size(); ++m) max_e = std::max(max_e, world.materials()[m].def.youngs_modulus);
    const auto check = [&](const std::string& where, double dt, double scale) {
        world.set_stiffness_scale(scale);
        const auto a = advise_time_step(world, s.impact_speed, false, poured(s));
        world.set_stiffness_scale(1.0);
        if (dt > a.collision_time / 5.0)
            d.refusals.push_back(fmt::format(
                "{}: dt = {:.4g} s is more than T_c/5 = {:.4g} s of the stiffest pair ({}, T_c = {:.4g} s at {:g} m/s): "
                "fewer than 5 steps per collision cannot resolve contacts and is unstable "
                "(Cundall-Strack critical step {:.4g} s); use dt <= T_c/30 = {:.4g} s, or --force",
                where, dt, a.collision_time / 5.0, a.stiffest_pair, a.collision_time, s.impact_speed, a.critical_step,
                a.recommended()));
        else if (dt > a.recommended())
            d.warnings.push_back(fmt::format(
                "{}: dt = {:.4g} s exceeds T_c/30 = {:.4g} s of the stiffest pair ({}: T_c = {:.4g} s at an impact speed "
                "of {:g} m/s); the paper finds dt <= T_c/30 needed for accuracy",
                where, dt, a.recommended(), a.stiffest_pair, a.collision_time, s.impact_speed));
        // the law's slots' own rules (EPSD's, rolling_resistance.hpp)
        for (const auto& w : slot_time_step_warnings(s.world.law, world.materials(), dt, a.collision_time))
            d.warnings.push_back(fmt::format("{}: {}", where, w));
    };
    for (const auto& st : s.stages) {
        const double dt = st.dt.value_or(s.world.dt);
        const double scale = st.stiffness_cap && !st.stiffness_ramp ? std::min(1.0, *st.stiffness_cap / max_e) : 1.0;
        check(fmt::format("stage '{}'", st.name), dt, scale);
        d.estimated_steps += static_cast<std::uint64_t>(std::llround(st.duration / dt));
    }
    // per particle: the fields of ParticleStore plus about 8 list entries with their history
    const std::size_t per_particle = 5 * 8 + 8 + 4 + 4 + 8 + 9 * 24 +
                                     (world.integrator().kind() == IntegratorKind::gear5 ? 6 * 24 : 0) + 8 * 28 + 24;
    d.memory_bytes = per_particle * world.particle_count();
    return d;
}

std::vector<PairDamping> pair_damping(const World& world) {
    using R = LawParameters::Restitution;
    const auto& t = world.materials();
    const R rule = t.law_parameters().restitution;
    std::vector<PairDamping> out;
    if (rule == R::none) return out;
    double rmin = 1e300, rmax = 0;
    for (double r : world.particles().radius) {
        rmin = std::min(rmin, r);
        rmax = std::max(rmax, r);
    }
    rmin = world.comm().min(rmin);
    rmax = world.comm().max(rmax);
    const auto gamma_at = [&](const PairParams& p, double rho_a, double rho_b, double r) {
        const double va = 4.0 / 3.0 * M_PI * r * r * r;
        if (rho_a <= 0 && rho_b <= 0) return -1.0;
        const bool wall = rho_a <= 0 || rho_b <= 0;
        const double r_eff = wall ? r : 0.5 * r;
        const double m_eff = wall ? std::max(rho_a, rho_b) * va : rho_a * rho_b * va / (rho_a + rho_b);
        if (rule == R::hooke_scaled) return p.damping_alpha * std::sqrt(4.0 / 3.0 * p.e_eff * r_eff / m_eff);
        if (rule == R::hertz_viscous)
            return p.damping_alpha * std::pow(4.0 / 3.0 * p.e_eff * std::sqrt(r_eff) / m_eff, 0.4);
        return -1.0;
    };
    for (int a = 0; a < t.size(); ++a)
        for (int b = a; b < t.size(); ++b) {
            const auto& p = t.pair(a, b);
            PairDamping pd;
            pd.pair = t[a].def.name + " - " + t[b].def.name;
            pd.rule = rule == R::hooke_scaled    ? "hooke: gamma_n = alpha sqrt(k_n / m_ij), alpha = 2 zeta(e)"
                      : rule == R::hertz_viscous ? fmt::format("hertz: gamma_n = alpha (K / m_ij)^(2/5), alpha = g(e) "
                                                               "v^(1/5) at v = {:g} m/s",
                                                               t.law_parameters().calibration_speed)
                                                 : "tsuji: F_d = -alpha sqrt(m_ij F_e / h) v_n";
            pd.e = p.restitution;
            pd.alpha = p.damping_alpha;
            if (rmax > 0) {
                pd.gamma_small = gamma_at(p, t[a].def.density, t[b].def.density, rmin);
                pd.gamma_large = gamma_at(p, t[a].def.density, t[b].def.density, rmax);
            }
            out.push_back(pd);
        }
    return out;
}

std::string check_report(const World& world, const io::Scenario& s, const RunAssessment& d) {
    std::string text;
    const auto out = std::back_inserter(text);
    const auto& p = world.particles();
    double rmin = 1e300, rmax = 0;
    for (double r : p.radius) {
        rmin = std::min(rmin, r);
        rmax = std::max(rmax, r);
    }
    rmin = world.comm().min(rmin);
    rmax = world.comm().max(rmax);
    const std::size_t count = world.particle_count();
    fmt::format_to(out, "scenario: {}\n", s.file);
    if (count == 0) fmt::format_to(out, "particles: 0 at the start (the stages pour them)\n");
    else fmt::format_to(out, "particles: {} (radius {:.4g} .. {:.4g} m), total mass {:.6g} kg\n", count, rmin, rmax, d.total_mass);
    fmt::format_to(out, "walls: {}\n", world.walls().size());
    fmt::format_to(out, "contact law: {}; integrator {}\n", describe(s.world.law), to_string(s.world.integrator));
    // the same for every stage: the law is the run's
    if (const auto why = world.scalar_kernel_reason(); why.empty())
        fmt::format_to(out, "pair kernel: vectorised ({}), every stage\n", world.pair_kernel());
    else
        fmt::format_to(out, "pair kernel: scalar, every stage: {}\n", why);
    fmt::format_to(out, "materials:\n");
    for (int m = 0; m < world.materials().size(); ++m) {
        const auto& mat = world.materials()[m];
        const std::string damping = mat.def.restitution >= 0 ? fmt::format("e = {:g}", mat.def.restitution)
                                                             : fmt::format("gamma_n = {:g} 1/s", mat.def.gamma_n);
        fmt::format_to(out, "  {}: E = {:.4g} Pa, nu = {:g}, G = {:.4g} Pa, {}, gamma_t = {:g} 1/s, mu = {:g}, "
                   "density = {:g} kg/m^3\n",
                   mat.def.name, mat.def.youngs_modulus, mat.def.poisson_ratio, mat.shear_modulus, damping,
                   mat.def.gamma_t, mat.def.friction, mat.def.density);
    }
    // the pairs as the force loop reads them: mixed (eqs 19, 26, geometric means) or given by
    // [materials.A.pairs.B]; with one material and no override, the material's own values
    const auto& table = world.materials();
    bool overrides = false;
    for (int m = 0; m < table.size(); ++m) overrides = overrides || !table[m].def.pair_restitution.empty();
    if (table.size() > 1 || overrides) {
        fmt::format_to(out, "pairs (mixed, or given by [materials.A.pairs.B]):\n");
        for (int a = 0; a < table.size(); ++a)
            for (int b = a; b < table.size(); ++b) {
                const PairParams& pp = table.pair(a, b);
                fmt::format_to(out, "  {}-{}: E* = {:.4g} Pa, G* = {:.4g} Pa, {}, gamma_t = {:g} 1/s, mu = {:g}\n",
                               table[a].def.name, table[b].def.name, pp.e_eff, pp.g_eff,
                               pp.restitution >= 0 ? fmt::format("e = {:g}", pp.restitution)
                                                   : fmt::format("gamma_n = {:g} 1/s", pp.gamma_n),
                               pp.gamma_t, pp.friction);
            }
    }
    // what the laws beyond the paper read, per pair (the smallest and largest particle's R_ij)
    const auto& law = s.world.law;
    if (law.rolling != RollingModel::none || law.cohesion != CohesionModel::none) {
        fmt::format_to(out, "{} per pair:\n", law.cohesion == CohesionModel::none ? "rolling resistance"
                                      : law.rolling == RollingModel::none ? "cohesion"
                                                                          : "rolling resistance and cohesion");
        for (int a = 0; a < world.materials().size(); ++a)
            for (int b = a; b < world.materials().size(); ++b) {
                const PairParams& pp = world.materials().pair(a, b);
                std::string line = fmt::format("  {}-{}:", world.materials()[a].def.name, world.materials()[b].def.name);
                if (law.rolling != RollingModel::none) {
                    line += fmt::format(" mu_r = {:g}", pp.rolling_friction);
                    if (law.rolling == RollingModel::epsd) line += fmt::format(", eta_r = {:g}", pp.rolling_damping);
                }
                if (law.cohesion != CohesionModel::none) {
                    const double r = 0.5 * rmin, big = 0.5 * rmax;  // R_ij of like spheres
                    const bool jkr = law.cohesion == CohesionModel::jkr;
                    const auto pulloff = [&](double rr) {
                        return jkr ? JkrNormal::pulloff_force(pp, rr) : DmtNormal::pulloff_force(pp, rr);
                    };
                    line += fmt::format("{} surface energy {:g} J/m^2, pull-off force {:.4g} .. {:.4g} N",
                                        law.rolling != RollingModel::none ? "," : "", pp.surface_energy, pulloff(r),
                                        pulloff(big));
                    if (jkr)
                        line += fmt::format(", pull-off separation {:.4g} .. {:.4g} m", JkrNormal::pulloff_separation(pp, r),
                                            JkrNormal::pulloff_separation(pp, big));
                }
                fmt::format_to(out, "{}\n", line);
            }
    }
    if (const auto damping = pair_damping(world); !damping.empty()) {
        fmt::format_to(out, "normal damping from restitution ({}):\n", damping.front().rule);
        for (const auto& pd : damping)
            fmt::format_to(out, "  {}: e = {:g}, alpha = {:.6g}{}\n", pd.pair, pd.e, pd.alpha,
                       pd.gamma_small >= 0 ? fmt::format(", gamma_n = {:.6g} 1/s (radius {:.4g} m) .. {:.6g} 1/s "
                                                         "(radius {:.4g} m)",
                                                         pd.gamma_small, *std::min_element(p.radius.begin(), p.radius.end()),
                                                         pd.gamma_large, *std::max_element(p.radius.begin(), p.radius.end()))
                                           : "");
    }
    fmt::format_to(out, "stiffest pair: {}: T_c = {:.4g} s at {:g} m/s, Cundall-Strack critical step {:.4g} s, "
               "Rayleigh step {:.4g} s\n",
               d.advice.stiffest_pair, d.advice.collision_time, s.impact_speed, d.advice.critical_step,
               d.advice.rayleigh_step);
    fmt::format_to(out, "dt = {:.4g} s ({:.1f} steps per T_c; T_c/30 = {:.4g} s)\n", d.dt, d.advice.collision_time / d.dt,
               d.advice.recommended());
    fmt::format_to(out, "stages:\n");
    for (const auto& st : s.stages)
        fmt::format_to(out, "  {}: up to {:g} s at dt = {:.4g} s{}{}{}\n", st.name, st.duration, st.dt.value_or(d.dt),
                   st.drag > 0 ? fmt::format(", drag {:g} 1/s", st.drag) : "",
                   st.stiffness_cap ? fmt::format(", stiffness capped at E = {:.3g} Pa", *st.stiffness_cap) : "",
                   st.stiffness_ramp ? ", stiffness ramped" : "");
    fmt::format_to(out, "estimated steps: {} ({:.3g} particle-steps), memory about {:.1f} MB\n", d.estimated_steps,
               static_cast<double>(d.estimated_steps) * static_cast<double>(count),
               static_cast<double>(d.memory_bytes) / 1e6);
    return text;
}

}  // namespace demmat::run
