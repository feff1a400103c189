#include "mpi/distributed.hpp"

#include <sys/statvfs.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>

namespace routepref::mpi {

int world_rank() {
    int r = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &r);
    return r;
}

int world_size() {
    int s = 1;
    MPI_Comm_size(MPI_COMM_WORLD, &s);
    return s;
}

CommTeam::CommTeam(MPI_Comm comm) : m_comm(comm) {
    MPI_Comm_rank(comm, &m_rank);
    MPI_Comm_size(comm, &m_size);
    MPI_Comm_dup(comm, &m_turns);
    // shared memory where the node's communicator is the whole team on every process (ranks
    // kept in order), unless a process is told otherwise: all decide alike
    MPI_Comm node = MPI_COMM_NULL;
    MPI_Comm_split_type(comm, MPI_COMM_TYPE_SHARED, m_rank, MPI_INFO_NULL, &node);
    int node_size = 0;
    MPI_Comm_size(node, &node_size);
    const char* how = std::getenv("ROUTEPREF_MPI_EXCHANGE");
    int shared = node_size == m_size && m_size > 1 && !(how && std::string(how) == "messages");
    MPI_Allreduce(MPI_IN_PLACE, &shared, 1, MPI_INT, MPI_MIN, comm);
    if (shared)
        m_node = node;
    else
        MPI_Comm_free(&node);
}

// Every factorisation settles its posts: none is left here but after an error, and then waiting
// for them could wait for a process that has ended.
CommTeam::~CommTeam() {
    if (m_staging != MPI_WIN_NULL) {
        MPI_Win_unlock_all(m_staging);
        MPI_Win_free(&m_staging);
    }
    if (m_node != MPI_COMM_NULL) MPI_Comm_free(&m_node);
    MPI_Comm_free(&m_turns);
}

namespace {
constexpr std::size_t kPiece = 4000;  // bytes, with the header below Open MPI vader's 4096
}  // namespace

void CommTeam::post(std::span<const std::byte> bytes) const {
    for (std::size_t at = 0; at < bytes.size(); at += kPiece)
        for (int r = 0; r < m_size; ++r) {
            if (r == m_rank) continue;
            m_posted.emplace_back();
            MPI_Isend(bytes.data() + at, static_cast<int>(std::min(kPiece, bytes.size() - at)),
                      MPI_BYTE, r, 0, m_turns, &m_posted.back());
        }
}

void CommTeam::take(int from, std::span<std::byte> bytes) const {
    for (std::size_t at = 0; at < bytes.size(); at += kPiece) {
        const int want = static_cast<int>(std::min(kPiece, bytes.size() - at));
        MPI_Status status;
        MPI_Recv(bytes.data() + at, want, MPI_BYTE, from, 0, m_turns, &status);
        int got = 0;
        MPI_Get_count(&status, MPI_BYTE, &got);
        if (got != want) throw std::runtime_error("take: a process sent a piece of another size");
    }
    m_bytes += bytes.size();
}

bool CommTeam::posted(int from) const {
    int flag = 0;
    MPI_Iprobe(from, 0, m_turns, &flag, MPI_STATUS_IGNORE);
    return flag != 0;
}

void CommTeam::settle() const {
    MPI_Waitall(static_cast<int>(m_posted.size()), m_posted.data(), MPI_STATUSES_IGNORE);
    m_posted.clear();
}

void CommTeam::exchange(std::span<const std::vector<std::vector<Span>>> from) const {
    if (from.size() != static_cast<std::size_t>(m_size) ||
        std::any_of(from.begin(), from.end(),
                    [&](const auto& f) { return f.size() != from.size(); }))
        throw std::invalid_argument("exchange: one list of places per pair of processes");
    if (in_shared_memory())
        exchange_in_shared_memory(from);
    else
        exchange_by_messages(from);
}

