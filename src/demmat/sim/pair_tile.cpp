// The vectorised pair kernel (pair_tile.hpp), compiled once per instruction set by Google
// Highway (foreach_target.h re-includes this file for each target) and dispatched at run time.
//
// Each line mirrors an expression of the scalar code, in its order of operations, so that the
// lanes give the scalar law's bits:
//   geometry:   sim/contact_pass.hpp pair_geometry (eqs 1-8); a contact tile's kinematics
//               are given (wall_geometry's, computed by the caller)
//   normal:     model/normal_hertz.hpp (eq 20), model/damping_viscous.hpp (eq 21), ContactLaw's
//               floor max(F_n, floor) as (F_n < floor ? floor : F_n), std::max's own rule
//   tangential: model/contact_kinematics.hpp turn_into_tangent_plane,
//               model/tangential_kohring_mindlin.hpp (eqs 16, 23-27), and the sliding rules
//               model/sliding_slip_velocity.hpp (eq 17) and model/sliding_spring_direction.hpp
// Scalar branches become selects that keep the untaken branch's input exactly (a spring with no
// off-plane part keeps its bits, signed zeros included).
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "demmat/sim/pair_tile.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include "demmat/sim/pair_tile.hpp"

HWY_BEFORE_NAMESPACE();
namespace demmat {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// The law on the lanes from their kinematics: normal n, overlap h, relative velocity v at the
// contact point, contact radius a and effective mass. Reads the spring (hx, hy, hz) and leaves
// the new one there; writes the force on i, |F|, n x F and the sliding flag.
template <class D>
HWY_INLINE void LawLanes(D d, double* HWY_RESTRICT base, std::size_t k, const double* HWY_RESTRICT uniform,
                         double dt, bool spring_direction, hn::Vec<D> nx, hn::Vec<D> ny, hn::Vec<D> nz,
                         hn::Vec<D> h, hn::Vec<D> vx, hn::Vec<D> vy, hn::Vec<D> vz, hn::Vec<D> a,
                         hn::Vec<D> m_eff) {
    using T = PairTile;
    using V = hn::Vec<D>;
    const V zero = hn::Zero(d), step = hn::Set(d, dt);
    const V four_thirds = hn::Set(d, 4.0 / 3.0), tiny = hn::Set(d, 1e-9), minus_one = hn::Set(d, -1.0);
    const auto in = [&](T::Field f) { return hn::Load(d, base + f * T::stride + k); };
    const auto out = [&](T::Field f, V v) { hn::Store(v, d, base + f * T::stride + k); };
    const auto param = [&](T::Field f) { return uniform ? hn::Set(d, uniform[f - T::e_eff]) : in(f); };
    // ---- normal force (Hertz, viscous damping, the floor) ----
    const V f_elastic = hn::Mul(hn::Mul(hn::Mul(four_thirds, param(T::e_eff)), a), h);
    const V vn = hn::Add(hn::Add(hn::Mul(vx, nx), hn::Mul(vy, ny)), hn::Mul(vz, nz));
    const V vtx = hn::Sub(vx, hn::Mul(nx, vn)), vty = hn::Sub(vy, hn::Mul(ny, vn)),
            vtz = hn::Sub(vz, hn::Mul(nz, vn));
    const V damping = hn::Mul(hn::Mul(hn::Neg(param(T::gamma_n)), m_eff), vn);
    const V f_trial = hn::Add(f_elastic, damping);
    const V floor = param(T::force_floor);
    const V fn = hn::IfThenElse(hn::Lt(f_trial, floor), floor, f_trial);
    const V load = hn::Abs(fn);
    // ---- the spring: into the tangent plane, then the increment ----
    V hx = in(T::hx), hy = in(T::hy), hz = in(T::hz);
    {
        const V off_plane = hn::Add(hn::Add(hn::Mul(hx, nx), hn::Mul(hy, ny)), hn::Mul(hz, nz));
        const V length2 = hn::Add(hn::Add(hn::Mul(hx, hx), hn::Mul(hy, hy)), hn::Mul(hz, hz));
        const V px = hn::Sub(hx, hn::Mul(nx, off_plane)), py = hn::Sub(hy, hn::Mul(ny, off_plane)),
                pz = hn::Sub(hz, hn::Mul(nz, off_plane));
        const V in_plane2 = hn::Add(hn::Add(hn::Mul(px, px), hn::Mul(py, py)), hn::Mul(pz, pz));
        const V scale = hn::Sqrt(hn::Div(length2, in_plane2));
        const auto rescale = hn::Gt(in_plane2, zero);
        const auto keep = hn::Eq(off_plane, zero);
        hx = hn::IfThenElse(keep, hx, hn::IfThenElse(rescale, hn::Mul(px, scale), px));
        hy = hn::IfThenElse(keep, hy, hn::IfThenElse(rescale, hn::Mul(py, scale), py));
        hz = hn::IfThenElse(keep, hz, hn::IfThenElse(rescale, hn::Mul(pz, scale), pz));
    }
    hx = hn::Add(hx, hn::Mul(vtx, step));
    hy = hn::Add(hy, hn::Mul(vty, step));
    hz = hn::Add(hz, hn::Mul(vtz, step));
    const V kt = hn::Add(hn::Mul(hn::Mul(param(T::kt_factor), param(T::g_eff)), a), param(T::kt_constant));
    const V viscous_scale = hn::Mul(param(T::gamma_t), m_eff);
    const V visx = hn::Mul(vtx, viscous_scale), visy = hn::Mul(vty, viscous_scale),
            visz = hn::Mul(vtz, viscous_scale);
    const V minus_kt = hn::Neg(kt);
    const V fsx = hn::Sub(hn::Mul(hx, minus_kt), visx), fsy = hn::Sub(hn::Mul(hy, minus_kt), visy),
            fsz = hn::Sub(hn::Mul(hz, minus_kt), visz);
    const V limit = hn::Mul(param(T::friction), load);
    const V fs2 = hn::Add(hn::Add(hn::Mul(fsx, fsx), hn::Mul(fsy, fsy)), hn::Mul(fsz, fsz));
    const auto stuck = hn::Le(fs2, hn::Mul(limit, limit));
    const auto stiff = hn::Gt(kt, zero);
    // ---- sliding: the rule's force of magnitude mu |F_n|, and its spring (skipped, with
    // its divisions and roots, when every lane sticks: its results would be discarded) ----
    V slx = zero, sly = zero, slz = zero, shx = zero, shy = zero, shz = zero;
    if (hn::AllTrue(d, stuck)) {
    } else if (spring_direction) {
        const V s = hn::Div(limit, hn::Sqrt(fs2));
        slx = hn::Mul(fsx, s);
        sly = hn::Mul(fsy, s);
        slz = hn::Mul(fsz, s);
        const V back = hn::Div(minus_one, kt);
        shx = hn::IfThenElseZero(stiff, hn::Mul(hn::Add(slx, visx), back));
        shy = hn::IfThenElseZero(stiff, hn::Mul(hn::Add(sly, visy), back));
        shz = hn::IfThenElseZero(stiff, hn::Mul(hn::Add(slz, visz), back));
    } else {
        const V slip = hn::Sqrt(hn::Add(hn::Add(hn::Mul(vtx, vtx), hn::Mul(vty, vty)), hn::Mul(vtz, vtz)));
        const V stored = hn::Sqrt(hn::Add(hn::Add(hn::Mul(hx, hx), hn::Mul(hy, hy)), hn::Mul(hz, hz)));
        const auto along_slip = hn::And(hn::Gt(slip, zero), hn::Gt(hn::Mul(slip, step), hn::Mul(tiny, stored)));
        const auto along_spring = hn::Gt(stored, zero);
        const V tx = hn::IfThenElse(along_slip, hn::Div(vtx, slip), hn::IfThenElseZero(along_spring, hn::Div(hx, stored)));
        const V ty = hn::IfThenElse(along_slip, hn::Div(vty, slip), hn::IfThenElseZero(along_spring, hn::Div(hy, stored)));
        const V tz = hn::IfThenElse(along_slip, hn::Div(vtz, slip), hn::IfThenElseZero(along_spring, hn::Div(hz, stored)));
        const V length = hn::Div(limit, kt);
        shx = hn::IfThenElseZero(stiff, hn::Mul(tx, length));
        shy = hn::IfThenElseZero(stiff, hn::Mul(ty, length));
        shz = hn::IfThenElseZero(stiff, hn::Mul(tz, length));
        const V minus_limit = hn::Neg(limit);
        slx = hn::Mul(tx, minus_limit);
        sly = hn::Mul(ty, minus_limit);
        slz = hn::Mul(tz, minus_limit);
    }
    const V ftx = hn::IfThenElse(stuck, fsx, slx), fty = hn::IfThenElse(stuck, fsy, sly),
            ftz = hn::IfThenElse(stuck, fsz, slz);
    out(T::hx, hn::IfThenElse(stuck, hx, shx));
    out(T::hy, hn::IfThenElse(stuck, hy, shy));
    out(T::hz, hn::IfThenElse(stuck, hz, shz));
    // ---- the force on i, |F|, n x F ----
    const V fx = hn::Add(hn::Mul(nx, fn), ftx), fy = hn::Add(hn::Mul(ny, fn), fty), fz = hn::Add(hn::Mul(nz, fn), ftz);
    out(T::fx, fx);
    out(T::fy, fy);
    out(T::fz, fz);
    out(T::magnitude, hn::Sqrt(hn::Add(hn::Add(hn::Mul(fx, fx), hn::Mul(fy, fy)), hn::Mul(fz, fz))));
    out(T::turn_x, hn::Sub(hn::Mul(ny, fz), hn::Mul(nz, fy)));
    out(T::turn_y, hn::Sub(hn::Mul(nz, fx), hn::Mul(nx, fz)));
    out(T::turn_z, hn::Sub(hn::Mul(nx, fy), hn::Mul(ny, fx)));
    out(T::sliding, hn::IfThenElseZero(hn::Not(stuck), hn::Set(d, 1.0)));
}

void EvaluateTile(double* HWY_RESTRICT base, std::size_t count, const double* HWY_RESTRICT uniform,
                  double lever_fraction, double dt, bool spring_direction) {
    using T = PairTile;
    // at most 16 lanes (AVX-512 has 8): a tile holds a whole number of vectors on any CPU,
    // a scalable one (SVE, RVV) of any length included
    const hn::CappedTag<double, 16> d;
    static_assert(PairTile::capacity % 16 == 0);
    using V = hn::Vec<decltype(d)>;
    const std::size_t lanes = hn::Lanes(d);
    const V zero = hn::Zero(d), one = hn::Set(d, 1.0);
    const V fraction = hn::Set(d, lever_fraction);
    for (std::size_t k = 0; k < count; k += lanes) {
        const auto in = [&](T::Field f) { return hn::Load(d, base + f * T::stride + k); };
        const auto out = [&](T::Field f, V v) { hn::Store(v, d, base + f * T::stride + k); };
        // ---- geometry (pair_geometry) ----
        const V dx = in(T::dx), dy = in(T::dy), dz = in(T::dz);
        const V ri = in(T::ri), rj = in(T::rj);
        const V reach = hn::Add(ri, rj);
        const V d2 = hn::Add(hn::Add(hn::Mul(dx, dx), hn::Mul(dy, dy)), hn::Mul(dz, dz));
        const auto touching = hn::And(hn::Lt(d2, hn::Mul(reach, reach)), hn::Ne(d2, zero));
        const V dist = hn::Sqrt(d2);
        const V inv_dist = hn::Div(one, dist);
        const V nx = hn::Mul(dx, inv_dist), ny = hn::Mul(dy, inv_dist), nz = hn::Mul(dz, inv_dist);
        const V h = hn::Sub(reach, dist);
        const V lever_i = hn::Sub(ri, hn::Mul(fraction, h)), lever_j = hn::Sub(rj, hn::Mul(fraction, h));
        // w_i lever_i + w_j lever_j, then v_ij = (v_i - v_j) - (that x n)
        const V ax = hn::Add(hn::Mul(in(T::wix), lever_i), hn::Mul(in(T::wjx), lever_j));
        const V ay = hn::Add(hn::Mul(in(T::wiy), lever_i), hn::Mul(in(T::wjy), lever_j));
        const V az = hn::Add(hn::Mul(in(T::wiz), lever_i), hn::Mul(in(T::wjz), lever_j));
        const V vx = hn::Sub(in(T::dvx), hn::Sub(hn::Mul(ay, nz), hn::Mul(az, ny)));
        const V vy = hn::Sub(in(T::dvy), hn::Sub(hn::Mul(az, nx), hn::Mul(ax, nz)));
        const V vz = hn::Sub(in(T::dvz), hn::Sub(hn::Mul(ax, ny), hn::Mul(ay, nx)));
        const V mi = in(T::mi), mj = in(T::mj);
        const V msum = hn::Add(mi, mj);
        const V inv = hn::Div(one, hn::Mul(reach, msum));
        const V r_eff = hn::Mul(hn::Mul(hn::Mul(ri, rj), msum), inv);
        const V m_eff = hn::Mul(hn::Mul(hn::Mul(mi, mj), reach), inv);
        const V a = hn::Sqrt(hn::Mul(r_eff, h));
        LawLanes(d, base, k, uniform, dt, spring_direction, nx, ny, nz, h, vx, vy, vz, a, m_eff);
        out(T::lever_i, lever_i);
        out(T::lever_j, lever_j);
        out(T::overlap, h);
        out(T::touching, hn::IfThenElseZero(touching, one));
    }
}

// Contacts whose kinematics the caller computed (sphere-wall: sim/contact_pass.hpp
// wall_geometry): the law only.
void EvaluateContactTile(double* HWY_RESTRICT base, std::size_t count, const double* HWY_RESTRICT uniform, double dt,
                         bool spring_direction) {
    using T = PairTile;
    const hn::CappedTag<double, 16> d;
    const std::size_t lanes = hn::Lanes(d);
    for (std::size_t k = 0; k < count; k += lanes) {
        const auto in = [&](T::Field f) { return hn::Load(d, base + f * T::stride + k); };
        LawLanes(d, base, k, uniform, dt, spring_direction, in(T::nx), in(T::ny), in(T::nz), in(T::overlap),
                 in(T::vx), in(T::vy), in(T::vz), in(T::contact_radius), in(T::m_eff));
    }
}

std::int64_t KernelTarget() { return HWY_TARGET; }

}  // namespace HWY_NAMESPACE
}  // namespace demmat
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace demmat {

HWY_EXPORT(EvaluateTile);
HWY_EXPORT(EvaluateContactTile);
HWY_EXPORT(KernelTarget);

void evaluate_pair_tile(PairTile& tile, std::size_t count, const PairTileSettings& s) {
    HWY_DYNAMIC_DISPATCH(EvaluateTile)(tile.data, count, s.uniform, s.lever_fraction, s.dt, s.spring_direction);
}

void evaluate_contact_tile(PairTile& tile, std::size_t count, const PairTileSettings& s) {
    HWY_DYNAMIC_DISPATCH(EvaluateContactTile)(tile.data, count, s.uniform, s.dt, s.spring_direction);
}

const char* pair_tile_target() { return hwy::TargetName(HWY_DYNAMIC_DISPATCH(KernelTarget)()); }

}  // namespace demmat
#endif
