#pragma once
// Rotations of rigid walls: unit quaternions and their matrices. A wall's rotation is never
// stepped: it is rebuilt at every time from the closed-form angle of its motion (wall.hpp), as
// a quaternion from a rotation vector, composed with the rotation its motion started from. So
// it does not drift from orthogonality however long the run, and a run restarted from a
// checkpoint computes the same bits as the uninterrupted one.
#include <cmath>

#include "demmat/core/vec3.hpp"

namespace demmat {

struct Quat {
    double w = 1, x = 0, y = 0, z = 0;  // the identity by default
    friend constexpr bool operator==(const Quat&, const Quat&) = default;
};

// a after b
inline Quat operator*(const Quat& a, const Quat& b) {
    return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z, a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
            a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x, a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}

inline Quat conjugate(const Quat& q) { return {q.w, -q.x, -q.y, -q.z}; }

inline Quat normalized(const Quat& q) {
    const double s = 1.0 / std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
    return {q.w * s, q.x * s, q.y * s, q.z * s};
}

// The rotation by |theta| about theta / |theta| (right-handed); exactly the identity for zero,
// so a wall that does not turn keeps its identity rotation bit for bit.
inline Quat quat_from_rotation_vector(const Vec3& theta) {
    const double angle = norm(theta);
    if (angle == 0.0) return {};
    const double s = std::sin(0.5 * angle) / angle;
    return normalized({std::cos(0.5 * angle), s * theta.x, s * theta.y, s * theta.z});
}

// The angle of the rotation, in [0, pi]; atan2 keeps it accurate near 0 and pi alike, where
// acos of the scalar part would lose half the digits.
inline double rotation_angle(const Quat& q) {
    const double v = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z);
    return 2.0 * std::atan2(v, std::abs(q.w));
}

// A rotation matrix by rows.
struct Mat3 {
    Vec3 r0{1, 0, 0}, r1{0, 1, 0}, r2{0, 0, 1};
    Vec3 operator*(const Vec3& v) const { return {dot(r0, v), dot(r1, v), dot(r2, v)}; }
    // the transpose, the inverse rotation
    Vec3 transposed_times(const Vec3& v) const { return r0 * v.x + r1 * v.y + r2 * v.z; }
};

inline Mat3 matrix_of(const Quat& q) {
    const double w = q.w, x = q.x, y = q.y, z = q.z;
    return {{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)},
            {2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)},
            {2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)}};
}

}  // namespace demmat
