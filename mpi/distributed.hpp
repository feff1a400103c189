#pragma once
// MaxEnt evaluations spread over MPI processes (Open MPI): data-parallel training.
//
// Every process holds the network, the features and the trips. What every process needs
// whole is made in shares and exchanged (CommTeam::share, one MPI_Alltoallw each, in place):
// the factor patterns (the training and the validation trips' at once, one per process,
// maxent::FactorPattern::made_by), the move weights, and the sparse LU of I - M per evaluation
// (one group of independent subtrees of the elimination tree per process,
// maxent::FactorPattern::split; the columns above them every process makes itself). Every
// process then holds the factors the one-process run makes, to the bit.
//
// The destinations' blocks and lanes (maxent::Likelihood::block_terms) are shared out by the
// seconds each took in the previous evaluation of the same likelihood (at the first, the
// blocks alike): every process starts with its lanes (lane l on process l mod N), and the
// costliest blocks go first, each to the process with the least work so far. Each process
// solves its share, and one MPI_Allgatherv per evaluation gives every process every block's
// and lane's terms (with their seconds, so that every process computes the same next
// assignment), which each sums in block order, then lane order: the loss and gradient are
// the one-process ones to the bit, for any number of processes and threads, and so is
// everything the optimiser does with them, the standard errors' evaluations included.
//
// The optimiser (L-BFGS-B over a handful of weights) runs on every process alike: it sees
// the same numbers bit for bit and takes the same steps, so no process waits for another's
// decision and no command protocol is needed. Only the first process reports and writes the
// store.
#include <mpi.h>

#include <cstddef>
#include <map>
#include <vector>

#include "maxent/likelihood.hpp"

namespace routepref::mpi {

// maxent::Team over a communicator.
class CommTeam : public maxent::Team {
  public:
    explicit CommTeam(MPI_Comm comm);
    int rank() const override { return m_rank; }
    int size() const override { return m_size; }
    void share(std::span<const std::vector<Span>> from) const override;
    std::size_t bytes_received() const { return m_bytes; }  // by this process, so far

  private:
    MPI_Comm m_comm;
    int m_rank = 0, m_size = 1;
    mutable std::size_t m_bytes = 0;
};

class DistributedEvaluator {
  public:
    explicit DistributedEvaluator(MPI_Comm comm);
    maxent::Evaluation operator()(const maxent::Likelihood& likelihood,
                                  const Eigen::VectorXd& theta, int threads);
    // The blocks this process solves next for `likelihood`: the cost-ordered assignment.
    std::vector<std::size_t> share(const maxent::Likelihood& likelihood) const;
    // by this process, so far: the blocks' terms and the factors' shares
    std::size_t bytes_received() const { return m_bytes + m_team.bytes_received(); }
    const CommTeam& team() const { return m_team; }

  private:
    MPI_Comm m_comm;
    int m_rank = 0, m_size = 1;
    CommTeam m_team;
    struct Cost {
        std::vector<double> block, lane;  // seconds in the last evaluation
    };
    std::map<const maxent::Likelihood*, Cost> m_cost;
    std::size_t m_bytes = 0;
};

// Rank and size of MPI_COMM_WORLD.
int world_rank();
int world_size();

}  // namespace routepref::mpi
