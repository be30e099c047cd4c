// The VTK frames of a run (io/vtk_writer.hpp writes the files): the particles (.vtu, a piece a
// rank), the walls (.vtp, the root's alone: every rank holds every wall) and the contact network
// (.vtp, a piece a rank, when output.contacts is on).
#include "demmat/io/frame_format.hpp"
#include "demmat/io/scenario.hpp"
#include "demmat/io/vtk_writer.hpp"

namespace demmat::io {
namespace {

class ParticlesVtu final : public FrameFormat {
public:
    std::string name() const override { return "particles"; }
    std::string extension() const override { return "vtu"; }
    std::string index_extension() const override { return "pvtu"; }
    void write(const std::string& path, const Frame& f) const override { write_particles_vtu(path, f.particles, f.time); }
    void write_index(const std::string& path, const std::vector<std::string>& pieces) const override {
        write_particles_pvtu(path, pieces);
    }
};

// planes drawn across the particles' box
class WallsVtp final : public FrameFormat {
public:
    std::string name() const override { return "walls"; }
    std::string extension() const override { return "vtp"; }
    bool per_rank() const override { return false; }
    void write(const std::string& path, const Frame& f) const override {
        write_walls_vtp(path, f.walls, f.lo, f.hi, f.time);
    }
};

// distributed, each pair is listed on one rank only (its lower id's owner), so the pieces
// together are the network once
class ContactsVtp final : public FrameFormat {
public:
    std::string name() const override { return "contacts"; }
    std::string extension() const override { return "vtp"; }
    std::string index_extension() const override { return "pvtp"; }
    bool reads_contacts() const override { return true; }
    bool enabled(const Scenario& s) const override { return s.output.contacts; }
    void write(const std::string& path, const Frame& f) const override {
        write_contacts_vtp(path, *f.contacts, f.particles, f.time);
    }
    void write_index(const std::string& path, const std::vector<std::string>& pieces) const override {
        write_contacts_pvtp(path, pieces);
    }
};

}  // namespace

std::vector<std::unique_ptr<FrameFormat>> frame_formats() {
    std::vector<std::unique_ptr<FrameFormat>> formats;
    formats.push_back(std::make_unique<ParticlesVtu>());
    formats.push_back(std::make_unique<WallsVtp>());
    formats.push_back(std::make_unique<ContactsVtp>());
    return formats;
}

}  // namespace demmat::io
