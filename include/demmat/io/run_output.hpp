#pragma once
// The files a run writes into its output directory:
//   particles.pvd + particles_NNNNNN.vtu   particles at each frame (ParaView opens the .pvd)
//   walls.pvd + walls_NNNNNN.vtp           walls at their current position
//   contacts.pvd + contacts_NNNNNN.vtp     the contact network (when output.contacts = true)
//   series.csv                             time series: energies, contacts, each wall's and
//                                          wall group's force and torque, tracked particles
// Distributed: particles_NNNNNN.pvtu over one particles_NNNNNN_rK.vtu piece a rank.
// Frames are written every output interval of simulated time (the stage's, else the run's; 0
// writes the first and the last), series rows every series interval (0: every 100 steps).
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "demmat/core/binary_io.hpp"
#include "demmat/io/scenario.hpp"
#include "demmat/io/vtk_writer.hpp"
#include "demmat/sim/world.hpp"

namespace demmat::io {

class FrameFormat;  // io/frame_format.hpp (private): what each kind of frame file holds
struct Frame;
class SeriesFormat;  // io/series_format.hpp (private): how the series' rows are written

// When the outputs are written (the cadence, stage ends, the frames' numbering and .pvd lists,
// the ranks' pieces, the checkpoint of it all) and what the series' columns hold; how each file
// is written is its format's (FrameFormat, SeriesFormat).
class RunOutput {
public:
    // resume: continue the files of a run restored from a checkpoint (restore() and
    // continue_files() follow); else series.csv is created with its header. Either way nothing
    // else is written until the first frame.
    RunOutput(std::string directory, const Scenario& scenario, const World& world, bool resume = false);
    ~RunOutput();
    RunOutput(const RunOutput&) = delete;
    RunOutput& operator=(const RunOutput&) = delete;

    void stage_begin(World& world, const std::string& stage, std::optional<double> frame_interval);
    void after_step(World& world);
    // After a stage's last step (not when it was stopped): a frame, if the stage asks for one
    // (its frame_at_end, else output.frame_at_stage_end) and none was written at this time.
    void stage_end(World& world, std::optional<bool> frame_at_end);
    // Writes the last frame and series row (if not just written) and closes the series.
    void finish(World& world);

    // Output counters and the series length, for checkpoints. restore() only reads them;
    // continue_files(), once the whole checkpoint has been accepted, truncates series.csv to
    // the saved length (a continued run has no duplicated or missing rows) and rewrites the
    // .pvd lists. Until then nothing in the directory has changed.
    void save_state(BinaryWriter& out) const;
    void restore(BinaryReader& in);
    void continue_files();  // and removes the frames written after the checkpoint

    std::size_t frames() const { return frames_; }
    std::size_t series_rows() const { return rows_; }

private:
    // one kind of frame file, its .pvd list, and whether this scenario writes it
    struct FrameKind {
        std::unique_ptr<FrameFormat> format;
        PvdCollection pvd;
        bool enabled;
    };
    void write_frame(FrameKind& kind, const Frame& frame);
    void write_frame(World& world);
    void write_series_row(World& world);

    std::string dir_;
    const Scenario& scenario_;
    // A distributed run: every rank computes each row and frame (the sums are collective) and
    // writes its own piece of each frame; the root writes everything else.
    Comm comm_;
    std::vector<FrameKind> frame_kinds_;  // in the order a frame writes them
    std::unique_ptr<SeriesFormat> series_;
    // series columns: walls grouped by their base name (an STL mesh's facets sum into one)
    std::vector<std::string> wall_bases_;
    std::vector<std::size_t> wall_base_of_;  // per wall index
    std::vector<bool> wall_turns_;           // per base: it has an axis, so a NAME_taxis column
    std::vector<std::pair<std::string, std::vector<std::size_t>>> groups_;  // group -> base indices
    std::vector<ParticleId> tracked_;
    std::vector<std::ptrdiff_t> tracked_slot_;  // where they were last seen (slots move when particles leave)
    std::string stage_;
    double frame_interval_ = 0, next_frame_ = 0, next_row_ = 0;
    double last_frame_time_ = -1, last_row_time_ = -1;
    std::size_t frames_ = 0, rows_ = 0;
    bool resumed_ = false;  // the next stage_begin continues a stage, it does not start one
    std::uint64_t steps_since_row_ = 0;

    void remove_frames_from(std::size_t first) const;
    void count_crossings(const World& world);
    std::vector<double> crossed_;  // per counter: net count and mass of this rank's crossings
};

}  // namespace demmat::io
