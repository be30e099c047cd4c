#pragma once
// The processes of a run: the ranks of MPI_COMM_WORLD when demmat was started under mpirun
// (and built with MPI), else this process alone. Everything the engine and the outputs need to
// agree on across ranks goes through here (sums, maxima, byte exchanges with a neighbour,
// gathers), so that the rest of the code never includes <mpi.h> and a build without MPI is the
// same code with a communicator of one.
//
// Every call is collective over all ranks unless it says otherwise: a rank that skips one hangs
// the others, so callers take the same branches on every rank (decided by values that are
// already global, such as a reduced flag).
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace demmat {

using Bytes = std::vector<char>;

class Comm {
public:
    // One process alone (what a plain `demmat run` and every unit test get).
    Comm() = default;
    // MPI_COMM_WORLD when MpiSession has started MPI, else one process.
    static Comm world();

    int rank() const { return rank_; }
    int size() const { return size_; }
    bool distributed() const { return size_ > 1; }
    bool is_root() const { return rank_ == 0; }

    double sum(double x) const;
    std::uint64_t sum(std::uint64_t x) const;
    void sum(std::vector<double>& x) const;  // element-wise, in place
    void sum(std::vector<std::uint64_t>& x) const;
    double max(double x) const;
    // Sums and minima in one collective: values[0, sums) are summed over the ranks, the rest
    // replaced by the least of them (give a maximum negated). A sum here has the bits of sum()
    // of that value alone (both reduce pairwise as MPI_SUM does; exact for two ranks, where
    // a + b is b + a); one collective in place of one a value.
    void sum_and_min(std::vector<double>& values, std::size_t sums) const;
    double min(double x) const;
    std::uint64_t max(std::uint64_t x) const;
    bool any(bool x) const;
    // The lowest rank whose flag is set, or -1.
    int first_with(bool flag) const;

    // Sends `out` to rank `to` and receives what rank `from` sends to this rank into `in`
    // (sizes travel with the data). to == from == rank(): a copy.
    void exchange(int to, const Bytes& out, int from, Bytes& in) const;
    // The same with both sizes known to both sides (the ghost refresh of every step: the
    // counts were fixed at the last rebuild): one message each way, no size before it.
    void exchange_known(int to, const void* out, std::size_t out_bytes, int from, void* in, std::size_t in_bytes) const;
    // Root's bytes to every rank.
    void broadcast(Bytes& data, int root = 0) const;
    void broadcast(std::string& text, int root = 0) const;
    // Every rank's bytes at root, in rank order, handed to at_root(rank, bytes) there one rank
    // at a time, so the root never holds more than its own and one other rank's (a checkpoint
    // of 10^8 spheres streams through it); at_root is not called elsewhere.
    void gather(const Bytes& mine, const std::function<void(int, const Bytes&)>& at_root, int root = 0) const;
    void barrier() const;

private:
    int rank_ = 0, size_ = 1;
    bool mpi_ = false;
};

// Starts MPI for this process when it was launched by mpirun (Open MPI's or any launcher that
// sets PMI/PMIx variables) and demmat was built with MPI; otherwise does nothing, so a plain
// run is the serial program with no MPI start-up at all. Finalises on destruction. One per
// process, in main().
class MpiSession {
public:
    MpiSession(int& argc, char**& argv);
    ~MpiSession();
    MpiSession(const MpiSession&) = delete;
    MpiSession& operator=(const MpiSession&) = delete;
    // Stops every rank at once (an error one rank found that the others cannot know about).
    [[noreturn]] static void abort(int code);
    static bool active();
    static bool built_with_mpi();
};

}  // namespace demmat
