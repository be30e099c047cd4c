// Checkpoint files, streamed both ways (io/checkpoint.hpp): what is written reads back equal,
// across the writer's block boundary, and every kind of bad file is refused, naming the file,
// before any of its payload reaches the caller; and the field registry the particles are stored by.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <stdexcept>
#include <string>
#include <unistd.h>
#include <utility>
#include <vector>

#include "demmat/io/checkpoint.hpp"
#include "demmat/particles/particles.hpp"

using namespace demmat;
namespace fs = std::filesystem;

namespace {

struct Payload {
    double time = 0;
    std::vector<double> big;  // larger than the writer's 64 KiB block
    std::vector<std::int32_t> small;
    std::string name;
};

Payload sample() {
    Payload p;
    p.time = 1.25e-3;
    p.big.resize(50000);
    std::iota(p.big.begin(), p.big.end(), 0.5);
    p.small = {3, -1, 7};
    p.name = "keel_left";
    return p;
}

void put(BinaryWriter& w, const Payload& p) {
    w.put(p.time);
    w.put_vector(p.small);
    w.put_vector(p.big);
    w.put_string(p.name);
}

Payload get(BinaryReader& r) {
    Payload p;
    p.time = r.get<double>();
    r.get_vector(p.small);
    r.get_vector(p.big);
    p.name = r.get_string();
    return p;
}

std::string temp_path(const std::string& name) {
    const fs::path dir = fs::temp_directory_path() / "demmat_checkpoint_tests";
    fs::create_directories(dir);
    return (dir / name).string();
}

std::string error_of(const std::string& path, std::uint64_t hash) {
    try {
        io::read_checkpoint(path, hash, [](BinaryReader& r) { get(r); });
    } catch (const std::runtime_error& e) {
        return e.what();
    }
    return "";
}

}  // namespace

TEST(Checkpoint, StreamedPayloadReadsBackEqual) {
    const std::string path = temp_path("roundtrip.bin");
    const Payload written = sample();
    io::write_checkpoint(path, 42, [&](BinaryWriter& w) { put(w, written); });
    Payload read;
    io::read_checkpoint(path, 42, [&](BinaryReader& r) { read = get(r); });
    EXPECT_EQ(read.time, written.time);
    EXPECT_EQ(read.big, written.big);
    EXPECT_EQ(read.small, written.small);
    EXPECT_EQ(read.name, written.name);
    // header (40 bytes) + the payload, nothing else
    const std::uintmax_t payload = 8 + (8 + 3 * 4) + (8 + 50000 * 8) + (8 + 9);
    EXPECT_EQ(fs::file_size(path), 40 + payload);
    EXPECT_FALSE(fs::exists(path + ".tmp." + std::to_string(::getpid())));
}

TEST(Checkpoint, BadFilesAreRefusedWithTheirName) {
    const std::string path = temp_path("bad.bin");
    const Payload written = sample();
    io::write_checkpoint(path, 7, [&](BinaryWriter& w) { put(w, written); });
    const auto size = fs::file_size(path);

    EXPECT_NE(error_of(path, 8).find("another scenario"), std::string::npos);

    const std::string flipped = temp_path("flipped.bin");
    fs::copy_file(path, flipped, fs::copy_options::overwrite_existing);
    {
        std::fstream f(flipped, std::ios::in | std::ios::out | std::ios::binary);
        f.seekp(static_cast<std::streamoff>(size / 2));
        f.put('\x5a');
    }
    const std::string mismatch = error_of(flipped, 7);
    EXPECT_NE(mismatch.find("checksum mismatch"), std::string::npos) << mismatch;
    EXPECT_NE(mismatch.find(flipped), std::string::npos) << mismatch;

    const std::string cut = temp_path("cut.bin");
    fs::copy_file(path, cut, fs::copy_options::overwrite_existing);
    fs::resize_file(cut, size - 100);
    EXPECT_NE(error_of(cut, 7).find("truncated checkpoint"), std::string::npos);

    const std::string text = temp_path("text.bin");
    std::ofstream(text) << "not a checkpoint at all, but long enough to hold a header\n";
    EXPECT_NE(error_of(text, 7).find("not a demmat checkpoint"), std::string::npos);

    EXPECT_NE(error_of(temp_path("missing.bin"), 7).find("cannot open"), std::string::npos);
    const std::string dir = temp_path("a_directory");
    fs::create_directories(dir);
    EXPECT_NE(error_of(dir, 7).find("not a regular file"), std::string::npos);
}

TEST(Checkpoint, PayloadLeftUnreadIsAnError) {
    const std::string path = temp_path("extra.bin");
    io::write_checkpoint(path, 1, [](BinaryWriter& w) {
        w.put(1.0);
        w.put(2.0);
    });
    EXPECT_THROW(io::read_checkpoint(path, 1, [](BinaryReader& r) { r.get<double>(); }), std::runtime_error);
    // and reading past the end is refused, not undefined
    EXPECT_THROW(io::read_checkpoint(path, 1,
                                     [](BinaryReader& r) {
                                         std::vector<double> v;
                                         r.get_vector(v);  // the first double read as a length
                                     }),
                 std::runtime_error);
}

TEST(Checkpoint, CorruptPayloadIsNeverHandedOver) {
    // the checksum is checked before the payload is read: a bad file never reaches the callback
    const std::string path = temp_path("untouched.bin");
    io::write_checkpoint(path, 3, [](BinaryWriter& w) { w.put(5.0); });
    {
        std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
        f.seekp(40);
        f.put('\x01');
    }
    bool called = false;
    EXPECT_THROW(io::read_checkpoint(path, 3, [&](BinaryReader&) { called = true; }), std::runtime_error);
    EXPECT_FALSE(called);
}

// The field registry (ParticleStore::for_each_field) that checkpoints, sorting, removal and
// migration walk: every array once, each under its own name, all of one length; Gear's
// derivatives join it while the Gear integrator keeps them.
TEST(Checkpoint, FieldRegistryListsEveryArrayOnceByName) {
    ParticleStore p;
    p.append(7, 0.01, 1e-3, 0, {1, 2, 3}, {0, 0, -1}, {0, 1, 0});
    p.append(9, 0.02, 2e-3, 0, {4, 5, 6}, {}, {});
    const auto names_and_sizes = [&] {
        std::vector<std::pair<std::string, std::size_t>> out;
        std::as_const(p).for_each_field([&](const char* name, const auto& a) { out.emplace_back(name, a.size()); });
        return out;
    };
    auto fields = names_and_sizes();
    EXPECT_EQ(fields.size(), 17u);
    p.enable_gear_state();
    fields = names_and_sizes();
    ASSERT_EQ(fields.size(), 23u);
    std::vector<std::string> names;
    for (const auto& [name, size] : fields) {
        EXPECT_EQ(size, 2u) << name;
        names.push_back(name);
    }
    std::sort(names.begin(), names.end());
    EXPECT_EQ(std::adjacent_find(names.begin(), names.end()), names.end());
    // the order checkpoints store: identity first, Gear's derivatives last
    EXPECT_EQ(fields.front().first, "id");
    EXPECT_EQ(fields.back().first, "rot_b5");
}
