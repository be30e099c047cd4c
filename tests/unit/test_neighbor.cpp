// Neighbour search: the Verlet lists against brute force on random polydisperse packings, the
// rebuild criterion, and contact history across rebuilds.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "demmat/geometry/mesh.hpp"
#include "demmat/geometry/wall.hpp"
#include "demmat/neighbor/neighbor_search.hpp"
#include "demmat/neighbor/spatial_order.hpp"
#include "demmat/particles/particles.hpp"

using namespace demmat;

namespace {

using PairSet = std::vector<std::pair<std::uint32_t, std::uint32_t>>;

constexpr double kR0 = 1e-3;  // smallest radius; radii up to 4 kR0

// n particles in a cube of edge 100 kR0 (solid fraction ~0.3 for n = 3000; overlaps allowed),
// radii uniform in [kR0, 4 kR0] with a quarter of them exactly kR0 or 4 kR0, plus a far outlier
// and a far pair of outliers that touch each other.
ParticleStore random_packing(unsigned seed, std::size_t n) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    ParticleStore p;
    const double edge = 100 * kR0;
    for (std::size_t i = 0; i < n; ++i) {
        double r = kR0 * (1.0 + 3.0 * u(rng));
        if (i % 8 == 0) r = kR0;
        if (i % 8 == 1) r = 4 * kR0;
        p.append(static_cast<ParticleId>(i), r, 1.0, 0, {edge * u(rng), edge * u(rng), edge * u(rng)}, {}, {});
    }
    p.append(static_cast<ParticleId>(n), 2 * kR0, 1.0, 0, {37.0, -12.0, 55.0}, {}, {});
    p.append(static_cast<ParticleId>(n + 1), kR0, 1.0, 0, {-20.0, 40.0, -3.0}, {}, {});
    p.append(static_cast<ParticleId>(n + 2), 4 * kR0, 1.0, 0, {-20.0, 40.0 + 4.9 * kR0, -3.0}, {}, {});
    return p;
}

// All pairs i < j with |x_i - x_j| < R_i + R_j + skin, O(N^2).
PairSet brute_pairs(const ParticleStore& p, double skin, double extra = 0.0) {
    PairSet out;
    for (std::uint32_t i = 0; i < p.size(); ++i)
        for (std::uint32_t j = i + 1; j < p.size(); ++j) {
            const double reach = p.radius[i] + skin + p.radius[j] + extra;
            if (norm2(p.position[i] - p.position[j]) < reach * reach) out.emplace_back(i, j);
        }
    return out;
}

PairSet listed_pairs(const PairList& list) {
    PairSet out;
    for (std::uint32_t i = 0; i < list.rows(); ++i)
        for (std::uint32_t e = list.row_begin(i); e < list.row_end(i); ++e) out.emplace_back(i, list.partner(e));
    return out;
}

std::vector<std::uint32_t> listed_wall(WallList& list, std::size_t w) {
    std::vector<std::uint32_t> out;
    for (std::uint32_t e = list.begin(w); e < list.end(w); ++e) out.push_back(list.particle(e));
    return out;
}

// Entry of pair (i, j) in the list, or -1.
long entry_of(const PairList& list, std::uint32_t i, std::uint32_t j) {
    for (std::uint32_t e = list.row_begin(i); e < list.row_end(i); ++e)
        if (list.partner(e) == j) return e;
    return -1;
}

// Distance from x to the rectangle centre c +- a u_hat +- b v_hat, independent of Wall:
// clamp the in-plane coordinates to the rectangle, measure to that point.
double rectangle_distance(const Vec3& x, const Vec3& c, const Vec3& u, const Vec3& v) {
    const double a = norm(u), b = norm(v);
    const Vec3 uh = u / a, vh = v / b, d = x - c;
    const double s = std::clamp(dot(d, uh), -a, a), t = std::clamp(dot(d, vh), -b, b);
    return norm(d - s * uh - t * vh);
}

Vec3 random_unit(std::mt19937_64& rng) {
    std::normal_distribution<double> g(0.0, 1.0);
    Vec3 v{g(rng), g(rng), g(rng)};
    return v / norm(v);
}

}  // namespace

class PairListVsBruteForce : public ::testing::TestWithParam<std::tuple<unsigned, double>> {};

