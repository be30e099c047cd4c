#pragma once
// The formats of a run's frames, apart from when they are written (io/run_output.cpp decides
// that: the cadence, the stage ends, the numbering, the .pvd lists, the pieces of the ranks and
// the checkpoint of it all). A format reads the named parts of a Frame and writes one file; a
// new kind of frame file is one class implementing FrameFormat and a line in frame_formats().
#include <memory>
#include <string>
#include <vector>

#include "demmat/core/vec3.hpp"
#include "demmat/geometry/wall.hpp"
#include "demmat/particles/particles.hpp"
#include "demmat/sim/contact_arrays.hpp"

namespace demmat::io {

struct Scenario;

// The state a frame shows, this rank's part of it.
struct Frame {
    double time;                      // s
    const ParticleStore& particles;   // the owned slots [0, owned) are this rank's; ghosts are copies
    const std::vector<Wall>& walls;
    Vec3 lo, hi;                      // the box of every rank's particles (where planes are drawn)
    const ContactArrays* contacts;    // this rank's, for a format that reads_contacts(); else null
};

class FrameFormat {
public:
    virtual ~FrameFormat() = default;
    // NAME.pvd lists the frames NAME_NNNNNN.EXT (NAME_NNNNNN.INDEX distributed)
    virtual std::string name() const = 0;
    virtual std::string extension() const = 0;
    // Distributed, whether every rank writes its own piece NAME_NNNNNN_rK.EXT, indexed by the root's
    // NAME_NNNNNN.INDEX (index_extension, write_index); false: the root writes the whole frame.
    virtual bool per_rank() const { return true; }
    virtual std::string index_extension() const { return {}; }
    virtual bool reads_contacts() const { return false; }
    // whether the scenario writes this kind of frame
    virtual bool enabled(const Scenario& /*scenario*/) const { return true; }
    virtual void write(const std::string& path, const Frame& frame) const = 0;
    // pieces: the per-rank files, relative to the index's directory
    virtual void write_index(const std::string& /*path*/, const std::vector<std::string>& /*pieces*/) const {}
};

// Every kind of frame a run may write, in the order each frame writes them (particles, walls,
// contacts), the disabled ones too: a checkpoint holds a .pvd list for each, whatever the scenario.
std::vector<std::unique_ptr<FrameFormat>> frame_formats();

}  // namespace demmat::io
