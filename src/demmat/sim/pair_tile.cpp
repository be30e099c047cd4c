// The vectorised pair kernel (pair_tile.hpp), compiled once per instruction set by Google
// Highway (foreach_target.h re-includes this file for each target) and dispatched at run time.
//
// The law is the scalar law's own source: the slots' arithmetic is written over a number type
// (core/lanes.hpp), and the kernel instantiates ContactLaw::evaluate (model/contact_law.hpp:
// Hertz, model/normal_hertz.hpp, eq 20; viscous damping, model/damping_viscous.hpp, eq 21; the
// floor max(F_n, floor); the Kohring-Mindlin spring, model/tangential_kohring_mindlin.hpp, eqs
// 16 and 23-27, turn_into_tangent_plane of model/contact_kinematics.hpp, and either sliding
// rule, model/sliding_slip_velocity.hpp, eq 17, or model/sliding_spring_direction.hpp) on
// Wide, a Highway vector of doubles with those operations, each one Highway operation. The geometry
// (PairLanes) mirrors sim/contact_pass.hpp's pair_geometry (eqs 1-8) line by line, in its order
// of operations; a contact tile's kinematics are given (wall_geometry's, computed by the
// caller). Branches are selects that keep the untaken branch's input exactly (a spring with no
// off-plane part keeps its bits, signed zeros included), so every lane gives the scalar law's
// bits.
//
// The laws' templates are defined outside this file's per-target region, so they are compiled
// for the baseline instruction set and cannot inline Wide's operations on their own (forced
// inlining of a target's function into a baseline one does not compile): Wide's operations are
// ordinary inline functions of the target, and the kernels that evaluate the law are flattened
// (HWY_FLATTEN), which inlines the law and the operations into them.
#include <algorithm>

// Wide holds a vector as a member, which the sizeless vectors of SVE and RISC-V cannot be: the
// kernel is not compiled for them (an SVE CPU runs the NEON one).
#ifndef HWY_DISABLED_TARGETS
#define HWY_DISABLED_TARGETS (HWY_SVE | HWY_SVE2 | HWY_SVE_256 | HWY_SVE2_128 | HWY_RVV)
#endif

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "demmat/sim/pair_tile.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include "demmat/core/lanes.hpp"
#include "demmat/model/contact_law.hpp"
#include "demmat/model/damping_viscous.hpp"
#include "demmat/model/normal_hertz.hpp"
#include "demmat/model/tangential_kohring_mindlin.hpp"
#include "demmat/sim/pair_tile.hpp"

