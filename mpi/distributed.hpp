#pragma once
// MaxEnt evaluations spread over MPI processes (Open MPI): data-parallel training.
//
// Every process holds the network, the features and the trips. The move weights and the
// sparse LU of I - M are made in shares, one per process (independent subtrees of the
// elimination tree, maxent::FactorPattern::split), and exchanged with MPI_Allgatherv, so that
// every process holds the whole factors, the same to the bit as one process makes them; the
// columns above the subtrees are made by every process. The destinations' blocks
// (maxent::Likelihood::block_terms) are shared out by their estimated cost: a block solved in
// doubles counts 1, one with destinations in Extended values 3 (measured on Porto's taxi trips: a
// gradient with every destination in Extended took 2.75 times the one in doubles), from the
// previous evaluation of the same likelihood; the costliest blocks go first, each to the
// process with the least work so far. Each process solves its blocks, and one MPI_Allgatherv
// per evaluation gives every process every block's terms, which each sums in block order:
// the loss and gradient are the one-process ones to the bit, for any number of processes and
// threads, and so is everything the optimiser does with them.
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
    // Evaluations at independent points (maxent::BatchEvaluator): each process evaluates an
    // equal share of them whole, alone, and one MPI_Allgatherv gives every process all.
    std::vector<maxent::Evaluation> batch(const maxent::Likelihood& likelihood,
                                          std::span<const Eigen::VectorXd> thetas, int threads);
    // The blocks this process solves next for `likelihood`: the cost-ordered assignment.
    std::vector<std::size_t> share(const maxent::Likelihood& likelihood) const;
    // by this process, so far: the blocks' terms and the factors' shares
    std::size_t bytes_received() const { return m_bytes + m_team.bytes_received(); }
    const CommTeam& team() const { return m_team; }

  private:
    MPI_Comm m_comm;
    int m_rank = 0, m_size = 1;
    CommTeam m_team;
    std::map<const maxent::Likelihood*, std::vector<double>> m_cost;  // per block
    std::size_t m_bytes = 0;
};

// Rank and size of MPI_COMM_WORLD.
int world_rank();
int world_size();

}  // namespace routepref::mpi
