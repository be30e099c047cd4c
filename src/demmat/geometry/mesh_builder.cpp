// Vertex welding for meshes (mesh_builder.hpp): a hash of cells one tolerance wide, so that a
// vertex is compared only with those in its own and the 26 neighbouring cells.
#include "demmat/geometry/mesh_builder.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "demmat/geometry/wall.hpp"

namespace demmat {

namespace {
constexpr double kWeldFraction = 1e-9;  // of the box diagonal
}

MeshBuilder::MeshBuilder(const Vec3& lo, const Vec3& hi) : lo_(lo) {
    tolerance_ = kWeldFraction * norm(hi - lo);
    if (!(tolerance_ > 0) || !std::isfinite(tolerance_)) {  // no extent: nothing can be welded apart
        tolerance_ = 1.0;
        if (!is_finite(lo_)) lo_ = {};
    }
}

std::uint64_t MeshBuilder::key(long long x, long long y, long long z) const {
    std::uint64_t h = static_cast<std::uint64_t>(x) * 0x9E3779B97F4A7C15ull;
    h ^= static_cast<std::uint64_t>(y) * 0xC2B2AE3D27D4EB4Full + (h << 6) + (h >> 2);
    h ^= static_cast<std::uint64_t>(z) * 0x165667B19E3779F9ull + (h << 6) + (h >> 2);
    return h;
}

std::uint32_t MeshBuilder::weld(const Vec3& p) {
    const auto cell = [&](double x, double o) {
        const double t = std::floor((x - o) / tolerance_);
        return std::isfinite(t) ? static_cast<long long>(std::clamp(t, -4e18, 4e18)) : 0LL;
    };
    const long long cx = cell(p.x, lo_.x), cy = cell(p.y, lo_.y), cz = cell(p.z, lo_.z);
    const double tol2 = tolerance_ * tolerance_;
    const auto search = [&](std::uint64_t k) -> std::int64_t {
        const auto it = first_.find(k);
        if (it == first_.end()) return -1;
        for (std::uint32_t v = it->second;; v = next_[v]) {
            if (norm2(vertices_[v] - p) <= tol2) return v;
            if (next_[v] == v) return -1;  // the first vertex of the chain points to itself
        }
    };
    // its own cell first: in a mesh most corners repeat a vertex exactly
    const std::uint64_t own = key(cx, cy, cz);
    if (const auto v = search(own); v >= 0) return static_cast<std::uint32_t>(v);
    for (long long dz = -1; dz <= 1; ++dz)
        for (long long dy = -1; dy <= 1; ++dy)
            for (long long dx = -1; dx <= 1; ++dx)
                if (dx || dy || dz)
                    if (const auto v = search(key(cx + dx, cy + dy, cz + dz)); v >= 0) return static_cast<std::uint32_t>(v);
    const auto v = static_cast<std::uint32_t>(vertices_.size());
    vertices_.push_back(p);
    const auto [it, inserted] = first_.try_emplace(own, v);
    next_.push_back(inserted ? v : it->second);
    it->second = v;
    return v;
}

void MeshBuilder::add(const Vec3* vertices, std::size_t count) {
    for (std::size_t k = 0; k < count; ++k) corners_.push_back(weld(vertices[k]));
    offsets_.push_back(static_cast<std::uint32_t>(corners_.size()));
}

std::shared_ptr<const Mesh> MeshBuilder::build(bool drop_invalid, std::size_t* dropped) && {
    first_ = {};
    next_ = {};
    if (drop_invalid) {
        std::size_t out = 0, kept = 0;
        std::vector<Vec3> corners;
        for (std::size_t f = 0; f + 1 < offsets_.size(); ++f) {
            corners.clear();
            for (std::uint32_t c = offsets_[f]; c < offsets_[f + 1]; ++c) corners.push_back(vertices_[corners_[c]]);
            if (!validate(WallDef::polygon(corners)).empty()) {
                if (dropped) ++*dropped;
                continue;
            }
            const std::uint32_t begin = offsets_[f], end = offsets_[f + 1];
            offsets_[kept] = static_cast<std::uint32_t>(out);
            for (std::uint32_t c = begin; c < end; ++c) corners_[out++] = corners_[c];
            ++kept;
        }
        offsets_[kept] = static_cast<std::uint32_t>(out);
        offsets_.resize(kept + 1);
        corners_.resize(out);
        if (kept == 0) throw std::invalid_argument("no face is left once vertices closer than 1e-9 of the mesh are welded");
    }
    vertices_.shrink_to_fit();
    corners_.shrink_to_fit();
    return std::make_shared<const Mesh>(std::move(vertices_), std::move(offsets_), std::move(corners_));
}

}  // namespace demmat