bool CommTeam::reserve(std::size_t bytes) const {
    if (bytes <= m_capacity) return true;
    if (m_staging != MPI_WIN_NULL) {
        MPI_Win_unlock_all(m_staging);
        MPI_Win_free(&m_staging);
    }
    // room to grow: the exchanges of one evaluation differ in size
    constexpr std::size_t kMiB = std::size_t{1} << 20;
    m_capacity = (std::max(bytes, m_capacity + m_capacity / 2) + kMiB - 1) / kMiB * kMiB;
    // Open MPI keeps a window's memory in a file of its backing directory, and where that is
    // too small it warns and the job hangs: every segment must fit there twice over, or every
    // process sends messages from now on
    const char* dir = std::getenv("OMPI_MCA_osc_sm_backing_directory");
    struct statvfs fs {};
    int room = statvfs(dir && *dir ? dir : "/dev/shm", &fs) == 0 &&
               static_cast<double>(fs.f_bavail) * static_cast<double>(fs.f_frsize) >=
                   2.0 * static_cast<double>(m_capacity) * m_size;
    MPI_Allreduce(MPI_IN_PLACE, &room, 1, MPI_INT, MPI_MIN, m_node);
    if (!room) {
        m_capacity = 0;
        MPI_Comm_free(&m_node);
        return false;
    }
    std::byte* mine = nullptr;
    MPI_Win_allocate_shared(static_cast<MPI_Aint>(m_capacity), 1, MPI_INFO_NULL, m_node, &mine,
                            &m_staging);
    m_segment.assign(static_cast<std::size_t>(m_size), nullptr);
    for (int r = 0; r < m_size; ++r) {
        MPI_Aint size = 0;
        int unit = 0;
        void* base = nullptr;
        MPI_Win_shared_query(m_staging, r, &size, &unit, &base);
        m_segment[static_cast<std::size_t>(r)] = static_cast<std::byte*>(base);
    }
    MPI_Win_lock_all(MPI_MODE_NOCHECK, m_staging);
    return true;
}

// Each process copies its places for process q into its own segment, where an identical list
// for an earlier q is not there already (Team::share sends the same places to all), and every
// process's table of where its bytes for each q begin, and how many, is gathered first
// (MPI_Allgather). That also keeps a process from writing into its segment before every other
// has taken what it wrote there the last time: each takes, then returns, before it gives its
// table for the next exchange.
void CommTeam::exchange_in_shared_memory(
    std::span<const std::vector<std::vector<Span>>> from) const {
    const auto n = static_cast<std::size_t>(m_size), me = static_cast<std::size_t>(m_rank);
    auto bytes = [](const std::vector<Span>& spans) {
        std::uint64_t b = 0;
        for (const auto& s : spans) b += s.bytes;
        return b;
    };
    auto same = [](const std::vector<Span>& a, const std::vector<Span>& b) {
        return std::equal(a.begin(), a.end(), b.begin(), b.end(), [](const Span& x, const Span& y) {
            return x.data == y.data && x.bytes == y.bytes;
        });
    };
    // (first byte, bytes) per process q, and the bytes of this segment
    std::vector<std::uint64_t> mine(2 * n + 1, 0), table((2 * n + 1) * n);
    std::uint64_t used = 0;
    std::vector<char> copied(n, 0);  // the lists this process copies into its segment
    for (std::size_t q = 0; q < n; ++q) {
        if (q == me) continue;
        mine[2 * q + 1] = bytes(from[me][q]);
        std::size_t earlier = 0;
        while (earlier < q && (!copied[earlier] || !same(from[me][earlier], from[me][q])))
            ++earlier;
        copied[q] = earlier == q;
        mine[2 * q] = copied[q] ? std::exchange(used, used + mine[2 * q + 1]) : mine[2 * earlier];
    }
    mine[2 * n] = used;
    const int row = static_cast<int>(2 * n + 1);
    MPI_Allgather(mine.data(), row, MPI_UINT64_T, table.data(), row, MPI_UINT64_T, m_node);
    std::uint64_t most = 0;
    for (std::size_t r = 0; r < n; ++r) {
        const auto* t = table.data() + r * (2 * n + 1);
        if (r != me && t[2 * me + 1] != bytes(from[r][me]))
            throw std::logic_error("exchange: a process sends other sizes than this one takes");
        most = std::max(most, t[2 * n]);
    }
    // every process has the same table, so all go on alike
    if (most == 0) return;
    if (!reserve(most)) {
        exchange_by_messages(from);
        return;
    }
    MPI_Win_sync(m_staging);
    for (std::size_t q = 0; q < n; ++q) {
        if (!copied[q]) continue;
        std::byte* out = m_segment[me] + mine[2 * q];
        for (const auto& s : from[me][q])
            out = std::copy_n(static_cast<const std::byte*>(s.data), s.bytes, out);
    }
    MPI_Win_sync(m_staging);
    MPI_Barrier(m_node);
    MPI_Win_sync(m_staging);
    for (std::size_t r = 0; r < n; ++r) {
        if (r == me) continue;
        const std::byte* in = m_segment[r] + table[r * (2 * n + 1) + 2 * me];
        for (const auto& s : from[r][me]) {
            std::copy_n(in, s.bytes, static_cast<std::byte*>(s.data));
            in += s.bytes;
            m_bytes += s.bytes;
        }
    }
}