TEST_P(PairListVsBruteForce, SameSetOfPairs) {
    const auto [seed, skin_factor] = GetParam();
    const ParticleStore p = random_packing(seed, 3000);
    const double skin = skin_factor * kR0;
    const PairSet brute = brute_pairs(p, skin);  // sorted by (i, j) by construction
    // one thread, two and three (the parallel build: each thread's block of rows searched into
    // its own buffer, the blocks copied into place; three make blocks of unequal size): the same list
    for (int threads : {2, 3, 1}) {
        NeighborSearch search(skin);
        search.set_threads(threads);
        ASSERT_TRUE(search.update(p, {}));
        const PairSet listed = listed_pairs(search.pairs());
        // each row of the list is sorted by partner with no duplicates: the vectors compare equal
        EXPECT_EQ(listed.size(), brute.size()) << threads << " threads";
        EXPECT_TRUE(listed == brute) << "pair list differs from brute force with " << threads << " threads";
    }
    NeighborSearch search(skin);
    ASSERT_TRUE(search.update(p, {}));
    // the far outlier pair is found, the far single outlier has no partner
    EXPECT_GE(entry_of(search.pairs(), 3001, 3002), 0);
    EXPECT_EQ(search.pairs().row_end(3000) - search.pairs().row_begin(3000), 0u);
    // the packing is dense enough for the comparison to mean something
    EXPECT_GT(brute.size(), 3000u);
}

INSTANTIATE_TEST_SUITE_P(Seeds, PairListVsBruteForce,
                         ::testing::Combine(::testing::Values(1u, 2u, 3u, 4u), ::testing::Values(0.3, 2.0)));

TEST(NeighborSearch, PlaneWallListEqualsBruteForce) {
    // seed 6 with 5000 particles and 2 threads: the walls' lists are built in parallel
    for (unsigned seed : {5u, 6u}) {
        const ParticleStore p = random_packing(seed, seed == 5u ? 3000 : 5000);
        const double skin = 0.3 * kR0;
        // an oblique plane through the middle of the box: the one-sided rule lists every
        // particle with signed distance < R + skin, so the whole half behind it too; and its
        // opposite, listing the other half
        const Vec3 n = Vec3{0.3, -0.4, 0.866} / norm(Vec3{0.3, -0.4, 0.866}), point{0.05, 0.05, 0.05};
        std::vector<Wall> walls{Wall(WallDef::plane_through(point, n)), Wall(WallDef::plane_through(point, -n))};
        NeighborSearch search(skin);
        search.set_threads(seed == 5u ? 1 : 2);
        search.update(p, walls);
        for (std::size_t w = 0; w < 2; ++w) {
            const Vec3 normal = w == 0 ? n : -n;
            std::vector<std::uint32_t> brute;
            for (std::uint32_t i = 0; i < p.size(); ++i)
                if (dot(p.position[i] - point, normal) < p.radius[i] + skin) brute.push_back(i);
            EXPECT_EQ(listed_wall(search.wall_contacts(), w), brute) << "seed " << seed << " wall " << w;
            EXPECT_GT(brute.size(), 1000u);
        }
    }
}

TEST(NeighborSearch, PolygonWallListsEqualBruteForce) {
    const ParticleStore p = random_packing(7, 3000);
    const double skin = 0.3 * kR0;
    std::mt19937_64 rng(99);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    struct Rect { Vec3 c, u, v; };
    std::vector<Rect> rects;
    std::vector<Wall> walls;
    for (int k = 0; k < 60; ++k) {
        // small rectangles (half edges 2-10 kR0), randomly oriented, some sticking out of the box
        const Vec3 c{0.11 * u(rng) - 0.005, 0.11 * u(rng) - 0.005, 0.11 * u(rng) - 0.005};
        const Vec3 a = random_unit(rng);
        Vec3 b = cross(a, random_unit(rng));
        b = b / norm(b);
        const Rect r{c, (2 + 8 * u(rng)) * kR0 * a, (2 + 8 * u(rng)) * kR0 * b};
        rects.push_back(r);
        walls.emplace_back(WallDef::rectangle(r.c, r.u, r.v));
    }
    // one far from everything, and a triangle (checked against Wall::proximity itself)
    rects.push_back({{5, 5, 5}, {kR0, 0, 0}, {0, kR0, 0}});
    walls.emplace_back(WallDef::rectangle(rects.back().c, rects.back().u, rects.back().v));
    walls.emplace_back(WallDef::polygon({{0.04, 0.04, 0.05}, {0.052, 0.041, 0.05}, {0.045, 0.055, 0.047}}));

    NeighborSearch search(skin);
    search.update(p, walls);
    std::size_t total = 0;
    for (std::size_t w = 0; w < walls.size(); ++w) {
        std::vector<std::uint32_t> brute;
        for (std::uint32_t i = 0; i < p.size(); ++i) {
            const double d = w < rects.size() ? rectangle_distance(p.position[i], rects[w].c, rects[w].u, rects[w].v)
                                              : walls[w].proximity(p.position[i]).distance;
            if (d < p.radius[i] + skin) brute.push_back(i);
        }
        EXPECT_EQ(listed_wall(search.wall_contacts(), w), brute) << "wall " << w;
        total += brute.size();
    }
    EXPECT_EQ(listed_wall(search.wall_contacts(), rects.size() - 1).size(), 0u);
    EXPECT_GT(total, 100u);
}

