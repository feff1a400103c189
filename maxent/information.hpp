#pragma once
// The observed information of MaxEnt at its estimate: the Hessian of the summed NLL, i.e. the
// summed covariance of the path features under the model, taken by central differences of
// the exact gradient (forward differences for weights too close to the bound 0 to step below
// it), and the standard errors of theta from its inverse.
#include <Eigen/Core>

#include "maxent/likelihood.hpp"

namespace routepref::maxent {

// H(i, j) = d^2 NLL / d theta_i d theta_j, symmetrised. 2 x (number of features) evaluations.
Eigen::MatrixXd observed_information(const Likelihood& likelihood, const Eigen::VectorXd& theta,
                                     int threads = 0);

// sqrt(diag(H^-1)); NaN everywhere when H is not positive definite (a weight the trips do not
// identify at all).
Eigen::VectorXd standard_errors(const Eigen::MatrixXd& information);

}  // namespace routepref::maxent