void CommTeam::exchange_by_messages(std::span<const std::vector<std::vector<Span>>> from) const {
    // process r's places as one datatype of absolute addresses (used with MPI_BOTTOM); a
    // place larger than an int's bytes in several blocks
    auto places = [&](const std::vector<Span>& spans) {
        std::vector<int> lengths;
        std::vector<MPI_Aint> at;
        constexpr std::size_t kMax = 1 << 30;
        for (const auto& s : spans)
            for (std::size_t off = 0; off < s.bytes; off += kMax) {
                MPI_Aint address;
                MPI_Get_address(static_cast<char*>(s.data) + off, &address);
                at.push_back(address);
                lengths.push_back(static_cast<int>(std::min(kMax, s.bytes - off)));
            }
        MPI_Datatype type;
        MPI_Type_create_hindexed(static_cast<int>(lengths.size()), lengths.data(), at.data(),
                                 MPI_BYTE, &type);
        MPI_Type_commit(&type);
        return type;
    };
    const auto n = static_cast<std::size_t>(m_size), me = static_cast<std::size_t>(m_rank);
    std::vector<MPI_Datatype> send_types(n, MPI_BYTE), receive_types(n, MPI_BYTE);
    std::vector<int> sends(n, 0), receives(n, 0), displacements(n, 0);
    for (std::size_t r = 0; r < n; ++r) {
        if (r == me) continue;
        send_types[r] = places(from[me][r]);
        receive_types[r] = places(from[r][me]);
        sends[r] = receives[r] = 1;
        for (const auto& s : from[r][me]) m_bytes += s.bytes;
    }
    MPI_Alltoallw(MPI_BOTTOM, sends.data(), displacements.data(), send_types.data(), MPI_BOTTOM,
                  receives.data(), displacements.data(), receive_types.data(), m_comm);
    for (std::size_t r = 0; r < n; ++r)
        if (r != me) MPI_Type_free(&send_types[r]), MPI_Type_free(&receive_types[r]);
}

BlockQueue::BlockQueue(MPI_Comm comm) {
    int rank = 0;
    MPI_Comm_rank(comm, &rank);
    MPI_Comm_size(comm, &m_size);
    std::int64_t* counter = nullptr;
    MPI_Win_allocate(rank == 0 ? sizeof(std::int64_t) : 0, sizeof(std::int64_t), MPI_INFO_NULL,
                     comm, &counter, &m_win);
    if (rank == 0) *counter = 0;
    MPI_Barrier(comm);  // the counter is set before anyone takes a ticket
    MPI_Win_lock_all(0, m_win);
}

BlockQueue::~BlockQueue() {
    MPI_Win_unlock_all(m_win);
    MPI_Win_free(&m_win);
}

void BlockQueue::start(std::size_t n) {
    if (!m_done) throw std::logic_error("BlockQueue: a list started before the last was done");
    m_n = n;
    m_done = false;
}

std::optional<std::size_t> BlockQueue::next() {
    if (m_done) return std::nullopt;
    const std::int64_t one = 1;
    std::int64_t ticket = 0;
    MPI_Fetch_and_op(&one, &ticket, MPI_INT64_T, 0, 0, MPI_SUM, m_win);
    MPI_Win_flush(0, m_win);
    const auto at = ticket - m_first;
    if (at < 0) throw std::logic_error("BlockQueue: a ticket of an earlier list");
    if (static_cast<std::uint64_t>(at) < m_n) return static_cast<std::size_t>(at);
    // past the end: every process takes one such ticket, so the next list starts after the
    // n items and one ticket per process
    m_done = true;
    m_first += static_cast<std::int64_t>(m_n) + m_size;
    return std::nullopt;
}

DistributedEvaluator::DistributedEvaluator(MPI_Comm comm)
    : m_comm(comm), m_team(comm), m_queue(comm) {
    MPI_Comm_rank(comm, &m_rank);
    MPI_Comm_size(comm, &m_size);
}

std::vector<std::size_t> DistributedEvaluator::order(const maxent::Likelihood& lik) const {
    std::vector<std::size_t> order(lik.num_blocks());
    std::iota(order.begin(), order.end(), 0);
    const auto it = m_seconds.find(&lik);
    if (it == m_seconds.end()) return order;
    const auto& seconds = it->second;
    // ties by block: every process computes the same order
    std::stable_sort(order.begin(), order.end(),
                     [&](auto a, auto b) { return seconds[a] > seconds[b]; });
    return order;
}