// Between rebuilds the lists stay complete: after every move that does not trigger a rebuild,
// every pair in contact (and every particle touching a wall) is still listed.
TEST(NeighborSearch, ListsStayCompleteBetweenRebuilds) {
    ParticleStore p = random_packing(11, 1000);
    const double skin = 0.5 * kR0;
    std::vector<Wall> walls{Wall(WallDef::plane_through({0, 0, 0.02}, {0, 0, 1}))};
    WallDef moving = WallDef::rectangle({0.05, 0.05, 0.05}, {0.01, 0, 0}, {0, 0.01, 0});
    moving.motion.velocity = {0, 0, 0.01};  // 1 cm/s: crosses the packing, 0.1 skin per 5 ms
    walls.emplace_back(moving);
    NeighborSearch search(skin);
    std::mt19937_64 rng(3);
    std::normal_distribution<double> g(0.0, 0.05 * skin);
    std::size_t rebuilds = 0, checks = 0;
    for (int it = 0; it < 60; ++it) {
        for (auto& w : walls) w.move_to(0.005 * it);
        for (std::size_t i = 0; i < p.size(); ++i) p.position[i] += Vec3{g(rng), g(rng), g(rng)};
        rebuilds += search.update(p, walls);
        // contacts: overlap > 0 with no skin at all
        for (const auto& [i, j] : brute_pairs(p, 0.0)) {
            ASSERT_GE(entry_of(search.pairs(), i, j), 0) << "iteration " << it << ": pair " << i << "-" << j;
            ++checks;
        }
        for (std::size_t w = 0; w < walls.size(); ++w) {
            const auto listed = listed_wall(search.wall_contacts(), w);
            for (std::uint32_t i = 0; i < p.size(); ++i) {
                if (walls[w].proximity(p.position[i]).distance < p.radius[i]) {
                    ASSERT_TRUE(std::binary_search(listed.begin(), listed.end(), i))
                        << "iteration " << it << ": wall " << w << " particle " << i;
                }
            }
        }
    }
    EXPECT_GT(rebuilds, 2u);   // the moves did use up the skin several times
    EXPECT_LT(rebuilds, 60u);  // and not at every step
    EXPECT_GT(checks, 1000u);
}

// The half-skin rule: two particles approach each other by at most 2 d_p, so the list is
// rebuilt when 2 d_p > skin; a wall by d_p + d_w.
TEST(NeighborSearch, RebuildCriterion) {
    ParticleStore p = random_packing(12, 200);
    const double skin = 0.4 * kR0;
    std::vector<Wall> walls{Wall(WallDef::plane_through({0, 0, 0}, {0, 0, 1}))};
    WallDef d = WallDef::plane_through({0, 0, 0.1}, {0, 0, -1});
    d.motion.velocity = {0, 0, -1};
    walls.emplace_back(d);
    NeighborSearch search(skin);
    EXPECT_TRUE(search.update(p, walls));
    EXPECT_FALSE(search.update(p, walls));  // nothing moved
    p.position[7].x += 0.45 * skin;         // 2 * 0.45 skin < skin
    EXPECT_FALSE(search.update(p, walls));
    p.position[7].x += 0.1 * skin;          // 2 * 0.55 skin > skin
    EXPECT_TRUE(search.update(p, walls));
    walls[1].move_to(0.9 * skin);           // wall 0.9 skin, particles 0
    EXPECT_FALSE(search.update(p, walls));
    walls[1].move_to(1.1 * skin);
    EXPECT_TRUE(search.update(p, walls));
    search.invalidate();
    EXPECT_TRUE(search.update(p, walls));
    EXPECT_EQ(search.builds(), 4u);
}

