#include "baselines/lp.hpp"

#include <glpk.h>

#include <Eigen/LU>
#include <cmath>
#include <iomanip>
#include <memory>
#include <ostream>
#include <stdexcept>

#include "baselines/planning.hpp"

namespace routepref::baselines {

namespace {

// A GLPK problem built row by row: columns with bounds, rows of (column, coefficient) with
// bounds, a linear objective to maximise.
class Programme {
  public:
    Programme() : m_lp(glp_create_prob(), glp_delete_prob) { glp_set_obj_dir(m_lp.get(), GLP_MAX); }
    int column(double lower, double upper, double objective) {
        const int j = glp_add_cols(m_lp.get(), 1);
        glp_set_col_bnds(m_lp.get(), j, lower == upper ? GLP_FX : GLP_DB, lower, upper);
        if (std::isinf(lower) && std::isinf(upper)) glp_set_col_bnds(m_lp.get(), j, GLP_FR, 0, 0);
        glp_set_obj_coef(m_lp.get(), j, objective);
        return j;
    }
    // sum of coefficient * column >= lower
    void at_least(const std::vector<std::pair<int, double>>& terms, double lower) {
        const int i = glp_add_rows(m_lp.get(), 1);
        glp_set_row_bnds(m_lp.get(), i, GLP_LO, lower, 0);
        for (const auto& [j, a] : terms) m_ia.push_back(i), m_ja.push_back(j), m_ar.push_back(a);
    }
    // Solves; the columns' values (index j at j - 1) and the optimum.
    std::pair<std::vector<double>, double> solve() {
        glp_load_matrix(m_lp.get(), static_cast<int>(m_ia.size()) - 1, m_ia.data(), m_ja.data(),
                        m_ar.data());
        glp_smcp parm;
        glp_init_smcp(&parm);
        parm.msg_lev = GLP_MSG_OFF;
        parm.presolve = GLP_ON;
        if (glp_simplex(m_lp.get(), &parm) != 0 || glp_get_status(m_lp.get()) != GLP_OPT)
            throw std::runtime_error("lp: GLPK found no optimum");
        std::vector<double> x(static_cast<std::size_t>(glp_get_num_cols(m_lp.get())));
        for (std::size_t j = 0; j < x.size(); ++j)
            x[j] = glp_get_col_prim(m_lp.get(), static_cast<int>(j) + 1);
        return {x, glp_get_obj_val(m_lp.get())};
    }

  private:
    std::unique_ptr<glp_prob, decltype(&glp_delete_prob)> m_lp;
    // GLPK's arrays are 1-based: element 0 is unused
    std::vector<int> m_ia{0}, m_ja{0};
    std::vector<double> m_ar{0};
};

constexpr double kInf = INFINITY;

}  // namespace

Eigen::VectorXd lp_reward(const std::vector<Eigen::MatrixXd>& transitions,
                          const std::vector<int>& policy, double gamma, double l1, double r_max) {
    const auto n = static_cast<Eigen::Index>(policy.size());
    Eigen::MatrixXd p1(n, n);
    for (Eigen::Index s = 0; s < n; ++s) p1.row(s) = transitions[policy[s]].row(s);
    const Eigen::MatrixXd inverse =
        (Eigen::MatrixXd::Identity(n, n) - gamma * p1).partialPivLu().inverse();
    Programme lp;
    std::vector<int> r(n), t(n), u(n);
    for (Eigen::Index s = 0; s < n; ++s) r[s] = lp.column(-r_max, r_max, 0);
    for (Eigen::Index s = 0; s < n; ++s) t[s] = lp.column(-kInf, kInf, 1);
    for (Eigen::Index s = 0; s < n; ++s) u[s] = lp.column(0, r_max, -l1);
    for (Eigen::Index s = 0; s < n; ++s) {
        for (std::size_t a = 0; a < transitions.size(); ++a) {
            if (static_cast<int>(a) == policy[s]) continue;
            // d . R with d = (P_a1(s) - P_a(s)) (I - gamma P_a1)^-1
            const Eigen::RowVectorXd d = (p1.row(s) - transitions[a].row(s)) * inverse;
            std::vector<std::pair<int, double>> margin, optimal;
            for (Eigen::Index k = 0; k < n; ++k)
                if (d[k] != 0) margin.emplace_back(r[k], d[k]), optimal.emplace_back(r[k], d[k]);
            lp.at_least(optimal, 0);  // a1 is optimal
            margin.emplace_back(t[s], -1);
            lp.at_least(margin, 0);  // t_s <= d . R: t_s is the least margin
        }
        lp.at_least({{u[s], 1}, {r[s], -1}}, 0);  // u_s >= |R_s|
        lp.at_least({{u[s], 1}, {r[s], 1}}, 0);
    }
    const auto [x, objective] = lp.solve();
    Eigen::VectorXd reward(n);
    for (Eigen::Index s = 0; s < n; ++s) reward[s] = x[static_cast<std::size_t>(r[s] - 1)];
    return reward;
}

LpResult lp_irl(const graph::RoadGraph& graph, const graph::FeatureMatrices& features,
                const std::vector<maxent::Trip>& trips, const LpOptions& o) {
    const auto k = static_cast<Eigen::Index>(features.size());
    const Eigen::VectorXd raw_expert = expert_features(graph, features, trips);
    const Eigen::VectorXd scale = feature_scale(raw_expert);
    const Eigen::VectorXd expert = raw_expert.cwiseQuotient(scale);
    LpResult r;
    std::vector<Eigen::VectorXd> expectations;
    Eigen::VectorXd edge_cost, transition_cost;
    Eigen::VectorXd alpha = Eigen::VectorXd::Ones(k);  // the start: equal weights
    for (int i = 0; i < o.max_iterations; ++i) {
        const Eigen::VectorXd theta = alpha.cwiseQuotient(scale);
        graph::weight_costs(features, theta, edge_cost, transition_cost);
        const auto routes = least_cost_routes(graph, edge_cost, transition_cost, trips, o.threads);
        r.policies.push_back(theta);
        expectations.push_back(mean_features(graph, features, routes, trips).cwiseQuotient(scale));
        Programme lp;
        std::vector<int> a(static_cast<std::size_t>(k));
        for (Eigen::Index j = 0; j < k; ++j) a[j] = lp.column(0, 1, 0);
        for (const auto& mu : expectations) {
            const int z = lp.column(-kInf, kInf, 1);
            const Eigen::VectorXd d = mu - expert;  // how much more the policy pays
            for (double factor : {1.0, 2.0}) {
                std::vector<std::pair<int, double>> row{{z, -1}};
                for (Eigen::Index j = 0; j < k; ++j)
                    if (d[j] != 0) row.emplace_back(a[j], factor * d[j]);
                lp.at_least(row, 0);  // z <= factor * alpha . d
            }
        }
        const auto [x, objective] = lp.solve();
        r.objective.push_back(objective);
        Eigen::VectorXd next(k);
        for (Eigen::Index j = 0; j < k; ++j) next[j] = x[static_cast<std::size_t>(a[j] - 1)];
        if (o.progress)
            *o.progress << "lp iteration " << i + 1 << ": objective " << std::setprecision(5)
                        << objective << "\n";
        // alpha = 0 (no weights make the expert cheaper than the policies): keep the last
        if (!(next.maxCoeff() > 0) || (next - alpha).cwiseAbs().maxCoeff() < 1e-12) break;
        alpha = next;
    }
    r.theta = alpha.cwiseQuotient(scale);
    return r;
}

}  // namespace routepref::baselines
