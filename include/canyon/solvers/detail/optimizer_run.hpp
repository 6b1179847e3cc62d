// SPDX-License-Identifier: MIT
#pragma once
/// \file optimizer_run.hpp
/// The state that the steps of one Optimizer::optimize call share (solvers/optimizer.hpp).

#include <string>

namespace canyon::detail {

/// State of one Optimizer::optimize call that its steps share.
struct OptimizerRun {
  bool lm = true;                       ///< Levenberg-Marquardt (else Gauss-Newton)
  double cost = 0.0;                    ///< F at the current estimate
  double lambda = 0.0, nu = 2.0;        ///< LM damping and its growth factor
  bool nonfinite_since_accept = false;  ///< a trial since the last accepted step was not finite
  std::string nonfinite_detail;         ///< what the last non-finite trial met
};

/// The trial point x + δ of one iteration (the point itself is in the optimiser's buffer).
struct TrialStep {
  double norm = 0.0;                    ///< ‖δ‖
  double x2 = 0.0;                      ///< ‖x‖² over the solved columns
  double xmax = 0.0, xmax_value = 0.0;  ///< largest |x + δ| component and its value
  int xmax_col = -1;                    ///< its column
  bool finite = false;                  ///< solved, and every δ_j finite
};

}  // namespace canyon::detail
