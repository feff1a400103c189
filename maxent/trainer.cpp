#include "maxent/trainer.hpp"

#include <LBFGSB.h>

#include <chrono>
#include <cmath>
#include <iomanip>
#include <limits>
#include <ostream>
#include <sstream>
#include <stdexcept>

namespace routepref::maxent {

std::string to_string(TrainStatus s) {
    switch (s) {
        case TrainStatus::converged:
            return "converged";
        case TrainStatus::iteration_limit:
            return "iteration_limit";
        case TrainStatus::line_search_failed:
            return "line_search_failed";
        case TrainStatus::numerical_problem:
            return "numerical_problem";
    }
    return "numerical_problem";
}

namespace {

using Clock = std::chrono::steady_clock;

// Infinity norm of the projected gradient on the box u >= 0 (LBFGSpp's convergence measure).
double projected_gradient_norm(const Eigen::VectorXd& u, const Eigen::VectorXd& g) {
    return ((u - g).cwiseMax(0.0) - u).cwiseAbs().maxCoeff();
}

// The per-trip loss as a function of u = theta * scale, for LBFGSpp.
class Objective {
  public:
    Objective(const Likelihood& lik, const Eigen::VectorXd& scale, const TrainOptions& options)
        : m_lik(lik), m_scale(scale), m_options(options), m_start(Clock::now()) {}

    double operator()(const Eigen::VectorXd& u, Eigen::VectorXd& grad) {
        // The line search asks again for the point the guard has just probed: answer from
        // the last evaluation instead of solving twice.
        if (m_last_u.size() == u.size() && m_last_u == u) {
            grad = m_last_grad;
            return m_last_value;
        }
        m_last_u = u;
        m_last_value = evaluate(u, m_last_grad);
        grad = m_last_grad;
        return m_last_value;
    }

    double evaluate(const Eigen::VectorXd& u, Eigen::VectorXd& grad) {
        ++m_evaluations;
        // A step that ends on a bound (LBFGSpp's step_max) can round to -1e-18 there.
        const Eigen::VectorXd theta = u.cwiseMax(0.0).cwiseQuotient(m_scale);
        const Evaluation ev = maxent::evaluate(m_lik, theta, m_options);
        const double n = std::max<double>(1, static_cast<double>(ev.trips));
        if (!std::isfinite(ev.nll)) {  // outside the convergent region (or out of range)
            grad.setZero();
            return std::numeric_limits<double>::infinity();
        }
        m_last_nll = ev.nll / n;
        grad = ((ev.gradient + 2 * m_options.l2 * theta) / n).cwiseQuotient(m_scale);
        return (ev.nll + m_options.l2 * theta.squaredNorm()) / n;
    }

    // Called by the line search once per iteration, at the new point u.
    void on_iteration(double loss, const Eigen::VectorXd& u, const Eigen::VectorXd& grad) {
        ++m_iterations;
        IterationRecord r;
        r.loss = loss;
        r.gradient_norm = projected_gradient_norm(u, grad);
        if (m_options.validation) r.validation_nll = m_options.validation(u.cwiseQuotient(m_scale));
        m_history.push_back(r);
        if (m_options.after_iteration)
            m_options.after_iteration(u.cwiseQuotient(m_scale), m_history);
        if (m_options.progress)
            *m_options.progress << "iteration " << std::setw(3) << m_iterations << "  loss "
                                << std::setprecision(10) << loss << "  |grad| "
                                << std::setprecision(3) << grad.norm() << "  "
                                << std::setprecision(3) << seconds() << " s\n";
    }
    double seconds() const { return std::chrono::duration<double>(Clock::now() - m_start).count(); }
    int evaluations() const { return m_evaluations; }
    double last_nll() const { return m_last_nll; }
    std::vector<IterationRecord>& history() { return m_history; }

  private:
    const Likelihood& m_lik;
    Eigen::VectorXd m_scale;
    const TrainOptions& m_options;
    Clock::time_point m_start;
    int m_evaluations = 0, m_iterations = 0;
    double m_last_nll = 0;
    Eigen::VectorXd m_last_u, m_last_grad;
    double m_last_value = 0;
    std::vector<IterationRecord> m_history;
};

// More-Thuente, restricted to the convergent region: halve the step until the objective is
// finite there, then search in [0, that step] only (see trainer.hpp for why that is safe).
template <typename Scalar>
class GuardedLineSearch {
  public:
    using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;