maxent::Evaluation DistributedEvaluator::operator()(const maxent::Likelihood& lik,
                                                    const Eigen::VectorXd& theta, int threads) {
    ++m_evaluations;
    const auto blocks = order(lik);
    m_queue.start(blocks.size());
    const maxent::Likelihood::NextBlock next = [&]() -> std::optional<std::size_t> {
        const auto at = m_queue.next();
        if (!at) return std::nullopt;
        return blocks[*at];
    };
    std::vector<std::size_t> my_lanes;  // the joint destinations' lanes: l mod size is the rank
    for (std::size_t l = static_cast<std::size_t>(m_rank); l < maxent::Likelihood::kLanes;
         l += static_cast<std::size_t>(m_size))
        my_lanes.push_back(l);
    auto partial = lik.block_terms(theta, next, my_lanes, threads, &m_team);
    // every process factorises the same matrix the same way: all see divergence, or none;
    // then none has taken a block, and the queue's list is dropped on every process
    if (partial.diverged) {
        m_queue.cancel();
        return lik.sum_blocks(partial);
    }
    const auto k = static_cast<std::size_t>(theta.size());
    // block (a lane l as -1 - l), in range, extended, seconds, nll, gradient
    const std::size_t stride = k + 5;
    std::vector<double> sent;
    sent.reserve((partial.blocks.size() + partial.lanes.size()) * stride);
    auto send = [&](double b, const maxent::Likelihood::BlockTerms& t) {
        sent.push_back(b);
        sent.push_back(t.in_range ? 1 : 0);
        sent.push_back(t.extended ? 1 : 0);
        sent.push_back(t.seconds);
        sent.push_back(t.in_range ? t.nll : 0);
        for (std::size_t j = 0; j < k; ++j)
            sent.push_back(t.in_range ? t.gradient[static_cast<Eigen::Index>(j)] : 0);
    };
    for (const auto& [b, t] : partial.blocks) send(static_cast<double>(b), t);
    for (const auto& [l, t] : partial.lanes) send(-1.0 - static_cast<double>(l), t);

    const int count = static_cast<int>(sent.size());
    std::vector<int> counts(static_cast<std::size_t>(m_size)), offsets(counts.size(), 0);
    MPI_Allgather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, m_comm);
    std::partial_sum(counts.begin(), counts.end() - 1, offsets.begin() + 1);
    std::vector<double> all(static_cast<std::size_t>(offsets.back() + counts.back()));
    MPI_Allgatherv(sent.data(), count, MPI_DOUBLE, all.data(), counts.data(), offsets.data(),
                   MPI_DOUBLE, m_comm);
    m_bytes += (all.size() - sent.size()) * sizeof(double);

    maxent::Likelihood::Partial whole;
    whole.factor_nonzeros = partial.factor_nonzeros;
    whole.joint_expected = partial.joint_expected;  // every process's, the same
    // the next evaluation's order by this one's seconds
    auto& seconds = m_seconds[&lik];
    seconds.assign(lik.num_blocks(), 0.0);
    for (std::size_t at = 0; at + stride <= all.size(); at += stride) {
        maxent::Likelihood::BlockTerms t;
        t.in_range = all[at + 1] != 0;
        t.extended = all[at + 2] != 0;
        t.seconds = all[at + 3];
        t.nll = all[at + 4];
        t.gradient =
            Eigen::Map<const Eigen::VectorXd>(all.data() + at + 5, static_cast<Eigen::Index>(k));
        if (all[at] < 0) {
            const auto lane = static_cast<std::size_t>(-1.0 - all[at]);
            if (lane >= maxent::Likelihood::kLanes)
                throw std::runtime_error("a process sent an unknown lane");
            whole.lanes.emplace_back(lane, std::move(t));
            continue;
        }
        const auto b = static_cast<std::size_t>(all[at]);
        if (b >= seconds.size()) throw std::runtime_error("a process sent an unknown block");
        seconds[b] = t.seconds;
        whole.blocks.emplace_back(b, std::move(t));
    }
    auto result = lik.sum_blocks(whole);
    agree(result);
    return result;
}

// Every process must reach the same evaluation bit for bit, or their L-BFGS-B runs part and
// wait for each other in different collectives for ever: one MPI_Allreduce of each value's bits
// and their complement (the largest of both is the largest and the smallest), 2 (k + 1) words.
void DistributedEvaluator::agree(const maxent::Evaluation& ev) const {
    std::vector<std::uint64_t> bits;
    auto add = [&](double v) { bits.push_back(std::bit_cast<std::uint64_t>(v)); };
    add(ev.nll);
    for (Eigen::Index j = 0; j < ev.gradient.size(); ++j) add(ev.gradient[j]);
    const std::size_t n = bits.size();
    for (std::size_t i = 0; i < n; ++i) bits.push_back(~bits[i]);
    std::vector<std::uint64_t> most(bits.size());
    MPI_Allreduce(bits.data(), most.data(), static_cast<int>(bits.size()), MPI_UINT64_T, MPI_MAX,
                  m_comm);
    if (most != bits)
        throw std::runtime_error(
            "the processes' evaluations differ (they must compute alike to the bit)");
}

}  // namespace routepref::mpi
