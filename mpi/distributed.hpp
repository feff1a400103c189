#pragma once
// MaxEnt evaluations spread over MPI processes (Open MPI): data-parallel training.
//
// Every process holds the network and every trip's summary (it reads its share of the trips).
// What every process needs whole is made in shares and exchanged (CommTeam::exchange: on one
// node through shared memory, else one MPI_Alltoallw each, without packing): the factor
// patterns (the training and the validation trips' at once, one per process,
// maxent::FactorPattern::made_by), the move weights, and the sparse LU of I - M per evaluation
// (one group of independent subtrees of the elimination tree per process,
// maxent::FactorPattern::split, each group with the entries of the columns above them in its
// rows; those top columns then in turns, column i on process i mod N, sent to all point to
// point as it is made). Every process then holds the factors the one-process run makes, to
// the bit.
//
// The destinations' lanes and blocks (maxent::Likelihood::block_terms): every process starts
// with its lanes (lane l on process l mod N), then takes blocks from one queue shared by all
// (BlockQueue: an atomic counter in an MPI window), the costliest first by the seconds each
// took in the previous evaluation of the same likelihood, until none is left. A process that
// runs slower (on a shared machine one often runs tens of percent slower for a whole run)
// simply takes fewer blocks, and no process waits for more than about one block. One
// MPI_Allgatherv per evaluation gives every process every block's and lane's terms (with
// their seconds, so that every process computes the same next order), which each sums in
// block order, then lane order: the loss and gradient are the one-process ones to the bit,
// for any number of processes and threads and whoever solved which block, and so is
// everything the optimiser does with them, the standard errors' evaluations included.
//
// The optimiser (L-BFGS-B over a handful of weights) runs on every process alike: it sees
// the same numbers bit for bit and takes the same steps, so no process waits for another's
// decision and no command protocol is needed. Only the first process reports and writes the
// store.
#include <mpi.h>

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <vector>

#include "maxent/likelihood.hpp"

namespace routepref::mpi {

// maxent::Team over a communicator. Where every process is on one node, an exchange goes
// through shared memory (a window of one segment per process, MPI_Win_allocate_shared): each
// process copies what it sends into its own segment and, after a barrier, what it takes out of
// the others'. Else, or with ROUTEPREF_MPI_EXCHANGE=messages, or once the segments would not
// fit where Open MPI keeps them (/dev/shm), one MPI_Alltoallw.
class CommTeam : public maxent::Team {
  public:
    explicit CommTeam(MPI_Comm comm);
    ~CommTeam() override;
    CommTeam(const CommTeam&) = delete;
    CommTeam& operator=(const CommTeam&) = delete;
    int rank() const override { return m_rank; }
    int size() const override { return m_size; }
    void exchange(std::span<const std::vector<std::vector<Span>>> from) const override;
    // Point to point on a communicator of their own, in pieces that Open MPI's shared-memory
    // transport sends eagerly (below its 4 kB eager limit): a piece is then delivered while the
    // sender computes on, without waiting for the sender's next MPI call.
    void post(std::span<const std::byte> bytes) const override;
    void take(int from, std::span<std::byte> bytes) const override;
    void settle() const override;
    bool posted(int from) const override;
    std::size_t bytes_received() const { return m_bytes; }  // by this process, so far

    bool in_shared_memory() const { return m_node != MPI_COMM_NULL; }

  private:
    void exchange_by_messages(std::span<const std::vector<std::vector<Span>>> from) const;
    void exchange_in_shared_memory(std::span<const std::vector<std::vector<Span>>> from) const;
    // Every process's segment at least `bytes` long (a collective: all ask for the same);
    // false, and messages from then on, where they would not fit.
    bool reserve(std::size_t bytes) const;
    MPI_Comm m_comm, m_turns = MPI_COMM_NULL;
    mutable MPI_Comm m_node = MPI_COMM_NULL;  // the team again, where all share one node
    int m_rank = 0, m_size = 1;
    mutable std::size_t m_bytes = 0;
    mutable std::vector<MPI_Request> m_posted;
    mutable MPI_Win m_staging = MPI_WIN_NULL;
    mutable std::size_t m_capacity = 0;         // bytes of each process's segment
    mutable std::vector<std::byte*> m_segment;  // each process's segment, mapped here
};

// Items 0..n-1 of a list that every process holds alike, taken one at a time by whichever
// process asks first: tickets from one counter on the first process, incremented with
// MPI_Fetch_and_op (passive target, so no process has to wait for another to hand out work;
// on one node Open MPI's osc/sm makes that an atomic add in shared memory). The counter is
// never reset: each list starts where the last one's tickets ended, and every process takes
// exactly one ticket past its list's end (the one that tells it the list is done), so every
// process knows where the next list starts without a message.
class BlockQueue {
  public:
    explicit BlockQueue(MPI_Comm comm);
    ~BlockQueue();
    BlockQueue(const BlockQueue&) = delete;
    BlockQueue& operator=(const BlockQueue&) = delete;
    // A list of n items; every process must take from it until it gives none, before the
    // next list.
    void start(std::size_t n);
    std::optional<std::size_t> next();  // an index into the list, or none once it is done
    // The list dropped before anyone took from it: every process must drop it alike.
    void cancel() { m_done = true; }

  private:
    MPI_Win m_win = MPI_WIN_NULL;
    int m_size = 1;
    std::int64_t m_first = 0;  // the current list's first ticket
    std::size_t m_n = 0;
    bool m_done = true;
};

class DistributedEvaluator {
  public:
    explicit DistributedEvaluator(MPI_Comm comm);
    maxent::Evaluation operator()(const maxent::Likelihood& likelihood,
                                  const Eigen::VectorXd& theta, int threads);
    // The order in which the processes take `likelihood`'s blocks next: the costliest in
    // the previous evaluation first (at the first, block order). The same on every process.
    std::vector<std::size_t> order(const maxent::Likelihood& likelihood) const;
    // by this process, so far: the blocks' terms and the factors' shares
    std::size_t bytes_received() const { return m_bytes + m_team.bytes_received(); }
    // by this process, so far: every likelihood's, the standard errors' included
    std::size_t evaluations() const { return m_evaluations; }
    const CommTeam& team() const { return m_team; }

  private:
    // Throws unless every process has this evaluation to the bit (a collective).
    void agree(const maxent::Evaluation& ev) const;
    MPI_Comm m_comm;
    int m_rank = 0, m_size = 1;
    CommTeam m_team;
    BlockQueue m_queue;
    // per likelihood, each block's seconds in its last evaluation
    std::map<const maxent::Likelihood*, std::vector<double>> m_seconds;
    std::size_t m_bytes = 0, m_evaluations = 0;
};

// Rank and size of MPI_COMM_WORLD.
int world_rank();
int world_size();

}  // namespace routepref::mpi
