#pragma once
// The observed information of MaxEnt at its estimate: the Hessian of the summed NLL, i.e. the
// summed covariance of the path features under the model, taken by central differences of
// the exact gradient (forward differences for weights too close to the bound 0 to step below
// it), and the standard errors of theta from its inverse.
#include <Eigen/Core>

#include "maxent/likelihood.hpp"

namespace routepref::maxent {

// H(i, j) = d^2 NLL / d theta_i d theta_j, symmetrised. 2 x (number of features) evaluations,
// by `evaluator` where one is given (a distributed run: every process must call this).
Eigen::MatrixXd observed_information(const Likelihood& likelihood, const Eigen::VectorXd& theta,
                                     int threads = 0, const Evaluator& evaluator = {});

// sqrt(diag((H + 2 l2 I)^-1)) over the weights the trips identify, NaN for the others: a
// feature no trip's paths can vary (H's diagonal entry is zero, e.g. a road class the trips
// never come near) carries no information, and only the penalty would bound its error. NaN
// for all of them when the identified block is not positive definite.
Eigen::VectorXd standard_errors(const Eigen::MatrixXd& information, double l2 = 0);

}  // namespace routepref::maxent
