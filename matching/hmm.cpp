#include "matching/hmm.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace routepref::matching {

namespace {

constexpr double kNegInf = -std::numeric_limits<double>::infinity();

double log_sum_exp(const std::vector<double>& v) {
    const double m = *std::max_element(v.begin(), v.end());
    if (m == kNegInf) return kNegInf;
    double s = 0;
    for (double x : v) s += std::exp(x - m);
    return m + std::log(s);
}

}  // namespace

Lattice::Lattice(std::span<const double> log_emission)
    : m_first{0, log_emission.size()},
      m_emission(log_emission.begin(), log_emission.end()),
      m_score(log_emission.begin(), log_emission.end()),
      m_back(log_emission.size(), 0),
      m_trans_first{0} {}

bool Lattice::reachable(std::size_t step, std::size_t i) const {
    return m_score[at(step, i)] > kNegInf;
}

void Lattice::add_step(std::span<const double> log_emission) {
    const std::size_t before = width(steps() - 1);
    m_first.push_back(m_first.back() + log_emission.size());
    m_emission.insert(m_emission.end(), log_emission.begin(), log_emission.end());
    m_score.resize(m_emission.size(), kNegInf);
    m_back.resize(m_emission.size(), 0);
    m_trans_first.push_back(m_trans.size());
    m_trans.resize(m_trans.size() + before * log_emission.size(), kNegInf);
}

double& Lattice::transition(std::size_t i, std::size_t j) {
    return m_trans[m_trans_first.back() + i * width(steps() - 1) + j];
}

bool Lattice::advance() {
    const std::size_t k = steps() - 1, w = width(k), before = width(k - 1);
    bool any = false;
    for (std::size_t j = 0; j < w; ++j) {
        double best = kNegInf;
        std::size_t from = 0;
        for (std::size_t i = 0; i < before; ++i) {
            const double s = m_score[at(k - 1, i)] + m_trans[m_trans_first[k] + i * w + j];
            if (s > best) best = s, from = i;  // the first of equal scores
        }
        if (best > kNegInf) {
            m_score[at(k, j)] = best + m_emission[at(k, j)], m_back[at(k, j)] = from;
            any = true;
        }
    }
    if (any) return true;
    m_first.pop_back();
    m_emission.resize(m_first.back()), m_score.resize(m_first.back());
    m_back.resize(m_first.back());
    m_trans.resize(m_trans_first.back()), m_trans_first.pop_back();
    return false;
}

std::vector<std::size_t> Lattice::best_path() const {
    const std::size_t n = steps();
    std::vector<std::size_t> chosen(n);
    const auto last = m_score.begin() + static_cast<std::ptrdiff_t>(m_first[n - 1]);
    chosen[n - 1] = static_cast<std::size_t>(std::max_element(last, m_score.end()) - last);
    for (std::size_t k = n - 1; k > 0; --k) chosen[k - 1] = m_back[at(k, chosen[k])];
    return chosen;
}

double Lattice::mean_posterior(const std::vector<std::size_t>& chosen) const {
    const std::size_t n = steps();
    std::vector<std::vector<double>> alpha(n), beta(n);
    std::vector<double> terms;
    for (std::size_t k = 0; k < n; ++k) {
        const std::size_t w = width(k);
        alpha[k].resize(w);
        for (std::size_t j = 0; j < w; ++j) {
            double a = 0;
            if (k > 0) {
                terms.clear();
                for (std::size_t i = 0; i < width(k - 1); ++i)
                    terms.push_back(alpha[k - 1][i] + m_trans[m_trans_first[k] + i * w + j]);
                a = log_sum_exp(terms);
            }
            alpha[k][j] = a + m_emission[at(k, j)];
        }
    }
    beta[n - 1].assign(width(n - 1), 0.0);
    for (std::size_t k = n - 1; k-- > 0;) {
        const std::size_t w = width(k), next = width(k + 1);
        beta[k].resize(w);
        for (std::size_t i = 0; i < w; ++i) {
            terms.clear();
            for (std::size_t j = 0; j < next; ++j)
                terms.push_back(m_trans[m_trans_first[k + 1] + i * next + j] +
                                m_emission[at(k + 1, j)] + beta[k + 1][j]);
            beta[k][i] = log_sum_exp(terms);
        }
    }
    const double log_z = log_sum_exp(alpha[n - 1]);
    double sum = 0;
    for (std::size_t k = 0; k < n; ++k)
        sum += std::exp(alpha[k][chosen[k]] + beta[k][chosen[k]] - log_z);
    return sum / static_cast<double>(n);
}

}  // namespace routepref::matching
