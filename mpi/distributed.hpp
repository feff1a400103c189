#pragma once
// MaxEnt evaluations spread over MPI processes (Open MPI): data-parallel training.
//
// Every process holds the network, the features and the trips, and factorises I - M itself
// (the factorisation is one sparse LU: replicating it costs one LU per process and saves
// sending the factors). The destinations' blocks (maxent::Likelihood::block_terms) are
// shared out by their estimated cost: a block solved in doubles counts 1, one with
// destinations in Extended values 3 (measured on Porto's taxi trips: a gradient with every
// destination in Extended took 2.75 times the one in doubles), from the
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

class DistributedEvaluator {
  public:
    explicit DistributedEvaluator(MPI_Comm comm);
    maxent::Evaluation operator()(const maxent::Likelihood& likelihood,
                                  const Eigen::VectorXd& theta, int threads);
    // The blocks this process solves next for `likelihood`: the cost-ordered assignment.
    std::vector<std::size_t> share(const maxent::Likelihood& likelihood) const;
    std::size_t bytes_received() const { return m_bytes; }  // by this process, so far

  private:
    MPI_Comm m_comm;
    int m_rank = 0, m_size = 1;
    std::map<const maxent::Likelihood*, std::vector<double>> m_cost;  // per block
    std::size_t m_bytes = 0;
};

// Rank and size of MPI_COMM_WORLD.
int world_rank();
int world_size();

}  // namespace routepref::mpi