// Contact history is carried across a rebuild for pairs still listed, and forgotten for pairs
// that left the list.
class PairHistory : public ::testing::TestWithParam<int> {};  // thread count of the builds

TEST_P(PairHistory, CarriedAcrossRebuild) {
    ParticleStore p = random_packing(21, 1500);
    const double skin = 0.5 * kR0;
    NeighborSearch search(skin);
    search.set_threads(GetParam());
    search.update(p, {});
    // mark every entry with its own pair: (i, j, 1)
    PairList& list = search.pairs();
    std::set<std::pair<std::uint32_t, std::uint32_t>> marked;
    for (std::uint32_t i = 0; i < list.rows(); ++i)
        for (std::uint32_t e = list.row_begin(i); e < list.row_end(i); ++e) {
            list.history(e) = Vec3{double(i), double(list.partner(e)), 1.0};
            marked.emplace(i, list.partner(e));
        }
    ASSERT_GT(marked.size(), 500u);

    // move every particle slightly, and one particle (one with partners in its row) far away,
    // then force a rebuild
    std::uint32_t leaver = 0;
    while (list.row_end(leaver) == list.row_begin(leaver)) ++leaver;
    std::vector<std::uint32_t> partners;
    for (std::uint32_t e = list.row_begin(leaver); e < list.row_end(leaver); ++e) partners.push_back(list.partner(e));
    std::mt19937_64 rng(5);
    std::normal_distribution<double> g(0.0, 0.02 * kR0);
    for (std::size_t i = 0; i < p.size(); ++i) p.position[i] += Vec3{g(rng), g(rng), g(rng)};
    const Vec3 home = p.position[leaver];
    p.position[leaver] = {1.0, 1.0, 1.0};
    search.invalidate();
    ASSERT_TRUE(search.update(p, {}));

    std::size_t carried = 0;
    for (std::uint32_t i = 0; i < list.rows(); ++i)
        for (std::uint32_t e = list.row_begin(i); e < list.row_end(i); ++e) {
            const std::uint32_t j = list.partner(e);
            ASSERT_NE(j, leaver);
            if (marked.count({i, j})) {
                ASSERT_EQ(list.history(e), (Vec3{double(i), double(j), 1.0})) << i << "-" << j;
                ++carried;
            } else {
                ASSERT_EQ(list.history(e), Vec3{}) << "new pair " << i << "-" << j;
            }
        }
    EXPECT_GT(carried, marked.size() * 9 / 10);  // almost all pairs survive a small move
    EXPECT_EQ(list.row_end(leaver) - list.row_begin(leaver), 0u);

    // the particle back home: its pairs are listed again, with no history left
    p.position[leaver] = home;
    search.invalidate();
    ASSERT_TRUE(search.update(p, {}));
    std::size_t back = 0;
    for (std::uint32_t j : partners) {
        const long e = entry_of(list, leaver, j);
        if (e < 0) continue;
        ++back;
        EXPECT_EQ(list.history(static_cast<std::uint32_t>(e)), Vec3{}) << "pair " << leaver << "-" << j;
    }
    EXPECT_GT(back, 0u);
}

INSTANTIATE_TEST_SUITE_P(Threads, PairHistory, ::testing::Values(1, 2));

