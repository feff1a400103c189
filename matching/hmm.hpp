#pragma once
// The hidden Markov model of one matched span over a flat lattice: every step's candidates
// in one array, each step's transition block in another. Viterbi runs one step at a time as
// the trace is read (a step no candidate can reach ends the span); forward-backward over the
// finished span gives the posterior probability of the chosen candidates. Log space
// throughout.
#include <cstddef>
#include <span>
#include <vector>

namespace routepref::matching {

class Lattice {
  public:
    // A lattice whose first step has candidates with these log emissions.
    explicit Lattice(std::span<const double> log_emission);

    std::size_t steps() const { return m_first.size() - 1; }
    std::size_t width(std::size_t step) const { return m_first[step + 1] - m_first[step]; }
    // Whether candidate i of a step can be reached (its Viterbi score is finite).
    bool reachable(std::size_t step, std::size_t i) const;

    // Adds a step with these log emissions; its log transitions from the step before start
    // at -inf (impossible) and are set with transition(i, j) before advance().
    void add_step(std::span<const double> log_emission);
    double& transition(std::size_t i, std::size_t j);
    // Viterbi from the step before to the last one. False when no candidate of the last step
    // can be reached: the step is removed and the span ends before it.
    bool advance();

    // The most likely candidate per step, first to last.
    std::vector<std::size_t> best_path() const;
    // Mean over the steps of the posterior probability of `chosen`'s candidate at each.
    double mean_posterior(const std::vector<std::size_t>& chosen) const;

  private:
    std::size_t at(std::size_t step, std::size_t i) const { return m_first[step] + i; }
    std::vector<std::size_t> m_first;  // step k's candidates: [m_first[k], m_first[k + 1])
    std::vector<double> m_emission, m_score;
    std::vector<std::size_t> m_back;  // Viterbi predecessor in the step before
    // step k >= 1: log transition from candidate i of k - 1 to j of k at
    // m_trans[m_trans_first[k] + i * width(k) + j]
    std::vector<std::size_t> m_trans_first;
    std::vector<double> m_trans;
};

}  // namespace routepref::matching
