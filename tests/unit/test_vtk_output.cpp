// ParaView output: the files are read back by VTK itself (tests/unit/check_vtk_output.py, through
// Debian's python3-vtk9) and every array compared with the values written here, so a file that
// merely parses is not enough to pass.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include <fmt/format.h>
#include <sys/wait.h>
#include <unistd.h>

#include "demmat/geometry/wall.hpp"
#include "demmat/io/atomic_file.hpp"
#include "demmat/geometry/mesh.hpp"
#include "demmat/io/vtk_writer.hpp"
#include "demmat/particles/particles.hpp"

#ifndef DEMMAT_SOURCE_DIR
#error "DEMMAT_SOURCE_DIR must name the source tree (tests/unit/check_vtk_output.py is run from it)"
#endif

namespace fs = std::filesystem;
using namespace demmat;
using namespace demmat::io;

namespace {

fs::path fresh_dir(const std::string& name) {
    const fs::path dir = fs::temp_directory_path() / fmt::format("demmat_io_{}_{}", name, static_cast<long>(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

std::vector<std::string> temp_leftovers(const fs::path& dir) {
    std::vector<std::string> found;
    for (const auto& e : fs::recursive_directory_iterator(dir))
        if (e.path().filename().string().find(".tmp.") != std::string::npos) found.push_back(e.path().string());
    return found;
}

std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Shortest round-trip form: Python parses it back to the identical double, so the script can
// compare exactly.
std::string js(double x) { return fmt::format("{}", x); }
std::string js(const Vec3& v) { return fmt::format("[{}, {}, {}]", v.x, v.y, v.z); }
std::string js(const std::string& s) { return fmt::format("\"{}\"", s); }  // no quotes or backslashes in our names
std::string js(long long x) { return fmt::format("{}", x); }
template <class T>
std::string js_list(const std::vector<T>& values, std::size_t n) {
    std::string out = "[";
    for (std::size_t k = 0; k < n; ++k) {
        if (k) out += ", ";
        if constexpr (std::is_integral_v<T>) out += js(static_cast<long long>(values[k]));
        else out += js(values[k]);
    }
    return out + "]";
}

std::string particles_json(const std::string& file, const ParticleStore& p, double time) {
    const std::size_t n = p.owned;
    return fmt::format(
        "{{\"file\": {}, \"time\": {}, \"id\": {}, \"radius\": {}, \"position\": {}, \"velocity\": {}, "
        "\"angular_velocity\": {}, \"material\": {}, \"force_sum\": {}, \"contacts\": {}, \"force\": {}}}",
        js(file), js(time), js_list(p.id, n), js_list(p.radius, n), js_list(p.position, n), js_list(p.velocity, n),
        js_list(p.angular_velocity, n), js_list(p.material, n), js_list(p.force_sum, n), js_list(p.contact_count, n),
        js_list(p.force, n));
}

// One entry per cell of the walls file: a plane or polygon is one cell, a mesh one per face,
// each carrying its wall's index, force and torque (a mesh is one wall).
std::string walls_json(const std::string& file, const std::vector<Wall>& walls, const Vec3& lo, const Vec3& hi,
                       double time) {
    std::string list = "[";
    const auto cell = [&](std::size_t k, const std::string& kind, const std::vector<Vec3>& vertices) {
        const Wall& w = walls[k];
        if (list.size() > 1) list += ", ";
        list += fmt::format(
            "{{\"index\": {}, \"kind\": {}, \"point\": {}, \"normal\": {}, \"vertices\": {}, \"force\": {}, "
            "\"torque\": {}}}",
            k, js(kind), js(w.reference_point()), js(w.unit_normal()), js_list(vertices, vertices.size()), js(w.force),
            js(w.torque));
    };
    for (std::size_t k = 0; k < walls.size(); ++k) {
        const Wall& w = walls[k];
        if (const Mesh* m = w.mesh()) {
            for (std::size_t f = 0; f < m->face_count(); ++f) {
                std::vector<Vec3> vertices;
                for (std::size_t j = 0; j < m->face_size(f); ++j) vertices.push_back(m->face_vertex(f, j) + w.displacement());
                cell(k, "polygon", vertices);
            }
            continue;
        }
        std::vector<Vec3> vertices;
        for (std::size_t j = 0; j < w.vertex_count(); ++j) vertices.push_back(w.vertex(j));
        cell(k, w.shape() == WallShape::plane ? "plane" : "polygon", vertices);
    }
    list += "]";
    return fmt::format("{{\"file\": {}, \"time\": {}, \"lo\": {}, \"hi\": {}, \"walls\": {}}}", js(file), js(time),
                       js(lo), js(hi), list);
}

std::string contacts_json(const std::string& file, const std::vector<ContactRecord>& contacts, double time) {
    std::vector<Vec3> a, b, fn, ft;
    std::vector<std::int64_t> ia, ib;
    for (const auto& c : contacts) {
        a.push_back(c.a); b.push_back(c.b); fn.push_back(c.normal_force); ft.push_back(c.tangential_force);
        ia.push_back(c.id_a); ib.push_back(c.id_b);
    }
    const std::size_t n = contacts.size();
    return fmt::format(
        "{{\"file\": {}, \"time\": {}, \"a\": {}, \"b\": {}, \"normal_force\": {}, \"tangential_force\": {}, "
        "\"id_a\": {}, \"id_b\": {}}}",
        js(file), js(time), js_list(a, n), js_list(b, n), js_list(fn, n), js_list(ft, n), js_list(ia, n), js_list(ib, n));
}

// Three owned particles with distinct values in every field, and a fourth slot beyond `owned`
// that must not be written.
ParticleStore sample_particles() {
    ParticleStore p;
    p.append(7, 0.5, 1.0, 0, {0.0, 0.0, 0.5}, {1.0, 2.0, 3.0}, {0.1, 0.2, 0.3});
    p.append(3, 0.25, 0.3, 2, {1.5, -0.25, 0.75}, {-1.0, 0.0, 0.5}, {0.0, 0.0, -4.0});
    p.append(1'000'000'000'007, 0.125, 0.01, 1, {0.1, 1.0 / 3.0, 2e-9}, {1e-300, -7.25, 0.0}, {5.0, -6.0, 7.0});
    p.append(42, 9.0, 9.0, 9, {9.0, 9.0, 9.0}, {9.0, 9.0, 9.0}, {9.0, 9.0, 9.0});
    for (std::size_t k = 0; k < p.size(); ++k) {
        const double s = static_cast<double>(k + 1);
        p.force[k] = {0.5 * s, -1.0 / (3.0 * s), 10.0 * s};
        p.force_sum[k] = 12.5 * s + 1.0 / 7.0;
        p.contact_count[k] = static_cast<int>(2 * k + 1);
    }
    p.owned = 3;
    return p;
}

std::vector<Wall> sample_walls() {
    std::vector<Wall> walls;
    walls.emplace_back(WallDef::plane_through({0.0, 0.0, 0.0}, {0.0, 0.0, 1.0}));
    walls.emplace_back(WallDef::plane_through({2.0, 0.0, 0.0}, {-1.0, -1.0, 0.5}));  // tilted, normal not unit
    WallDef lid = WallDef::rectangle({1.0, 1.0, 2.0}, {0.5, 0.0, 0.0}, {0.0, 0.25, 0.1});
    lid.motion.velocity = {0.0, 0.0, -0.1};
    lid.motion.start = 0.0;
    walls.emplace_back(lid);
    walls.back().move_to(0.5);  // the file must show where the lid is now, not where it started
    walls.emplace_back(WallDef::polygon({{0.0, 0.0, 3.0}, {1.0, 0.0, 3.0}, {0.0, 1.0, 3.0}}));
    // a mesh of a triangle and a quad sharing an edge, moved: one wall, drawn as two cells
    walls.emplace_back(WallDef::from_mesh(Mesh::from_polygons(
        {{{0.0, 0.0, 1.0}, {1.0, 0.0, 1.0}, {0.0, 1.0, 1.0}}, {{1.0, 0.0, 1.0}, {1.0, 1.0, 1.2}, {0.0, 1.0, 1.0}}})));
    walls.back().translate({0.25, -0.5, 0.125});
    for (std::size_t k = 0; k < walls.size(); ++k) {
        const double s = static_cast<double>(k + 1);
        walls[k].force = {s, -2.0 * s, 0.1 * s};
        walls[k].torque = {-s / 3.0, 0.0, 4.0 * s};
    }
    return walls;
}

TEST(AtomicFile, DestructorWithoutCommitLeavesNoFile) {
    const fs::path dir = fresh_dir("abandon");
    const std::string path = (dir / "out.txt").string();
    std::string temp;
    {
        AtomicFile f(path);
        temp = f.temp_path();
        f.print("partial");
        EXPECT_TRUE(fs::exists(temp));
        EXPECT_FALSE(fs::exists(path));
    }
    EXPECT_FALSE(fs::exists(path));
    EXPECT_FALSE(fs::exists(temp));
    EXPECT_TRUE(fs::is_empty(dir));
    fs::remove_all(dir);
}

TEST(AtomicFile, CommitReplacesTheFileWhole) {
    const fs::path dir = fresh_dir("replace");
    const std::string path = (dir / "out.txt").string();
    write_text_atomically(path, "old contents");
    {
        AtomicFile f(path);
        f.print("new ");
        const char more[] = {'b', 'y', 't', 'e', 's'};
        f.write(more, sizeof more);
        EXPECT_EQ(slurp(path), "old contents");  // readers still see the previous version
        f.commit();
        EXPECT_THROW(f.print("late"), std::logic_error);
    }
    EXPECT_EQ(slurp(path), "new bytes");
    EXPECT_TRUE(temp_leftovers(dir).empty());
    fs::remove_all(dir);
}

TEST(AtomicFile, FailuresNameThePathAndLeaveNoTemporary) {
    const fs::path dir = fresh_dir("fail");
    const std::string missing = (dir / "no_such_dir" / "out.vtu").string();
    try {
        AtomicFile f(missing);
        FAIL() << "opening in a missing directory did not throw";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
    }
    // rename() cannot replace a non-empty directory: the commit must fail and clean up.
    const fs::path occupied = dir / "occupied";
    fs::create_directories(occupied / "inside");
    AtomicFile f(occupied.string());
    f.print("data");
    try {
        f.commit();
        FAIL() << "committing onto a directory did not throw";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find(occupied.string()), std::string::npos) << e.what();
    }
    EXPECT_TRUE(temp_leftovers(dir).empty());
    EXPECT_TRUE(fs::is_directory(occupied / "inside"));
    fs::remove_all(dir);
}

TEST(VtkOutput, RejectsWhatCannotBeDrawnOrListed) {
    const fs::path dir = fresh_dir("reject");
    const double inf = std::numeric_limits<double>::infinity();
    EXPECT_THROW(write_walls_vtp((dir / "w.vtp").string(), sample_walls(), {0, 0, 0}, {inf, 1, 1}, 0.0),
                 std::invalid_argument);
    PvdCollection pvd((dir / "s.pvd").string());
    pvd.add(0.0, "a.vtu");
    EXPECT_THROW(pvd.add(std::numeric_limits<double>::quiet_NaN(), "b.vtu"), std::invalid_argument);
    EXPECT_EQ(pvd.size(), 1u);
    EXPECT_EQ(slurp(pvd.path()).find("b.vtu"), std::string::npos);
    EXPECT_FALSE(fs::exists(dir / "w.vtp"));
    EXPECT_TRUE(temp_leftovers(dir).empty());
    fs::remove_all(dir);
}

TEST(VtkOutput, FilesReadBackThroughVtkWithEveryValue) {
    const fs::path dir = fresh_dir("roundtrip");
    const double time = 0.5;

    const ParticleStore p = sample_particles();
    write_particles_vtu((dir / "particles.vtu").string(), p, time);

    const std::vector<Wall> walls = sample_walls();
    const Vec3 lo{-1.0, -1.0, 0.0}, hi{3.0, 2.0, 4.0};
    write_walls_vtp((dir / "walls.vtp").string(), walls, lo, hi, time);

    std::vector<ContactRecord> contacts;
    contacts.push_back({p.position[0], p.position[1], {0.25, -0.5, 1.0}, {1e-3, 2e-3, -3e-3}, p.id[0], p.id[1]});
    contacts.push_back({p.position[1], {1.5, -0.25, 0.0}, {0.0, 0.0, 3.0}, {0.5, 0.0, 0.0}, p.id[1], -1 - 0});
    write_contacts_vtp((dir / "contacts.vtp").string(), contacts, time);

    // Empty snapshots (the start of a run, a domain with no walls) must still open.
    write_particles_vtu((dir / "empty_particles.vtu").string(), ParticleStore{}, 0.0);
    write_walls_vtp((dir / "empty_walls.vtp").string(), {}, lo, hi, 0.0);
    write_contacts_vtp((dir / "empty_contacts.vtp").string(), {}, 0.0);

    // A series whose files lie in a subdirectory, one name needing XML escaping.
    fs::create_directories(dir / "frames");
    PvdCollection series((dir / "particles.pvd").string());
    EXPECT_EQ(series.size(), 0u);
    EXPECT_FALSE(fs::exists(series.path()));  // nothing written before the first frame (a refused run writes nothing)
    const std::vector<std::pair<double, std::string>> frames = {
        {0.0, "frames/particles_0000.vtu"}, {0.1, "frames/particles_0001.vtu"}, {0.25, "frames/particles&co_0002.vtu"}};
    std::string frames_json = "[";
    for (const auto& [t, file] : frames) {
        write_particles_vtu((dir / file).string(), p, t);
        series.add(t, file);
        if (frames_json.size() > 1) frames_json += ", ";
        frames_json += fmt::format("[{}, {}]", js(t), js(file));
    }
    frames_json += "]";
    EXPECT_EQ(series.size(), frames.size());
    PvdCollection empty_series((dir / "empty.pvd").string());
    empty_series.rewrite();  // an empty collection must still be a valid file

    const std::string expected = fmt::format(
        "{{\n\"particles\": {},\n\"walls\": {},\n\"contacts\": {},\n"
        "\"empty\": {{\"particles\": \"empty_particles.vtu\", \"walls\": \"empty_walls.vtp\", "
        "\"contacts\": \"empty_contacts.vtp\"}},\n"
        "\"series\": [{{\"file\": \"particles.pvd\", \"entries\": {}, \"points\": {}}}, "
        "{{\"file\": \"empty.pvd\", \"entries\": [], \"points\": 0}}]\n}}\n",
        particles_json("particles.vtu", p, time), walls_json("walls.vtp", walls, lo, hi, time),
        contacts_json("contacts.vtp", contacts, time), frames_json, p.owned);
    write_text_atomically((dir / "expected.json").string(), expected);

    for (const char* f : {"particles.vtu", "walls.vtp", "contacts.vtp", "empty_particles.vtu", "empty_walls.vtp",
                          "empty_contacts.vtp", "particles.pvd", "empty.pvd", "expected.json"})
        EXPECT_TRUE(fs::is_regular_file(dir / f)) << f;
    for (const auto& [t, file] : frames) EXPECT_TRUE(fs::is_regular_file(dir / file)) << file;
    EXPECT_TRUE(temp_leftovers(dir).empty());

    // Fail, not skip, without VTK: a skipped check would let broken output through unnoticed.
    const int probe = std::system("/usr/bin/python3 -c 'import vtk' >/dev/null 2>&1");
    ASSERT_TRUE(probe != -1 && WIFEXITED(probe) && WEXITSTATUS(probe) == 0)
        << "/usr/bin/python3 cannot import vtk: install Debian's python3-vtk9 (apt-get install python3-vtk9); "
           "the VTK output cannot be verified without it";

    const std::string script = std::string(DEMMAT_SOURCE_DIR) + "/tests/unit/check_vtk_output.py";
    const std::string command = fmt::format("/usr/bin/python3 '{}' '{}'", script, dir.string());
    const int status = std::system(command.c_str());
    ASSERT_TRUE(status != -1 && WIFEXITED(status)) << command << " did not run to completion";
    EXPECT_EQ(WEXITSTATUS(status), 0) << command << " reported mismatches (see its output above); files kept in "
                                      << dir;
    // DEMMAT_KEEP_VTK_TEST_OUTPUT=1 keeps the files for a look in ParaView.
    if (!HasFailure() && std::getenv("DEMMAT_KEEP_VTK_TEST_OUTPUT") == nullptr) fs::remove_all(dir);
}

}  // namespace