TEST(NeighborSearch, WallHistoryCarriedAcrossRebuild) {
    ParticleStore p = random_packing(22, 1500);
    const double skin = 0.5 * kR0;
    std::vector<Wall> walls{Wall(WallDef::plane_through({0, 0, 0.01}, {0, 0, 1})),
                            Wall(WallDef::rectangle({0.05, 0.05, 0.05}, {0.01, 0, 0}, {0, 0, 0.01}))};
    NeighborSearch search(skin);
    search.update(p, walls);
    WallList& list = search.wall_contacts();
    std::set<std::pair<std::size_t, std::uint32_t>> marked;
    for (std::size_t w = 0; w < list.walls(); ++w)
        for (std::uint32_t e = list.begin(w); e < list.end(w); ++e) {
            list.history(e) = Vec3{double(w), double(list.particle(e)), 2.0};
            marked.emplace(w, list.particle(e));
        }
    ASSERT_GT(marked.size(), 50u);
    const std::uint32_t leaver = list.particle(list.begin(1));  // a particle near the rectangle
    const Vec3 home = p.position[leaver];
    p.position[leaver] = {1, 1, 1};
    search.invalidate();
    ASSERT_TRUE(search.update(p, walls));
    std::size_t carried = 0;
    for (std::size_t w = 0; w < list.walls(); ++w)
        for (std::uint32_t e = list.begin(w); e < list.end(w); ++e) {
            const std::uint32_t i = list.particle(e);
            if (marked.count({w, i})) {
                EXPECT_EQ(list.history(e), (Vec3{double(w), double(i), 2.0}));
                ++carried;
            } else {
                EXPECT_EQ(list.history(e), Vec3{});
            }
            EXPECT_FALSE(w == 1 && i == leaver);
        }
    EXPECT_EQ(carried, marked.size() - 1);  // nothing else moved: all but the leaver survive
    p.position[leaver] = home;
    search.invalidate();
    search.update(p, walls);
    bool found = false;
    for (std::uint32_t e = list.begin(1); e < list.end(1); ++e)
        if (list.particle(e) == leaver) {
            found = true;
            EXPECT_EQ(list.history(e), Vec3{});  // it left: its history is gone
        }
    EXPECT_TRUE(found);
}

