#include "planner/smoother.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <chrono>

#include "planner/path.h"
#include "planner/smoother_costs.h"

namespace wingman::planner {

bool SmootherOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(spacing > 0.0)) return fail("spacing must be > 0");
  if (!(smoothness_weight >= 0.0 && fidelity_weight >= 0.0 && clearance_weight >= 0.0)) {
    return fail("weights must be >= 0");
  }
  if (smoothness_weight == 0.0 && fidelity_weight == 0.0 && clearance_weight == 0.0) {
    return fail("at least one weight must be > 0");
  }
  if (!(safety_margin >= 0.0)) return fail("safety_margin must be >= 0");
  if (max_iterations < 1) return fail("max_iterations must be >= 1");
  if (max_retries < 0) return fail("max_retries must be >= 0");
  return true;
}

const char* ToString(SmoothStatus status) {
  switch (status) {
    case SmoothStatus::kConverged: return "converged";
    case SmoothStatus::kNoConvergence: return "no-convergence";
    case SmoothStatus::kFellBack: return "fell-back";
    case SmoothStatus::kInvalidOptions: return "invalid-options";
    case SmoothStatus::kInvalidInput: return "invalid-input";
    case SmoothStatus::kFailure: return "failure";
  }
  return "unknown";
}

SmoothResult SmoothPath(const Path& raw, const ScalarField& clearance, const SmootherOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  SmoothResult result;
  SmoothSummary& s = result.summary;
  std::string why;
  if (!options.IsValid(&why)) {
    s.status = SmoothStatus::kInvalidOptions;
    s.message = "invalid smoother options: " + why;
    return result;
  }
  if (raw.size() < 2) {
    s.status = SmoothStatus::kInvalidInput;
    s.message = "a path needs at least two points";
    return result;
  }
  const Path ref = Resample(raw, options.spacing);
  s.curvature_raw = SummedSquaredCurvature(ref);
  s.min_clearance_raw = MinClearance(clearance, ref);
  result.path = ref;
  if (ref.size() < 3) {
    s.status = SmoothStatus::kConverged;
    s.message = "nothing to smooth (two points)";
    s.curvature_smoothed = s.curvature_raw;
    s.min_clearance = s.min_clearance_raw;
    return result;
  }
  // The smoothed path may not come closer to the obstacles than both the margin and the raw path.
  const double required = std::min(options.safety_margin, s.min_clearance_raw) - 0.05;
  double clearance_weight = options.clearance_weight;
  const int n = static_cast<int>(ref.size());
  // Resolution-independent weights: the second difference scales with spacing^2.
  const double h = Length(ref) / (n - 1);
  const double ws = options.smoothness_weight / std::max(h * h, 1e-9);
  for (int attempt = 0; attempt <= options.max_retries; ++attempt) {
    std::vector<Eigen::Vector3d> x(ref.begin(), ref.end());
    ceres::Problem problem;
    for (int i = 0; i < n; ++i) problem.AddParameterBlock(x[i].data(), 3);
    if (ws > 0) {
      for (int i = 1; i + 1 < n; ++i) {
        problem.AddResidualBlock(new ceres::AutoDiffCostFunction<SmoothnessCost, 3, 3, 3, 3>(new SmoothnessCost(ws)),
                                 nullptr, x[i - 1].data(), x[i].data(), x[i + 1].data());
      }
    }
    for (int i = 1; i + 1 < n; ++i) {
      if (options.fidelity_weight > 0) {
        problem.AddResidualBlock(new ceres::AutoDiffCostFunction<FidelityCost, 3, 3>(
                                     new FidelityCost(ref[i], options.fidelity_weight)),
                                 nullptr, x[i].data());
      }
      if (clearance_weight > 0) {
        problem.AddResidualBlock(new ceres::AutoDiffCostFunction<ClearanceCost, 1, 3>(
                                     new ClearanceCost(&clearance, options.safety_margin, clearance_weight)),
                                 nullptr, x[i].data());
      }
    }
    problem.SetParameterBlockConstant(x.front().data());
    problem.SetParameterBlockConstant(x.back().data());
    ceres::Solver::Options so;
    so.max_num_iterations = options.max_iterations;
    so.linear_solver_type = ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::EIGEN_SPARSE) ||
                                    ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::SUITE_SPARSE)
                                ? ceres::SPARSE_NORMAL_CHOLESKY
                                : ceres::DENSE_QR;
    so.num_threads = 1;
    so.logging_type = ceres::SILENT;
    so.minimizer_progress_to_stdout = false;
    ceres::Solver::Summary cs;
    ceres::Solve(so, &problem, &cs);
    ++s.solves;
    s.iterations += static_cast<int>(cs.iterations.size());
    if (attempt == 0) s.initial_cost = cs.initial_cost;
    s.final_cost = cs.final_cost;
    if (cs.termination_type == ceres::FAILURE || cs.termination_type == ceres::USER_FAILURE) {
      s.status = SmoothStatus::kFailure;
      s.message = "Ceres failed: " + cs.message;
      result.path = ref;
      break;
    }
    Path smoothed(x.begin(), x.end());
    const double minc = MinClearance(clearance, smoothed);
    if (minc >= required) {
      result.path = std::move(smoothed);
      s.status = cs.termination_type == ceres::CONVERGENCE ? SmoothStatus::kConverged : SmoothStatus::kNoConvergence;
      s.message = std::string(ceres::TerminationTypeToString(cs.termination_type)) + ": " + cs.message;
      break;
    }
    clearance_weight = std::max(clearance_weight, 1.0) * 4.0;
    s.status = SmoothStatus::kFellBack;
    s.message = "the smoothed path came within " + std::to_string(minc) + " cells of an obstacle (required " +
                std::to_string(required) + ") after " + std::to_string(attempt + 1) +
                " solves; returned the FM² path";
    result.path = ref;
  }
  s.curvature_smoothed = SummedSquaredCurvature(result.path);
  s.min_clearance = MinClearance(clearance, result.path);
  s.solve_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace wingman::planner
