#include "demmat/parallel/comm.hpp"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#ifdef DEMMAT_HAVE_MPI
#include <mpi.h>
#endif

namespace demmat {

#ifdef DEMMAT_HAVE_MPI

namespace {

bool mpi_running() {
    int started = 0, finished = 0;
    MPI_Initialized(&started);
    MPI_Finalized(&finished);
    return started && !finished;
}

// Launched by a process manager: Open MPI's mpirun sets OMPI_COMM_WORLD_SIZE, PMIx launchers
// PMIX_RANK, MPICH's and Slurm's PMI_RANK / PMI_SIZE.
bool launched_by_mpirun() {
    for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"})
        if (std::getenv(v)) return true;
    return false;
}

}  // namespace

Comm Comm::world() {
    Comm c;
    if (!mpi_running()) return c;
    MPI_Comm_rank(MPI_COMM_WORLD, &c.rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &c.size_);
    c.mpi_ = c.size_ > 1;
    return c;
}

double Comm::sum(double x) const {
    if (mpi_) MPI_Allreduce(MPI_IN_PLACE, &x, 1, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
    return x;
}
std::uint64_t Comm::sum(std::uint64_t x) const {
    if (mpi_) MPI_Allreduce(MPI_IN_PLACE, &x, 1, MPI_UINT64_T, MPI_SUM, MPI_COMM_WORLD);
    return x;
}
void Comm::sum(std::vector<double>& x) const {
    if (mpi_ && !x.empty())
        MPI_Allreduce(MPI_IN_PLACE, x.data(), static_cast<int>(x.size()), MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
}
void Comm::sum(std::vector<std::uint64_t>& x) const {
    if (mpi_ && !x.empty())
        MPI_Allreduce(MPI_IN_PLACE, x.data(), static_cast<int>(x.size()), MPI_UINT64_T, MPI_SUM, MPI_COMM_WORLD);
}
namespace {

// The reduction of Comm::sum_and_min over records of one derived type: a record is the split
// (how many sums, as a double), the sums, then the minima. A record is one element of its type,
// so MPI never cuts one apart, and the split travels with the data (no state beside the op).
void sum_then_min(void* in, void* inout, int* len, MPI_Datatype* type) {
    int bytes = 0;
    MPI_Type_size(*type, &bytes);
    const auto n = static_cast<std::size_t>(bytes) / sizeof(double);
    const auto* a = static_cast<const double*>(in);
    auto* b = static_cast<double*>(inout);
    for (int r = 0; r < *len; ++r, a += n, b += n) {
        const auto sums = static_cast<std::size_t>(a[0]);
        for (std::size_t k = 1; k <= sums; ++k) b[k] = a[k] + b[k];
        for (std::size_t k = sums + 1; k < n; ++k) b[k] = std::min(a[k], b[k]);
    }
}

}  // namespace

void Comm::sum_and_min(std::vector<double>& values, std::size_t sums) const {
    if (!mpi_ || values.empty()) return;
    std::vector<double> record(values.size() + 1);
    record[0] = static_cast<double>(sums);
    std::copy(values.begin(), values.end(), record.begin() + 1);
    MPI_Datatype type;
    MPI_Type_contiguous(static_cast<int>(record.size()), MPI_DOUBLE, &type);
    MPI_Type_commit(&type);
    MPI_Op op;
    MPI_Op_create(&sum_then_min, 1, &op);
    MPI_Allreduce(MPI_IN_PLACE, record.data(), 1, type, op, MPI_COMM_WORLD);
    MPI_Op_free(&op);
    MPI_Type_free(&type);
    std::copy(record.begin() + 1, record.end(), values.begin());
}

double Comm::max(double x) const {
    if (mpi_) MPI_Allreduce(MPI_IN_PLACE, &x, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
    return x;
}
double Comm::min(double x) const {
    if (mpi_) MPI_Allreduce(MPI_IN_PLACE, &x, 1, MPI_DOUBLE, MPI_MIN, MPI_COMM_WORLD);
    return x;
}
std::uint64_t Comm::max(std::uint64_t x) const {
    if (mpi_) MPI_Allreduce(MPI_IN_PLACE, &x, 1, MPI_UINT64_T, MPI_MAX, MPI_COMM_WORLD);
    return x;
}
bool Comm::any(bool x) const {
    int v = x ? 1 : 0;
    if (mpi_) MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_INT, MPI_LOR, MPI_COMM_WORLD);
    return v != 0;
}
int Comm::first_with(bool flag) const {
    int r = flag ? rank_ : size_;
    if (mpi_) MPI_Allreduce(MPI_IN_PLACE, &r, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
    return r < size_ ? r : -1;
}

void Comm::exchange(int to, const Bytes& out, int from, Bytes& in) const {
    if (!mpi_ || (to == rank_ && from == rank_)) {
        in = out;
        return;
    }
    // no rank there (an open end of the decomposition): nothing sent or received
    if (to < 0) to = MPI_PROC_NULL;
    if (from < 0) from = MPI_PROC_NULL;
    std::uint64_t n_out = out.size(), n_in = 0;
    MPI_Sendrecv(&n_out, 1, MPI_UINT64_T, to, 1, &n_in, 1, MPI_UINT64_T, from, 1, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    in.resize(n_in);
    // the data in chunks below 2^31 bytes (MPI counts are int), each direction posted on its
    // own: what this rank sends and what it receives are sized independently
    constexpr std::uint64_t chunk = 1u << 30;
    std::vector<MPI_Request> requests;
    for (std::uint64_t off = 0; off < n_in; off += chunk)
        MPI_Irecv(in.data() + off, static_cast<int>(std::min(chunk, n_in - off)), MPI_BYTE, from, 2, MPI_COMM_WORLD,
                  &requests.emplace_back());
    for (std::uint64_t off = 0; off < n_out; off += chunk)
        MPI_Isend(out.data() + off, static_cast<int>(std::min(chunk, n_out - off)), MPI_BYTE, to, 2, MPI_COMM_WORLD,
                  &requests.emplace_back());
    MPI_Waitall(static_cast<int>(requests.size()), requests.data(), MPI_STATUSES_IGNORE);
}

void Comm::exchange_known(int to, const void* out, std::size_t out_bytes, int from, void* in,
                          std::size_t in_bytes) const {
    if (!mpi_ || (to == rank_ && from == rank_)) {
        if (in_bytes) std::memcpy(in, out, in_bytes);
        return;
    }
    constexpr std::size_t chunk = std::size_t{1} << 30;
    if (out_bytes <= chunk && in_bytes <= chunk) {
        MPI_Sendrecv(out, static_cast<int>(out_bytes), MPI_BYTE, to < 0 ? MPI_PROC_NULL : to, 5, in,
                     static_cast<int>(in_bytes), MPI_BYTE, from < 0 ? MPI_PROC_NULL : from, 5, MPI_COMM_WORLD,
                     MPI_STATUS_IGNORE);
        return;
    }
    Bytes o(static_cast<const char*>(out), static_cast<const char*>(out) + out_bytes), i;
    exchange(to, o, from, i);
    std::memcpy(in, i.data(), std::min(in_bytes, i.size()));
}

void Comm::broadcast(Bytes& data, int root) const {
    if (!mpi_) return;
    std::uint64_t n = data.size();
    MPI_Bcast(&n, 1, MPI_UINT64_T, root, MPI_COMM_WORLD);
    data.resize(n);
    constexpr std::uint64_t chunk = 1u << 30;
    for (std::uint64_t off = 0; off < n; off += chunk)
        MPI_Bcast(data.data() + off, static_cast<int>(std::min(chunk, n - off)), MPI_BYTE, root, MPI_COMM_WORLD);
}

void Comm::broadcast(std::string& text, int root) const {
    if (!mpi_) return;
    Bytes b(text.begin(), text.end());
    broadcast(b, root);
    text.assign(b.begin(), b.end());
}

void Comm::gather(const Bytes& mine, const std::function<void(int, const Bytes&)>& at_root, int root) const {
    if (!mpi_) {
        at_root(0, mine);
        return;
    }
    // point to point, one rank at a time: no counts array or displacement limited to int
    constexpr std::uint64_t chunk = 1u << 30;
    if (rank_ == root) {
        Bytes b;
        for (int r = 0; r < size_; ++r) {
            if (r == root) {
                at_root(r, mine);
                continue;
            }
            std::uint64_t n = 0;
            MPI_Recv(&n, 1, MPI_UINT64_T, r, 3, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
            b.resize(n);
            for (std::uint64_t off = 0; off < n; off += chunk)
                MPI_Recv(b.data() + off, static_cast<int>(std::min(chunk, n - off)), MPI_BYTE, r, 4, MPI_COMM_WORLD,
                         MPI_STATUS_IGNORE);
            at_root(r, b);
        }
    } else {
        std::uint64_t n = mine.size();
        MPI_Send(&n, 1, MPI_UINT64_T, root, 3, MPI_COMM_WORLD);
        for (std::uint64_t off = 0; off < n; off += chunk)
            MPI_Send(mine.data() + off, static_cast<int>(std::min(chunk, n - off)), MPI_BYTE, root, 4, MPI_COMM_WORLD);
    }
}

void Comm::barrier() const {
    if (mpi_) MPI_Barrier(MPI_COMM_WORLD);
}

MpiSession::MpiSession(int& argc, char**& argv) {
    if (!launched_by_mpirun()) return;
    int provided = 0;
    // threads (OpenMP) run inside a rank, but only the main thread calls MPI
    MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
}

MpiSession::~MpiSession() {
    if (mpi_running()) MPI_Finalize();
}

void MpiSession::abort(int code) {
    if (mpi_running()) MPI_Abort(MPI_COMM_WORLD, code);
    std::_Exit(code);
}

bool MpiSession::active() { return mpi_running(); }
bool MpiSession::built_with_mpi() { return true; }

#else  // a build without MPI: one process

Comm Comm::world() { return Comm{}; }
double Comm::sum(double x) const { return x; }
std::uint64_t Comm::sum(std::uint64_t x) const { return x; }
void Comm::sum(std::vector<double>&) const {}
void Comm::sum(std::vector<std::uint64_t>&) const {}
double Comm::max(double x) const { return x; }
double Comm::min(double x) const { return x; }
void Comm::sum_and_min(std::vector<double>&, std::size_t) const {}
std::uint64_t Comm::max(std::uint64_t x) const { return x; }
bool Comm::any(bool x) const { return x; }
int Comm::first_with(bool flag) const { return flag ? 0 : -1; }
void Comm::exchange(int to, const Bytes& out, int from, Bytes& in) const {
    if (to == 0 && from == 0) in = out;
    else in.clear();
}
void Comm::exchange_known(int to, const void* out, std::size_t out_bytes, int from, void* in, std::size_t in_bytes) const {
    if (to == 0 && from == 0 && in_bytes) std::memcpy(in, out, std::min(in_bytes, out_bytes));
}
void Comm::broadcast(Bytes&, int) const {}
void Comm::broadcast(std::string&, int) const {}
void Comm::gather(const Bytes& mine, const std::function<void(int, const Bytes&)>& at_root, int) const {
    at_root(0, mine);
}
void Comm::barrier() const {}
MpiSession::MpiSession(int&, char**&) {}
MpiSession::~MpiSession() = default;
void MpiSession::abort(int code) { std::_Exit(code); }
bool MpiSession::active() { return false; }
bool MpiSession::built_with_mpi() { return false; }

#endif

}  // namespace demmat