// A sort reorders the particles and the lists follow them (NeighborSearch::permute) instead of
// being rebuilt: the permuted lists are the lists a build for the new order gives, and every
// record stays with its pair, delta_t and the rolling spring seen from the new row's particle
// where the pair's two slots swapped order, a cohesive state (the third vector) unchanged, and
// each wall entry's record and mesh slots with its particle.
TEST(NeighborSearch, PermutedListsAreTheRebuiltListsWithTheirHistories) {
    ParticleStore p = random_packing(23, 3000);
    const double skin = 0.5 * kR0;
    const std::vector<std::vector<Vec3>> faces{{{0.02, 0.02, 0.03}, {0.08, 0.02, 0.03}, {0.05, 0.08, 0.035}}};
    const std::vector<Wall> walls{Wall(WallDef::plane_through({0, 0, 0.01}, {0, 0, 1})),
                                  Wall(WallDef::rectangle({0.05, 0.05, 0.05}, {0.01, 0, 0}, {0, 0, 0.01})),
                                  Wall(WallDef::from_mesh(Mesh::from_polygons(faces)))};
    NeighborSearch search(skin);
    search.set_history_width(3);
    search.update(p, walls);
    PairList& pairs = search.pairs();
    WallList& list = search.wall_contacts();
    const auto id = [&](std::uint32_t slot) { return static_cast<double>(p.id[slot]); };
    for (std::uint32_t i = 0; i < pairs.rows(); ++i)
        for (std::uint32_t e = pairs.row_begin(i); e < pairs.row_end(i); ++e) {
            Vec3* r = pairs.record(e);
            const double a = id(i), b = id(pairs.partner(e));
            r[0] = {a, b, 1.0};
            r[1] = {a + 0.5, b, 2.0};
            r[2] = {a, b, 3.0};
        }
    std::size_t mesh_entries = 0;
    for (std::size_t w = 0; w < list.walls(); ++w)
        for (std::uint32_t e = list.begin(w); e < list.end(w); ++e) {
            const double i = id(list.particle(e));
            for (std::size_t v = 0; v < 3; ++v) list.record(e)[v] = {double(w), i, double(v)};
            if (list.has_slots(w)) {
                list.mesh_slots(w, e)[1].history[0] = {i, 4.0, 4.0};
                list.mesh_slots(w, e)[1].normal = {0, 0, 1};
                ++mesh_entries;
            }
        }
    ASSERT_GT(pairs.size(), 3000u);
    ASSERT_GT(mesh_entries, 5u);

    std::vector<std::size_t> order(p.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::shuffle(order.begin(), order.end(), std::mt19937_64(4));
    p.permute(order);
    search.permute(order);
    EXPECT_FALSE(search.needs_rebuild(p, walls));  // the positions at the build moved too

    NeighborSearch fresh(skin);
    fresh.set_history_width(3);
    fresh.update(p, walls);
    ASSERT_TRUE(listed_pairs(pairs) == listed_pairs(fresh.pairs()));
    std::size_t reversed = 0;
    for (std::uint32_t i = 0; i < pairs.rows(); ++i)
        for (std::uint32_t e = pairs.row_begin(i); e < pairs.row_end(i); ++e) {
            const Vec3* r = pairs.record(e);
            const double a = id(i), b = id(pairs.partner(e));
            // written for the row of the lower id of the two: the same row, or the other one
            const bool same = r[2] == Vec3{a, b, 3.0};
            ASSERT_TRUE(same || r[2] == (Vec3{b, a, 3.0})) << "pair " << a << "-" << b;
            const double row = same ? a : b, other = same ? b : a, sign = same ? 1.0 : -1.0;
            EXPECT_EQ(r[0], (sign * Vec3{row, other, 1.0}));
            EXPECT_EQ(r[1], (sign * Vec3{row + 0.5, other, 2.0}));
            reversed += !same;
        }
    EXPECT_GT(reversed, pairs.size() / 4);  // a shuffle swaps about half the pairs
    for (std::size_t w = 0; w < list.walls(); ++w) {
        ASSERT_EQ(listed_wall(list, w), listed_wall(fresh.wall_contacts(), w)) << "wall " << w;
        for (std::uint32_t e = list.begin(w); e < list.end(w); ++e) {
            const double i = id(list.particle(e));
            for (std::size_t v = 0; v < 3; ++v) EXPECT_EQ(list.record(e)[v], (Vec3{double(w), i, double(v)}));
            if (list.has_slots(w)) {
                EXPECT_EQ(list.mesh_slots(w, e)[1].history[0], (Vec3{i, 4.0, 4.0}));
                EXPECT_EQ(list.mesh_slots(w, e)[0].normal, Vec3{});
            }
        }
    }
}

// Particles appended to valid lists (a pour, NeighborSearch::append): in two rounds without the
// others moving, the lists equal a fresh build's at the same positions, pair for pair in the same
// order, and each wall's entries too; the old entries keep their histories, the new start at
// zero; nothing is rebuilt. Appends are refused after a permutation (the grid names old slots),
// for a sphere larger than the cells were sized for, and when the lists are not valid.
TEST(NeighborSearch, AppendedParticlesJoinTheListsAsABuildListsThem) {
    ParticleStore p = random_packing(29, 2000);
    const double skin = 0.5 * kR0;
    const std::vector<std::vector<Vec3>> faces{{{0.02, 0.02, 0.03}, {0.08, 0.02, 0.03}, {0.05, 0.08, 0.035}}};
    const std::vector<Wall> walls{Wall(WallDef::plane_through({0, 0, 0.01}, {0, 0, 1})),
                                  Wall(WallDef::rectangle({0.05, 0.05, 0.05}, {0.01, 0, 0}, {0, 0, 0.01})),
                                  Wall(WallDef::from_mesh(Mesh::from_polygons(faces)))};
    NeighborSearch search(skin);
    search.set_history_width(2);
    search.update(p, walls);
    PairList& pairs = search.pairs();
    WallList& list = search.wall_contacts();
    for (std::uint32_t e = 0; e < pairs.size(); ++e) pairs.record(e)[1] = {double(e), 1.0, 2.0};
    for (std::uint32_t e = 0; e < list.size(); ++e) list.record(e)[1] = {double(e), 3.0, 4.0};
    const std::size_t old_pairs = pairs.size(), old_wall = list.size(), builds = search.builds();
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(0.0, 0.1);
    for (int round = 0; round < 2; ++round) {
        const std::size_t first = p.size();
        for (int k = 0; k < 150; ++k)
            p.append(static_cast<ParticleId>(5000 + 150 * round + k), kR0 * (1.0 + 3.0 * u(rng) * 10), 1.0, 0,
                     {u(rng), u(rng), u(rng)}, {}, {});
        ASSERT_TRUE(search.append(p, walls)) << round;
        EXPECT_FALSE(search.needs_rebuild(p, walls));
        EXPECT_EQ(search.positions_at_build().size(), p.size());
        for (std::uint32_t i = 0; i < pairs.rows(); ++i)
            for (std::uint32_t e = pairs.row_begin(i); e < pairs.row_end(i); ++e)
                if (pairs.partner(e) >= first) EXPECT_EQ(pairs.record(e)[1], Vec3{}) << "a new pair starts at zero";
    }
    EXPECT_EQ(search.builds(), builds) << "nothing rebuilt";
    NeighborSearch fresh(skin);
    fresh.set_history_width(2);
    fresh.update(p, walls);
    ASSERT_TRUE(listed_pairs(pairs) == listed_pairs(fresh.pairs()));
    for (std::size_t w = 0; w < walls.size(); ++w)
        ASSERT_EQ(listed_wall(list, w), listed_wall(fresh.wall_contacts(), w)) << "wall " << w;
    // the old entries' histories, found by their pairs
    std::size_t kept = 0;
    for (std::uint32_t e = 0; e < pairs.size(); ++e) kept += pairs.record(e)[1].y == 1.0;
    EXPECT_EQ(kept, old_pairs);
    kept = 0;
    for (std::uint32_t e = 0; e < list.size(); ++e) kept += list.record(e)[1].y == 3.0;
    EXPECT_EQ(kept, old_wall);
    EXPECT_GT(list.size(), old_wall) << "some new spheres are near a wall";
    // refused: larger than the cells, after a permutation, on invalid lists
    ParticleStore big = p;
    big.append(9999, 8 * kR0, 1.0, 0, {0.05, 0.05, 0.05}, {}, {});
    EXPECT_FALSE(search.append(big, walls));
    std::vector<std::size_t> order(p.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = order.size() - 1 - k;
    p.permute(order);
    search.permute(order);
    p.append(9998, kR0, 1.0, 0, {0.05, 0.05, 0.06}, {}, {});
    EXPECT_FALSE(search.append(p, walls));
    search.invalidate();
    EXPECT_FALSE(search.append(p, walls));
}

// The spatial order (neighbor/spatial_order.hpp) on a lattice of one particle per cell, two
// tiles wide and longer along y than x: a permutation that keeps same-cell particles in their
// slot order, and whose neighbours along the shortest axis (z) are one tile layer apart,
// W x W slots, however long the other axes, where cell order puts them a whole layer apart.
TEST(SpatialOrder, ColumnsKeepNeighboursAlongTheShortAxisOneTileLayerApart) {
    const int W = kSpatialTileCells, nx = 2 * W, ny = 3 * W, nz = 5;
    std::vector<Vec3> position;
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i) position.push_back({i + 0.5, j + 0.5, k + 0.5});
    position.push_back(position[0] + Vec3{0.1, 0.1, 0.1});  // a second particle in cell (0, 0, 0)
    const std::size_t n = position.size();
    CellGrid grid;
    grid.build(position, n, 1.0);
    ASSERT_EQ(grid.dim(0), nx);
    ASSERT_EQ(grid.dim(1), ny);
    ASSERT_EQ(grid.dim(2), nz);
    const std::vector<std::size_t> order = spatial_order(grid, n);
    ASSERT_EQ(order.size(), n);
    std::vector<std::size_t> slot_of(n, n);
    for (std::size_t k = 0; k < n; ++k) {
        ASSERT_LT(order[k], n);
        ASSERT_EQ(slot_of[order[k]], n) << "slot " << order[k] << " taken twice";
        slot_of[order[k]] = k;
    }
    EXPECT_EQ(order[0], 0u);  // cell (0,0,0) comes first, its two particles in slot order
    EXPECT_EQ(order[1], n - 1);
    const auto lattice = [&](int i, int j, int k) { return static_cast<std::size_t>((k * ny + j) * nx + i); };
    // the longest axis (y, three tiles) runs fastest within a tile row, then x, then z
    const auto distance = [&](std::size_t u, std::size_t v) {
        const std::size_t a = slot_of[u], b = slot_of[v];
        return a > b ? a - b : b - a;
    };
    std::size_t farthest_z = 0, farthest_y = 0, farthest_x = 0;
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i) {
                const std::size_t here = lattice(i, j, k);
                if (k + 1 < nz) farthest_z = std::max(farthest_z, distance(here, lattice(i, j, k + 1)));
                if ((j + 1) % W != 0) farthest_y = std::max(farthest_y, distance(here, lattice(i, j + 1, k)));
                if ((i + 1) % W != 0) farthest_x = std::max(farthest_x, distance(here, lattice(i + 1, j, k)));
            }
    // +1: the extra particle in cell (0,0,0) shifts the slots after it by one
    EXPECT_LE(farthest_z, static_cast<std::size_t>(W * W) + 1);
    EXPECT_LE(farthest_y, 2u);
    EXPECT_LE(farthest_x, static_cast<std::size_t>(W) + 1);
    EXPECT_EQ(slot_of[lattice(0, 1, 0)], 2u);
}