    template <typename Foo>
    static void LineSearch(Foo& f, Scalar& fx, Vector& x, Vector& grad, Scalar& step,
                           const Scalar& step_max, const Vector& drt, const Vector& xp,
                           const LBFGSpp::LBFGSBParam<Scalar>& param) {
        const Scalar f0 = fx, slope0 = grad.dot(drt);  // at xp, as LBFGSpp passes them
        Scalar limit = step_max;
        for (int halvings = 0;; ++halvings) {
            Vector trial = xp + step * drt;
            Vector g(grad.size());
            if (std::isfinite(f(trial, g))) break;
            if (halvings >= 60)
                throw std::runtime_error("no convergent step along the search direction");
            step /= 2;
            limit = step;
        }
        try {
            LBFGSpp::LineSearchMoreThuente<Scalar>::LineSearch(f, fx, x, grad, step, limit, drt, xp,
                                                               param);
        } catch (const std::runtime_error&) {
            // Far from the optimum the loss can fall almost linearly up to the edge of the
            // convergent region, so no step in it meets the curvature condition and More-Thuente
            // gives up. Take instead the largest step, halving from that edge, with enough
            // decrease (Armijo); L-BFGS-B skips a curvature update that would not help.
            Scalar trial_step = std::min(limit, std::max(step, Scalar(1)) * 1024);
            bool found = false;
            for (int k = 0; k < 80 && !found; ++k, trial_step /= 2) {
                x = xp + trial_step * drt;
                fx = f(x, grad);
                found = std::isfinite(fx) && fx <= f0 + param.ftol * trial_step * slope0;
                if (found) step = trial_step;
            }
            if (!found) throw;
        }
        f.on_iteration(fx, x, grad);
    }
};

}  // namespace

Evaluation evaluate(const Likelihood& likelihood, const Eigen::VectorXd& theta,
                    const TrainOptions& options) {
    return options.evaluator ? options.evaluator(likelihood, theta, options.threads)
                             : likelihood.evaluate(theta, options.threads);
}

TrainResult train(const Likelihood& likelihood, const TrainOptions& options) {
    const Eigen::Index k = likelihood.observed_total().size();
    const double n = std::max<double>(1, static_cast<double>(likelihood.num_trips()));
    Eigen::VectorXd scale = likelihood.observed_total() / n;
    for (Eigen::Index j = 0; j < k; ++j)
        if (!(scale[j] > 1e-12)) scale[j] = 1;

    TrainResult result;
    Objective objective(likelihood, scale, options);
    // Start where every feature adds about one unit of cost per trip; scale up until the
    // passes converge there.
    Eigen::VectorXd u = Eigen::VectorXd::Ones(k), grad(k);
    if (options.start.size() == k) u = options.start.cwiseProduct(scale);
    double fx = objective(u, grad);
    for (int i = 0; !std::isfinite(fx) && i < 30; ++i) {
        u *= 2;
        fx = objective(u, grad);
    }
    if (!std::isfinite(fx)) {
        result.message = "no convergent starting point: are the features all zero on a cycle?";
        result.theta = u.cwiseQuotient(scale);
        return result;
    }

    LBFGSpp::LBFGSBParam<double> param;
    param.epsilon = options.epsilon;
    param.epsilon_rel = 0;
    param.past = options.relative_decrease > 0 ? 1 : 0;
    param.delta = options.relative_decrease;
    param.max_iterations = options.max_iterations;
    param.max_linesearch = 40;
    LBFGSpp::LBFGSBSolver<double, GuardedLineSearch> solver(param);
    const Eigen::VectorXd lb = Eigen::VectorXd::Zero(k);
    const Eigen::VectorXd ub =
        Eigen::VectorXd::Constant(k, std::numeric_limits<double>::infinity());
    try {
        result.iterations = solver.minimize(objective, u, fx, lb, ub);
        Eigen::VectorXd g(k);
        objective(u, g);
        result.projected_gradient_norm = projected_gradient_norm(u, g);
        if (!std::isfinite(fx)) {
            result.status = TrainStatus::numerical_problem;
            result.message = "the objective is not finite at the end";
        } else if (result.projected_gradient_norm <= options.epsilon) {
            result.status = TrainStatus::converged;
        } else if (result.iterations < options.max_iterations) {
            result.status = TrainStatus::converged;
            std::ostringstream m;
            m << "the loss fell by less than " << options.relative_decrease
              << " (relative) in the last iteration; projected gradient "
              << result.projected_gradient_norm;
            result.message = m.str();
        } else {
            result.status = TrainStatus::iteration_limit;
            result.message = "stopped after " + std::to_string(result.iterations) +
                             " iterations, projected gradient " +
                             std::to_string(result.projected_gradient_norm);
        }
    } catch (const std::exception& e) {
        // LBFGSpp throws when the line search cannot make progress; u is the last point.
        result.status = TrainStatus::line_search_failed;
        result.message = e.what();
        Eigen::VectorXd g(k);
        fx = objective(u, g);
        result.projected_gradient_norm = std::numeric_limits<double>::quiet_NaN();
    }
    result.theta = u.cwiseQuotient(scale);
    Eigen::VectorXd g(k);
    result.loss = objective(u, g);
    result.nll_per_trip = objective.last_nll();
    result.evaluations = objective.evaluations();
    result.seconds = objective.seconds();
    result.history = std::move(objective.history());
    return result;
}

L2Selection select_l2(const Likelihood& train_set, const Likelihood& validation,
                      const std::vector<double>& grid, const TrainOptions& options,
                      const L2Checkpoint& resume,
                      const std::function<void(const L2Checkpoint&)>& save) {
    // With more than one λ, each is fitted to a looser tolerance (enough to rank them by
    // validation NLL), and the chosen one is then fitted on from there to the full one: one
    // run more, the runs, which spend most of their iterations on the last digits, fewer.
    const bool polish = grid.size() > 1;
    const std::size_t runs = grid.size() + (polish ? 1 : 0);
    if (resume.finished.size() > runs)
        throw std::invalid_argument("the checkpoint has more finished runs than the λ grid");
    L2Checkpoint state;
    // Run i (grid[i], or the polish of the chosen λ), from `start` or where `resume` stopped.
    auto run = [&](std::size_t i, double l2, const Eigen::VectorXd& start) {
        if (i < resume.finished.size()) return resume.finished[i];
        TrainOptions o = options;
        o.l2 = l2;
        if (polish && i < grid.size())
            o.relative_decrease = std::max(o.relative_decrease, options.ranking_decrease);
        o.start = start;
        // the run a checkpoint stopped in: on from its last iterate, its history kept
        const bool resumed = i == resume.finished.size() && resume.current.size() > 0;
        if (resumed) o.start = resume.current;
        const auto before = resumed ? resume.current_history : std::vector<IterationRecord>{};
        if (save)
            o.after_iteration = [&](const Eigen::VectorXd& theta,
                                    const std::vector<IterationRecord>& history) {
                state.current = theta;
                state.current_history = before;
                state.current_history.insert(state.current_history.end(), history.begin(),
                                             history.end());
                save(state);
            };
        TrainResult r = train(train_set, o);
        r.history.insert(r.history.begin(), before.begin(), before.end());
        r.iterations += static_cast<int>(before.size());
        return r;
    };
    auto finish = [&](const TrainResult& r) {
        state.finished.push_back(r);
        state.current = Eigen::VectorXd();
        state.current_history.clear();
        if (save) save(state);
    };
    auto validation_nll = [&](const Eigen::VectorXd& theta) {
        const Evaluation ev = evaluate(validation, theta, options);
        return ev.nll / std::max<double>(1, static_cast<double>(ev.trips));
    };

    L2Selection best;
    std::size_t best_index = 0;
    double best_nll = std::numeric_limits<double>::infinity();
    Eigen::VectorXd last;
    for (std::size_t i = 0; i < grid.size(); ++i) {
        TrainResult r = run(i, grid[i], last);
        last = r.theta;
        finish(r);
        const double nll = validation_nll(r.theta);
        best.grid.emplace_back(grid[i], nll);
        best.histories.push_back(r.history);
        if (options.progress)
            *options.progress << "l2 " << grid[i] << ": validation NLL per trip " << nll << " ("
                              << to_string(r.status) << ")\n";
        if (nll < best_nll) {
            best_nll = nll;
            best.l2 = grid[i];
            best_index = i;
            best.result = std::move(r);
        }
    }
    if (!polish) {
        best.validation_nll = best_nll;
        return best;
    }
    if (options.progress)
        *options.progress << "l2 " << best.l2 << ": fitted on to the full tolerance\n";
    TrainResult r = run(grid.size(), best.l2, best.result.theta);
    finish(r);
    // the chosen λ's history and counts are those of both runs
    auto& history = best.histories[best_index];
    history.insert(history.end(), r.history.begin(), r.history.end());
    r.history = history;
    r.iterations += best.result.iterations;
    r.evaluations += best.result.evaluations;
    r.seconds += best.result.seconds;
    best.grid[best_index].second = best.validation_nll = validation_nll(r.theta);
    best.result = std::move(r);
    return best;
}

}  // namespace routepref::maxent