HWY_BEFORE_NAMESPACE();
namespace demmat {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// at most 16 lanes (AVX-512 has 8): a tile holds a whole number of vectors on any CPU
using Lanes16 = hn::CappedTag<double, 16>;
static_assert(PairTile::capacity % 16 == 0);

// A vector's lanes of a condition (the mask type of Wide).
struct WideMask {
    hn::Mask<Lanes16> m;
    HWY_ATTR WideMask(hn::Mask<Lanes16> lanes) : m(lanes) {}
    HWY_ATTR explicit WideMask(bool every) : m(hn::FirstN(Lanes16(), every ? hn::Lanes(Lanes16()) : 0)) {}
    friend HWY_ATTR inline WideMask operator&&(const WideMask& a, const WideMask& b) { return hn::And(a.m, b.m); }
    friend HWY_ATTR inline WideMask operator||(const WideMask& a, const WideMask& b) { return hn::Or(a.m, b.m); }
    friend HWY_ATTR inline WideMask operator!(const WideMask& a) { return hn::Not(a.m); }
    friend HWY_ATTR inline bool all_lanes(const WideMask& a) { return hn::AllTrue(Lanes16(), a.m); }
};

// A vector of doubles as a number type of the laws (core/lanes.hpp): each operation one
// Highway operation, IEEE's in every lane, and no fused multiply-add; a double converts
// implicitly (the laws' constants, broadcast).
struct Wide {
    using mask = WideMask;
    hn::Vec<Lanes16> v;
    HWY_ATTR Wide() : v(hn::Zero(Lanes16())) {}
    HWY_ATTR Wide(double x) : v(hn::Set(Lanes16(), x)) {}  // NOLINT: implicit, as a double's constant
    HWY_ATTR Wide(hn::Vec<Lanes16> lanes) : v(lanes) {}      // NOLINT
    friend HWY_ATTR inline Wide operator+(const Wide& a, const Wide& b) { return hn::Add(a.v, b.v); }
    friend HWY_ATTR inline Wide operator-(const Wide& a, const Wide& b) { return hn::Sub(a.v, b.v); }
    friend HWY_ATTR inline Wide operator*(const Wide& a, const Wide& b) { return hn::Mul(a.v, b.v); }
    friend HWY_ATTR inline Wide operator/(const Wide& a, const Wide& b) { return hn::Div(a.v, b.v); }
    friend HWY_ATTR inline Wide operator-(const Wide& a) { return hn::Neg(a.v); }
    friend HWY_ATTR inline WideMask operator<(const Wide& a, const Wide& b) { return hn::Lt(a.v, b.v); }
    friend HWY_ATTR inline WideMask operator<=(const Wide& a, const Wide& b) { return hn::Le(a.v, b.v); }
    friend HWY_ATTR inline WideMask operator>(const Wide& a, const Wide& b) { return hn::Gt(a.v, b.v); }
    friend HWY_ATTR inline WideMask operator>=(const Wide& a, const Wide& b) { return hn::Ge(a.v, b.v); }
    friend HWY_ATTR inline WideMask operator==(const Wide& a, const Wide& b) { return hn::Eq(a.v, b.v); }
    friend HWY_ATTR inline Wide sqrt(const Wide& a) { return hn::Sqrt(a.v); }
    friend HWY_ATTR inline Wide abs(const Wide& a) { return hn::Abs(a.v); }
    friend HWY_ATTR inline Wide select(const WideMask& m, const Wide& a, const Wide& b) {
        return hn::IfThenElse(m.m, a.v, b.v);
    }
};
using Wide3 = Lanes3<Wide>;

// A vector of contacts as the laws read them: the fields of ContactKinematics and PairParams
// that the tiled laws use, under their names.
struct WideKinematics {
    Wide3 normal;  // n, towards i
    Wide overlap, contact_radius, m_eff;
    Wide3 velocity;  // of i relative to the partner at the contact
};
struct WideParams {
    Wide e_eff, g_eff, gamma_n, gamma_t, friction, kt_factor, kt_constant, normal_force_floor;
};

// The laws the kernel evaluates (contact_pass.hpp's kTiledLaw), by their sliding rule.
template <class Sliding>
using TiledLaw = ContactLaw<HertzNormal, ViscousNormalDamping, SpringCoulombTangential<Sliding>, NoRolling>;

// The law on lanes k.. of the tile from their kinematics: reads the springs (hx, hy, hz) and
// leaves the new ones there; writes the force on i, |F|, n x F and the sliding flag. Lanes
// outside `active` are computed and ignored.
template <class Law>
HWY_INLINE void LawOnLanes(double* HWY_RESTRICT base, std::size_t k, const double* HWY_RESTRICT uniform, double dt,
                           const WideMask& active, const WideKinematics& c) {
    using T = PairTile;
    const Lanes16 d;
    const auto in = [&](T::Field f) { return Wide(hn::Load(d, base + f * T::stride + k)); };
    const auto out = [&](T::Field f, const Wide& v) { hn::Store(v.v, d, base + f * T::stride + k); };
    const auto param = [&](T::Field f) { return uniform ? Wide(uniform[f - T::e_eff]) : in(f); };
    const WideParams p{param(T::e_eff),    param(T::g_eff),     param(T::gamma_n),     param(T::gamma_t),
                       param(T::friction), param(T::kt_factor), param(T::kt_constant), param(T::force_floor)};
    Wide3 spring{in(T::hx), in(T::hy), in(T::hz)};
    const BasicContactForce<Wide> f = Law::evaluate(p, c, &spring, Wide(dt), active);
    out(T::hx, spring.x), out(T::hy, spring.y), out(T::hz, spring.z);
    // what the scalar loop does with its ContactForce: |F| and n x F
    out(T::fx, f.force.x), out(T::fy, f.force.y), out(T::fz, f.force.z);
    out(T::magnitude, norm(f.force));
    const Wide3 turn = cross(c.normal, f.force);
    out(T::turn_x, turn.x), out(T::turn_y, turn.y), out(T::turn_z, turn.z);
    out(T::sliding, select(f.sliding, Wide(1.0), Wide(0.0)));
}

// A vector of touching pairs from their inputs (the differences x_i - x_j and v_i - v_j, the
// spins, radii and masses; the springs are in the tile): the geometry (pair_geometry, after its
// contact test, which filter_touching made), then the law. Lanes outside `valid` are computed
// and ignored.
template <class Law, class D>
HWY_INLINE void PairLanes(D d, double* HWY_RESTRICT base, std::size_t k, const double* HWY_RESTRICT uniform,
                          double lever_fraction, double dt, hn::Vec<D> dx, hn::Vec<D> dy, hn::Vec<D> dz,
                          hn::Vec<D> dvx, hn::Vec<D> dvy, hn::Vec<D> dvz, hn::Vec<D> wix, hn::Vec<D> wiy,
                          hn::Vec<D> wiz, hn::Vec<D> wjx, hn::Vec<D> wjy, hn::Vec<D> wjz, hn::Vec<D> ri,
                          hn::Vec<D> rj, hn::Vec<D> mi, hn::Vec<D> mj, hn::Mask<D> valid) {
    using T = PairTile;
    using V = hn::Vec<D>;
    const V one = hn::Set(d, 1.0);
    const V fraction = hn::Set(d, lever_fraction);
    const auto out = [&](T::Field f, V v) { hn::Store(v, d, base + f * T::stride + k); };
    const V reach = hn::Add(ri, rj);
    const V d2 = hn::Add(hn::Add(hn::Mul(dx, dx), hn::Mul(dy, dy)), hn::Mul(dz, dz));
    const V dist = hn::Sqrt(d2);
    const V inv_dist = hn::Div(one, dist);
    const V nx = hn::Mul(dx, inv_dist), ny = hn::Mul(dy, inv_dist), nz = hn::Mul(dz, inv_dist);
    const V h = hn::Sub(reach, dist);
    const V lever_i = hn::Sub(ri, hn::Mul(fraction, h)), lever_j = hn::Sub(rj, hn::Mul(fraction, h));
    // w_i lever_i + w_j lever_j, then v_ij = (v_i - v_j) - (that x n)
    const V ax = hn::Add(hn::Mul(wix, lever_i), hn::Mul(wjx, lever_j));
    const V ay = hn::Add(hn::Mul(wiy, lever_i), hn::Mul(wjy, lever_j));
    const V az = hn::Add(hn::Mul(wiz, lever_i), hn::Mul(wjz, lever_j));
    const V vx = hn::Sub(dvx, hn::Sub(hn::Mul(ay, nz), hn::Mul(az, ny)));
    const V vy = hn::Sub(dvy, hn::Sub(hn::Mul(az, nx), hn::Mul(ax, nz)));
    const V vz = hn::Sub(dvz, hn::Sub(hn::Mul(ax, ny), hn::Mul(ay, nx)));
    const V msum = hn::Add(mi, mj);
    const V inv = hn::Div(one, hn::Mul(reach, msum));
    const V r_eff = hn::Mul(hn::Mul(hn::Mul(ri, rj), msum), inv);
    const V m_eff = hn::Mul(hn::Mul(hn::Mul(mi, mj), reach), inv);
    const V a = hn::Sqrt(hn::Mul(r_eff, h));
    LawOnLanes<Law>(base, k, uniform, dt, WideMask(valid),
                    WideKinematics{Wide3{nx, ny, nz}, h, a, m_eff, Wide3{vx, vy, vz}});
    out(T::lever_i, lever_i);
    out(T::lever_j, lever_j);
    out(T::overlap, h);
}

// The x86 targets whose vectors the lane loads below are written for: AVX2 (4 doubles) and the
// AVX-512 ones (8; Highway 1.0.3 has AVX3 and AVX3_DL, later releases add AVX3_ZEN4 and
// AVX3_SPR, which an undefined name leaves out). Every other target gathers. (This part of the
// file is compiled once per target: the names are set afresh each time.)
#undef DEMMAT_LANE_LOADS_AVX512
#undef DEMMAT_LANE_LOADS_AVX2
#if HWY_TARGET == HWY_AVX3 || HWY_TARGET == HWY_AVX3_DL || (defined(HWY_AVX3_ZEN4) && HWY_TARGET == HWY_AVX3_ZEN4) || \
    (defined(HWY_AVX3_SPR) && HWY_TARGET == HWY_AVX3_SPR)
#define DEMMAT_LANE_LOADS_AVX512 1
#elif HWY_TARGET == HWY_AVX2
#define DEMMAT_LANE_LOADS_AVX2 1
#endif

// The packed rows' loads (Spheres, Motions): with AVX-512 and AVX2 each lane's four doubles are
// one aligned load and the lanes are transposed in registers, where a gather loads a double at a
// time: in a probe on this project's AMD EPYC, x, y, z and the radius of random slots in L1 took
// 1.2 ns an entry this way against 1.7 by four gathers, and the whole step at 10^5 0.80 of the
// gathers' time (docs/performance.md, "Loads and a transposition instead of gathers").
#if defined(DEMMAT_LANE_LOADS_AVX512)
// Eight lanes' four doubles each (lane k's in v[k]) as four vectors of eight: their first,
// second, third and fourth doubles.
HWY_INLINE void Transpose(const __m256d* v, __m512d& a, __m512d& b, __m512d& c, __m512d& e) {
    // q_k = lanes k and k + 4: (a b c e | a b c e)
    const __m512d q0 = _mm512_insertf64x4(_mm512_castpd256_pd512(v[0]), v[4], 1);
    const __m512d q1 = _mm512_insertf64x4(_mm512_castpd256_pd512(v[1]), v[5], 1);
    const __m512d q2 = _mm512_insertf64x4(_mm512_castpd256_pd512(v[2]), v[6], 1);
    const __m512d q3 = _mm512_insertf64x4(_mm512_castpd256_pd512(v[3]), v[7], 1);
    const __m512d ac01 = _mm512_unpacklo_pd(q0, q1), be01 = _mm512_unpackhi_pd(q0, q1);  // a0 a1 c0 c1 | a4 a5 c4 c5
    const __m512d ac23 = _mm512_unpacklo_pd(q2, q3), be23 = _mm512_unpackhi_pd(q2, q3);
    const __m512i low = _mm512_set_epi64(13, 12, 5, 4, 9, 8, 1, 0), high = _mm512_set_epi64(15, 14, 7, 6, 11, 10, 3, 2);
    a = _mm512_permutex2var_pd(ac01, low, ac23);
    b = _mm512_permutex2var_pd(be01, low, be23);
    c = _mm512_permutex2var_pd(ac01, high, ac23);
    e = _mm512_permutex2var_pd(be01, high, be23);
}
#elif defined(DEMMAT_LANE_LOADS_AVX2)
// Four lanes' four doubles each (lane k's in v[k]) as four vectors of four.
HWY_INLINE void Transpose(const __m256d* v, __m256d& a, __m256d& b, __m256d& c, __m256d& e) {
    const __m256d ac01 = _mm256_unpacklo_pd(v[0], v[1]), be01 = _mm256_unpackhi_pd(v[0], v[1]);  // a0 a1 c0 c1
    const __m256d ac23 = _mm256_unpacklo_pd(v[2], v[3]), be23 = _mm256_unpackhi_pd(v[2], v[3]);
    a = _mm256_permute2f128_pd(ac01, ac23, 0x20);
    b = _mm256_permute2f128_pd(be01, be23, 0x20);
    c = _mm256_permute2f128_pd(ac01, ac23, 0x31);
    e = _mm256_permute2f128_pd(be01, be23, 0x31);
}
#endif

// The velocities, masses and angular velocities of the lanes' slots from the packed array
// (PackedSlots::motion: slot s's vx, vy, vz, m, wx, wy, wz at 8 s, a 64-byte line), index8 their
// slots times eight: with AVX-512 and AVX2 two aligned loads of each lane's line and two
// transpositions (a lane's inputs in one cache line, where the particle arrays spread them over
// three to five, and no gather of the masses); elsewhere seven gathers. The bits are the same
// either way.
template <class D, typename Slot, class VI>
HWY_INLINE void Motions(D d, const double* HWY_RESTRICT motions, const Slot* HWY_RESTRICT slots, VI index8,
                        hn::Vec<D>& vx, hn::Vec<D>& vy, hn::Vec<D>& vz, hn::Vec<D>& m, hn::Vec<D>& wx,
                        hn::Vec<D>& wy, hn::Vec<D>& wz) {
    const auto row = [&](std::size_t k) { return motions + 8 * static_cast<std::size_t>(slots[k]); };
#if defined(DEMMAT_LANE_LOADS_AVX512)
    if constexpr (hn::MaxLanes(D()) == 8) {
        (void)index8;
        __m256d v[8], w[8];
        for (std::size_t k = 0; k < 8; ++k) v[k] = _mm256_load_pd(row(k)), w[k] = _mm256_load_pd(row(k) + 4);
        __m512d unused;
        Transpose(v, vx.raw, vy.raw, vz.raw, m.raw);
        Transpose(w, wx.raw, wy.raw, wz.raw, unused);
        return;
    }
#elif defined(DEMMAT_LANE_LOADS_AVX2)
    if constexpr (hn::MaxLanes(D()) == 4) {
        (void)index8;
        __m256d v[4], w[4];
        for (std::size_t k = 0; k < 4; ++k) v[k] = _mm256_load_pd(row(k)), w[k] = _mm256_load_pd(row(k) + 4);
        __m256d unused;
        Transpose(v, vx.raw, vy.raw, vz.raw, m.raw);
        Transpose(w, wx.raw, wy.raw, wz.raw, unused);
        return;
    }
#endif
    (void)row;
    vx = hn::GatherIndex(d, motions, index8);
    vy = hn::GatherIndex(d, motions + 1, index8);
    vz = hn::GatherIndex(d, motions + 2, index8);
    m = hn::GatherIndex(d, motions + 3, index8);
    wx = hn::GatherIndex(d, motions + 4, index8);
    wy = hn::GatherIndex(d, motions + 5, index8);
    wz = hn::GatherIndex(d, motions + 6, index8);
}

// The centres and radii of the lanes' slots from the packed array (PackedSlots::sphere: slot s's
// x, y, z, R at 4 s, 32-byte aligned), index4 their slots times four: with AVX-512 and AVX2 one
// aligned load of each lane's four doubles and their transposition, whose fourth vector is
// then the radii (no gather of them: the whole step at 10^4 took 0.93 / 0.95 of the time with
// them gathered); elsewhere four gathers.
template <class D, typename Slot, class VI>
HWY_INLINE void Spheres(D d, const double* HWY_RESTRICT spheres, const Slot* HWY_RESTRICT slots, VI index4,
                        hn::Vec<D>& x, hn::Vec<D>& y, hn::Vec<D>& z, hn::Vec<D>& r) {
    const auto row = [&](std::size_t k) { return spheres + 4 * static_cast<std::size_t>(slots[k]); };
#if defined(DEMMAT_LANE_LOADS_AVX512)
    if constexpr (hn::MaxLanes(D()) == 8) {
        (void)index4;
        __m256d v[8];
        for (std::size_t k = 0; k < 8; ++k) v[k] = _mm256_load_pd(row(k));
        Transpose(v, x.raw, y.raw, z.raw, r.raw);
        return;
    }
#elif defined(DEMMAT_LANE_LOADS_AVX2)
    if constexpr (hn::MaxLanes(D()) == 4) {
        (void)index4;
        __m256d v[4];
        for (std::size_t k = 0; k < 4; ++k) v[k] = _mm256_load_pd(row(k));
        Transpose(v, x.raw, y.raw, z.raw, r.raw);
        return;
    }
#endif
    (void)row;
    x = hn::GatherIndex(d, spheres, index4);
    y = hn::GatherIndex(d, spheres + 1, index4);
    z = hn::GatherIndex(d, spheres + 2, index4);
    r = hn::GatherIndex(d, spheres + 3, index4);
}

// `count` consecutive entries of the pair list from first_entry (rows row[], partners partner[]):
// those that touch (pair_geometry's test, in its order of operations) appended to the queue in
// list order, with what the test read of them, and the entries of the others whose record is not
// empty into `forget` (eq 16: the contact is over). Returns the largest partner of the entries.
std::uint32_t FilterTouching(const PairSources& src, const std::uint32_t* HWY_RESTRICT row,
                    const std::uint32_t* HWY_RESTRICT partner, std::size_t count, std::int64_t first_entry,
                    PairQueue* HWY_RESTRICT queue, std::int64_t* HWY_RESTRICT forget,
                    std::size_t* HWY_RESTRICT forget_count) {
    const Lanes16 d;
    const hn::RebindToSigned<decltype(d)> di;
    const hn::Rebind<std::int32_t, decltype(d)> d32;
    using V = hn::Vec<decltype(d)>;
    const std::size_t lanes = hn::Lanes(d);
    const V zero = hn::Zero(d);
    std::size_t touched = queue->count, forgotten = *forget_count;
    auto entry = hn::Iota(di, first_entry);
    auto farthest = hn::Zero(di);  // the lanes past the count read slot 0
    const auto step = hn::Set(di, static_cast<std::int64_t>(lanes));
    const double* springs = src.spring + 3 * first_entry;
    // the list's arrays are read up to its count only: a last vector that is not whole from a
    // copy (zeros past the count: slot 0, which exists, and empty records)
    HWY_ALIGN std::uint32_t last_row[16], last_partner[16];
    HWY_ALIGN double last_springs[3 * 16];
    for (std::size_t k = 0; k < count; k += lanes) {
        const std::uint32_t *rows = row + k, *partners = partner + k;
        const double* records = springs + 3 * k;
        if (count - k < lanes) {
            std::fill(std::copy_n(rows, count - k, last_row), last_row + lanes, 0u);
            std::fill(std::copy_n(partners, count - k, last_partner), last_partner + lanes, 0u);
            std::fill(std::copy_n(records, 3 * (count - k), last_springs), last_springs + 3 * lanes, 0.0);
            rows = last_row, partners = last_partner, records = last_springs;
        }
        // slots read as int32 (vpmovsxdq): below 2^31, as a list whose entries are counted in
        // uint32 (PairList's offsets) and a store of 2^31 particles (over 1 TB) both imply
        const auto slot = [&](const std::uint32_t* p) {
            return hn::PromoteTo(di, hn::LoadU(d32, reinterpret_cast<const std::int32_t*>(p)));
        };
        const auto i = slot(rows), j = slot(partners);
        farthest = hn::Max(farthest, j);
        V xi, yi, zi, ri, xj, yj, zj, rj;
        Spheres(d, src.sphere, rows, hn::ShiftLeft<2>(i), xi, yi, zi, ri);
        Spheres(d, src.sphere, partners, hn::ShiftLeft<2>(j), xj, yj, zj, rj);
        const V dx = hn::Sub(xi, xj), dy = hn::Sub(yi, yj), dz = hn::Sub(zi, zj);
        const V reach = hn::Add(ri, rj);
        const V d2 = hn::Add(hn::Add(hn::Mul(dx, dx), hn::Mul(dy, dy)), hn::Mul(dz, dz));
        const auto valid = hn::FirstN(d, count - k);
        const auto touching = hn::And(hn::And(hn::Lt(d2, hn::Mul(reach, reach)), hn::Ne(d2, zero)), valid);
        V hx, hy, hz;
        hn::LoadInterleaved3(d, records, hx, hy, hz);
        // forget's test: a record equal to zero (either sign) is left as it is
        const auto empty = hn::And(hn::And(hn::Eq(hx, zero), hn::Eq(hy, zero)), hn::Eq(hz, zero));
        const auto keep = hn::RebindMask(di, touching);
        const auto drop = hn::RebindMask(di, hn::AndNot(hn::Or(touching, empty), valid));
        forgotten += hn::CompressStore(entry, drop, di, forget + forgotten);
        // what the evaluation needs of the touching pairs that the test has read
        PairQueue& q = *queue;
        hn::CompressStore(i, keep, di, q.i + touched);
        hn::CompressStore(j, keep, di, q.j + touched);
        hn::CompressStore(entry, keep, di, q.e + touched);
        hn::CompressStore(dx, touching, d, q.dx + touched);
        hn::CompressStore(dy, touching, d, q.dy + touched);
        hn::CompressStore(dz, touching, d, q.dz + touched);
        hn::CompressStore(ri, touching, d, q.ri + touched);
        hn::CompressStore(rj, touching, d, q.rj + touched);
        hn::CompressStore(hx, touching, d, q.hx + touched);
        hn::CompressStore(hy, touching, d, q.hy + touched);
        touched += hn::CompressStore(hz, touching, d, q.hz + touched);
        entry = hn::Add(entry, step);
    }
    queue->count = touched;
    *forget_count = forgotten;
    return static_cast<std::uint32_t>(hn::GetLane(hn::MaxOfLanes(di, farthest)));
}

// The first `count` queued pairs: the rest of their inputs gathered straight from the particle
// arrays (no copy into the tile), the outputs in the tile, the new springs in hx, hy, hz. The
// queue's lanes past count up to the next vector must name valid slots.
template <class Law>
HWY_FLATTEN void EvaluateQueuedFor(double* HWY_RESTRICT base, const PairSources& src,
                                   const PairQueue* HWY_RESTRICT queue, std::size_t count,
                                   const double* HWY_RESTRICT uniform, double lever_fraction, double dt) {
    using T = PairTile;
    const Lanes16 d;
    const hn::RebindToSigned<decltype(d)> di;
    using V = hn::Vec<decltype(d)>;
    const std::size_t lanes = hn::Lanes(d);
    const PairQueue& q = *queue;
    for (std::size_t k = 0; k < count; k += lanes) {
        const auto out = [&](T::Field f, V v) { hn::Store(v, d, base + f * T::stride + k); };
        const auto i = hn::Load(di, q.i + k), j = hn::Load(di, q.j + k);
        out(T::hx, hn::Load(d, q.hx + k));
        out(T::hy, hn::Load(d, q.hy + k));
        out(T::hz, hn::Load(d, q.hz + k));
        V vix, viy, viz, mi, wix, wiy, wiz, vjx, vjy, vjz, mj, wjx, wjy, wjz;
        Motions(d, src.motion, q.i + k, hn::ShiftLeft<3>(i), vix, viy, viz, mi, wix, wiy, wiz);
        Motions(d, src.motion, q.j + k, hn::ShiftLeft<3>(j), vjx, vjy, vjz, mj, wjx, wjy, wjz);
        PairLanes<Law>(d, base, k, uniform, lever_fraction, dt, hn::Load(d, q.dx + k), hn::Load(d, q.dy + k),
                       hn::Load(d, q.dz + k), hn::Sub(vix, vjx), hn::Sub(viy, vjy), hn::Sub(viz, vjz), wix, wiy,
                       wiz, wjx, wjy, wjz, hn::Load(d, q.ri + k), hn::Load(d, q.rj + k), mi, mj,
                       hn::FirstN(d, count - k));
    }
}

void EvaluateQueued(double* HWY_RESTRICT base, const PairSources& src, const PairQueue* HWY_RESTRICT queue,
                    std::size_t count, const double* HWY_RESTRICT uniform, double lever_fraction, double dt,
                    bool spring_direction) {
    if (spring_direction)
        EvaluateQueuedFor<TiledLaw<SpringDirectionSliding>>(base, src, queue, count, uniform, lever_fraction, dt);
    else
        EvaluateQueuedFor<TiledLaw<SlipVelocitySliding>>(base, src, queue, count, uniform, lever_fraction, dt);
}

// Contacts whose kinematics the caller computed (sphere-wall: sim/contact_pass.hpp
// wall_geometry): the law only.
template <class Law>
HWY_FLATTEN void EvaluateContactTileFor(double* HWY_RESTRICT base, std::size_t count,
                                        const double* HWY_RESTRICT uniform, double dt) {
    using T = PairTile;
    const Lanes16 d;
    const std::size_t lanes = hn::Lanes(d);
    for (std::size_t k = 0; k < count; k += lanes) {
        const auto in = [&](T::Field f) { return Wide(hn::Load(d, base + f * T::stride + k)); };
        LawOnLanes<Law>(base, k, uniform, dt, WideMask(hn::FirstN(d, count - k)),
                        WideKinematics{Wide3{in(T::nx), in(T::ny), in(T::nz)}, in(T::overlap), in(T::contact_radius),
                                       in(T::m_eff), Wide3{in(T::vx), in(T::vy), in(T::vz)}});
    }
}

void EvaluateContactTile(double* HWY_RESTRICT base, std::size_t count, const double* HWY_RESTRICT uniform, double dt,
                         bool spring_direction) {
    if (spring_direction)
        EvaluateContactTileFor<TiledLaw<SpringDirectionSliding>>(base, count, uniform, dt);
    else
        EvaluateContactTileFor<TiledLaw<SlipVelocitySliding>>(base, count, uniform, dt);
}

// `count` consecutive entries of a plane wall's list from first_entry (particle slots slot[]):
// those that touch appended to the contact tile from lane `lanes` on with their kinematics, each
// line wall_geometry's for a plane that does not turn (Wall::proximity, wall_kinematics), in its
// order of operations; the entries apart whose record is not empty into `forget`. Every lane's
// kinematics are computed and the touching ones kept: in a slab between two planes about half of
// the entries touch, and a branch on it was mispredicted as often as not.
std::size_t PlaneWallLanes(double* HWY_RESTRICT base, std::size_t lanes, const PairSources& src,
                           const std::uint32_t* HWY_RESTRICT slot, std::size_t count, std::int64_t first_entry,
                           const PlaneWallSettings& plane, std::int64_t* HWY_RESTRICT lane_slot,
                           std::int64_t* HWY_RESTRICT lane_entry, std::int64_t* HWY_RESTRICT forget,
                           std::size_t* HWY_RESTRICT forget_count) {
    using T = PairTile;
    const Lanes16 d;
    const hn::RebindToSigned<decltype(d)> di;
    const hn::Rebind<std::int32_t, decltype(d)> d32;
    using V = hn::Vec<decltype(d)>;
    const std::size_t vector_lanes = hn::Lanes(d);
    const V zero = hn::Zero(d), fraction = hn::Set(d, plane.lever_fraction);
    const V qx = hn::Set(d, plane.point[0]), qy = hn::Set(d, plane.point[1]), qz = hn::Set(d, plane.point[2]);
    const V nx = hn::Set(d, plane.normal[0]), ny = hn::Set(d, plane.normal[1]), nz = hn::Set(d, plane.normal[2]);
    const V ux = hn::Set(d, plane.velocity[0]), uy = hn::Set(d, plane.velocity[1]), uz = hn::Set(d, plane.velocity[2]);
    std::size_t added = lanes, forgotten = *forget_count;
    auto entry = hn::Iota(di, first_entry);
    const auto step = hn::Set(di, static_cast<std::int64_t>(vector_lanes));
    const double* springs = src.spring + 3 * first_entry;
    // a last vector that is not whole from a copy, as in FilterTouching
    HWY_ALIGN std::uint32_t last_slot[16];
    HWY_ALIGN double last_springs[3 * 16];
    for (std::size_t k = 0; k < count; k += vector_lanes) {
        const std::uint32_t* slots = slot + k;
        const double* records = springs + 3 * k;
        if (count - k < vector_lanes) {
            std::fill(std::copy_n(slots, count - k, last_slot), last_slot + vector_lanes, 0u);
            std::fill(std::copy_n(records, 3 * (count - k), last_springs), last_springs + 3 * vector_lanes, 0.0);
            slots = last_slot, records = last_springs;
        }
        const auto i = hn::PromoteTo(di, hn::LoadU(d32, reinterpret_cast<const std::int32_t*>(slots)));
        V x, y, z, r;
        Spheres(d, src.sphere, slots, hn::ShiftLeft<2>(i), x, y, z, r);
        // the centre's distance dot(x - point, n), and the overlap h = R - distance
        const V distance = hn::Add(hn::Add(hn::Mul(hn::Sub(x, qx), nx), hn::Mul(hn::Sub(y, qy), ny)),
                                   hn::Mul(hn::Sub(z, qz), nz));
        const V h = hn::Sub(r, distance);
        const auto valid = hn::FirstN(d, count - k);
        const auto touching = hn::And(hn::Gt(h, zero), valid);
        V hx, hy, hz;
        hn::LoadInterleaved3(d, records, hx, hy, hz);
        const auto empty = hn::And(hn::And(hn::Eq(hx, zero), hn::Eq(hy, zero)), hn::Eq(hz, zero));
        const auto drop = hn::RebindMask(di, hn::AndNot(hn::Or(touching, empty), valid));
        // (a contact ends at one step of its many: a store of none mostly, skipped)
        if (!hn::AllFalse(di, drop)) forgotten += hn::CompressStore(entry, drop, di, forget + forgotten);
        // v_i - lever (w_i x n) - u, with lever = R - fraction h
        V vx, vy, vz, m, wx, wy, wz;
        Motions(d, src.motion, slots, hn::ShiftLeft<3>(i), vx, vy, vz, m, wx, wy, wz);
        const V lever = hn::Sub(r, hn::Mul(fraction, h));
        const V cx = hn::Sub(hn::Mul(wy, nz), hn::Mul(wz, ny)), cy = hn::Sub(hn::Mul(wz, nx), hn::Mul(wx, nz)),
                cz = hn::Sub(hn::Mul(wx, ny), hn::Mul(wy, nx));
        const auto put = [&](T::Field f, V v) { hn::CompressBlendedStore(v, touching, d, base + f * T::stride + added); };
        put(T::nx, nx), put(T::ny, ny), put(T::nz, nz);
        put(T::vx, hn::Sub(hn::Sub(vx, hn::Mul(lever, cx)), ux));
        put(T::vy, hn::Sub(hn::Sub(vy, hn::Mul(lever, cy)), uy));
        put(T::vz, hn::Sub(hn::Sub(vz, hn::Mul(lever, cz)), uz));
        put(T::overlap, h), put(T::contact_radius, hn::Sqrt(hn::Mul(r, h)));
        put(T::m_eff, m), put(T::lever_i, lever);
        put(T::hx, hx), put(T::hy, hy), put(T::hz, hz);
        const auto keep = hn::RebindMask(di, touching);
        hn::CompressStore(i, keep, di, lane_slot + added);
        added += hn::CompressStore(entry, keep, di, lane_entry + added);
        entry = hn::Add(entry, step);
    }
    *forget_count = forgotten;
    return added;
}

std::int64_t KernelTarget() { return HWY_TARGET; }

}  // namespace HWY_NAMESPACE
}  // namespace demmat
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace demmat {

HWY_EXPORT(EvaluateContactTile);
HWY_EXPORT(FilterTouching);
HWY_EXPORT(EvaluateQueued);
HWY_EXPORT(PlaneWallLanes);
HWY_EXPORT(KernelTarget);

std::uint32_t filter_touching(const PairSources& src, const std::uint32_t* row, const std::uint32_t* partner,
                              std::size_t count, std::int64_t first_entry, PairQueue& queue, std::int64_t* forget,
                              std::size_t* forget_count) {
    return HWY_DYNAMIC_DISPATCH(FilterTouching)(src, row, partner, count, first_entry, &queue, forget, forget_count);
}

void evaluate_queued(PairTile& tile, const PairSources& src, const PairQueue& queue, std::size_t count,
                     const PairTileSettings& s) {
    HWY_DYNAMIC_DISPATCH(EvaluateQueued)(tile.data, src, &queue, count, s.uniform, s.lever_fraction, s.dt,
                                         s.spring_direction);
}

void evaluate_contact_tile(PairTile& tile, std::size_t count, const PairTileSettings& s) {
    HWY_DYNAMIC_DISPATCH(EvaluateContactTile)(tile.data, count, s.uniform, s.dt, s.spring_direction);
}

std::size_t plane_wall_lanes(PairTile& tile, std::size_t lanes, const PairSources& src, const std::uint32_t* slot,
                             std::size_t count, std::int64_t first_entry, const PlaneWallSettings& plane,
                             std::int64_t* lane_slot, std::int64_t* lane_entry, std::int64_t* forget,
                             std::size_t* forget_count) {
    return HWY_DYNAMIC_DISPATCH(PlaneWallLanes)(tile.data, lanes, src, slot, count, first_entry, plane, lane_slot,
                                                lane_entry, forget, forget_count);
}

// The packed rows, stored a double at a time: a version that built each row in registers from
// masked loads and stored it whole was slower at 10^5 (the pass is bound by memory, not by its
// stores), and one with non-temporal stores much slower (the kernels then read the rows from memory).
void pack_spheres(const double* position, const double* radius, std::size_t begin, std::size_t end, double* sphere) {
    for (std::size_t s = begin; s < end; ++s) {
        sphere[4 * s] = position[3 * s];
        sphere[4 * s + 1] = position[3 * s + 1];
        sphere[4 * s + 2] = position[3 * s + 2];
        sphere[4 * s + 3] = radius[s];
    }
}

void pack_motions(const double* velocity, const double* angular_velocity, const double* mass, std::size_t begin,
                  std::size_t end, double* motion) {
    for (std::size_t s = begin; s < end; ++s) {
        double* row = motion + 8 * s;
        row[0] = velocity[3 * s], row[1] = velocity[3 * s + 1], row[2] = velocity[3 * s + 2];
        row[3] = mass[s];
        row[4] = angular_velocity[3 * s], row[5] = angular_velocity[3 * s + 1], row[6] = angular_velocity[3 * s + 2];
        row[7] = 0.0;
    }
}

void PairQueue::pop(std::size_t lanes) {
    count -= lanes;
    for (std::int64_t* a : {i, j, e}) std::copy_n(a + lanes, count, a);
    for (double* a : {dx, dy, dz, ri, rj, hx, hy, hz}) std::copy_n(a + lanes, count, a);
}

const char* pair_tile_target() { return hwy::TargetName(HWY_DYNAMIC_DISPATCH(KernelTarget)()); }

}  // namespace demmat
#endif
