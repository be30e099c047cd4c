#pragma once
// The number types a contact law's arithmetic is written over, so that each law is one source
// for one contact (double) and for a vector of contacts (the pair kernel's Highway vectors,
// sim/pair_tile.cpp; later a device's type).
//
// A number type T has +, -, *, / and unary -, with double constants mixed in; comparisons
// that give its mask type (mask_of<T>: bool for double, a lane mask for vectors) with &&, ||
// and !; and, found by argument-dependent lookup for a vector type and declared here for
// double:
//   select(m, a, b)   m ? a : b, lane by lane (both a and b are computed)
//   sqrt(x), abs(x)
//   all_lanes(m)      whether m holds in every lane (m itself for double)
// A law written with these does each operation of its double form, in the same order, in
// every lane: with no fused multiply-add (the engine is built with -ffp-contract=off) the lanes
// give the double law's bits, which is what the pair kernel's tests check
// (tests/validation/test_pair_tile.cpp). Its branches are selects, so a lane computes both sides and keeps
// one (an untaken side that divides by zero is fine: nothing traps). Where one side is
// expensive and usually not wanted, `if (all_lanes(m)) return ...;` before it skips it: for
// double that is the branch of the scalar code, for vectors it skips the side when no lane
// wants it, and after it m is false for double, so the selects that follow fold away. A branch
// that vectors would seldom take, and that costs them a test, is `if constexpr (is_scalar<T>)`.
//
// A 3-vector over T is vec3_t<T>: Vec3 for double, Lanes3<T> for vectors, with Vec3's
// operations in Vec3's order of operations (a * s and s * a both compute a.x * s, as Vec3 does).
#include <cmath>
#include <concepts>
#include <type_traits>

#include "demmat/core/inline.hpp"
#include "demmat/core/vec3.hpp"

namespace demmat {

template <class T>
struct Lanes3;

// A vector number type declares its mask type as T::mask.
template <class T>
struct NumberTraits {
    using mask = typename T::mask;
    using vec3 = Lanes3<T>;
    static constexpr bool scalar = false;
};
template <>
struct NumberTraits<double> {
    using mask = bool;
    using vec3 = Vec3;
    static constexpr bool scalar = true;
};
template <class T>
using mask_of = typename NumberTraits<T>::mask;
template <class T>
using vec3_t = typename NumberTraits<T>::vec3;
template <class T>
inline constexpr bool is_scalar = NumberTraits<T>::scalar;

// The operations for double. Templates constrained to double exactly, so that they take part
// in no other overload set (a float or an int given to an unqualified sqrt in this namespace
// does not compile rather than convert).
template <std::same_as<double> T>
DEMMAT_ALWAYS_INLINE T select(bool m, T a, T b) {
    return m ? a : b;
}
template <std::same_as<double> T>
DEMMAT_ALWAYS_INLINE T sqrt(T x) {
    return std::sqrt(x);
}
template <std::same_as<double> T>
DEMMAT_ALWAYS_INLINE T abs(T x) {
    return std::abs(x);
}
DEMMAT_ALWAYS_INLINE bool all_lanes(bool m) { return m; }
DEMMAT_ALWAYS_INLINE Vec3 select(bool m, const Vec3& a, const Vec3& b) { return m ? a : b; }

// Vec3's operations on three lanes' numbers, each in Vec3's order of operations.
template <class T>
struct Lanes3 {
    T x{}, y{}, z{};

    DEMMAT_ALWAYS_INLINE Lanes3& operator+=(const Lanes3& o) { return *this = *this + o; }
    DEMMAT_ALWAYS_INLINE Lanes3& operator-=(const Lanes3& o) { return *this = *this - o; }
    DEMMAT_ALWAYS_INLINE Lanes3& operator*=(const T& s) { return *this = *this * s; }

    DEMMAT_ALWAYS_INLINE friend Lanes3 operator+(const Lanes3& a, const Lanes3& b) {
        return {a.x + b.x, a.y + b.y, a.z + b.z};
    }
    DEMMAT_ALWAYS_INLINE friend Lanes3 operator-(const Lanes3& a, const Lanes3& b) {
        return {a.x - b.x, a.y - b.y, a.z - b.z};
    }
    DEMMAT_ALWAYS_INLINE friend Lanes3 operator-(const Lanes3& a) { return {-a.x, -a.y, -a.z}; }
    DEMMAT_ALWAYS_INLINE friend Lanes3 operator*(const Lanes3& a, const T& s) { return {a.x * s, a.y * s, a.z * s}; }
    DEMMAT_ALWAYS_INLINE friend Lanes3 operator*(const T& s, const Lanes3& a) { return {a.x * s, a.y * s, a.z * s}; }
    DEMMAT_ALWAYS_INLINE friend Lanes3 operator/(const Lanes3& a, const T& s) { return {a.x / s, a.y / s, a.z / s}; }
    DEMMAT_ALWAYS_INLINE friend T dot(const Lanes3& a, const Lanes3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
    DEMMAT_ALWAYS_INLINE friend Lanes3 cross(const Lanes3& a, const Lanes3& b) {
        return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
    }
    DEMMAT_ALWAYS_INLINE friend T norm2(const Lanes3& a) { return dot(a, a); }
    DEMMAT_ALWAYS_INLINE friend T norm(const Lanes3& a) { return sqrt(norm2(a)); }
    DEMMAT_ALWAYS_INLINE friend Lanes3 select(const mask_of<T>& m, const Lanes3& a, const Lanes3& b) {
        return {select(m, a.x, b.x), select(m, a.y, b.y), select(m, a.z, b.z)};
    }
};

}  // namespace demmat
