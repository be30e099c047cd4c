#pragma once
// A 3-vector of doubles with the handful of operations the contact kernels need.
// Kept trivially copyable so arrays of Vec3 are plain memory (one array per particle field).
#include <cmath>
#include <cstddef>

namespace demmat {

struct Vec3 {
    double x = 0.0, y = 0.0, z = 0.0;

    constexpr Vec3& operator+=(const Vec3& o) { x += o.x; y += o.y; z += o.z; return *this; }
    constexpr Vec3& operator-=(const Vec3& o) { x -= o.x; y -= o.y; z -= o.z; return *this; }
    constexpr Vec3& operator*=(double s) { x *= s; y *= s; z *= s; return *this; }
    constexpr Vec3& operator/=(double s) { x /= s; y /= s; z /= s; return *this; }
    constexpr double operator[](int k) const { return k == 0 ? x : (k == 1 ? y : z); }
    constexpr double& operator[](int k) { return k == 0 ? x : (k == 1 ? y : z); }
    friend constexpr bool operator==(const Vec3&, const Vec3&) = default;
};

// An array of Vec3 as 3n doubles, x y z of each in turn. Each Vec3 operation is three scalar
// ones, so a loop over the components of arrays does the Vec3 code's arithmetic in its order
// (the same bits), and the compiler vectorises such a loop where it does not one over Vec3.
static_assert(sizeof(Vec3) == 3 * sizeof(double));
inline double* components(Vec3* v) { return reinterpret_cast<double*>(v); }
inline const double* components(const Vec3* v) { return reinterpret_cast<const double*>(v); }

constexpr Vec3 operator+(Vec3 a, const Vec3& b) { return a += b; }
constexpr Vec3 operator-(Vec3 a, const Vec3& b) { return a -= b; }
constexpr Vec3 operator-(const Vec3& a) { return {-a.x, -a.y, -a.z}; }
constexpr Vec3 operator*(Vec3 a, double s) { return a *= s; }
constexpr Vec3 operator*(double s, Vec3 a) { return a *= s; }
constexpr Vec3 operator/(Vec3 a, double s) { return a /= s; }

constexpr double dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
constexpr Vec3 cross(const Vec3& a, const Vec3& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
constexpr double norm2(const Vec3& a) { return dot(a, a); }
inline double norm(const Vec3& a) { return std::sqrt(norm2(a)); }
// Whether components [begin, end) of an array of Vec3 (components()) are all finite
// (core/vec3.cpp: a vectorised scan, one clone per x86 vector width).
bool all_finite(const double* c, std::size_t begin, std::size_t end);
inline bool is_finite(const Vec3& a) { return std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z); }

}  // namespace demmat
