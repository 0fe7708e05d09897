// Ceres smoothing of an FM² path: a least-squares problem over the path's points of
//   smoothness  (second differences, SmoothnessCost),
//   clearance   (a hinge penalty where the interpolated clearance falls below a safety margin),
//   fidelity    (to the FM² path),
// with the end points fixed. The result's summary is like ceres::Solver::Summary: a termination
// status and a message. If the solution would come closer to obstacles than the raw path and the
// margin allow, the clearance weight is raised and the problem solved again; if that still fails,
// the (resampled) raw path is returned with status kFellBack, so the result is never less safe.
#pragma once

#include <string>

#include "planner/scenario.h"

namespace wingman::planner {

struct SmootherOptions {
  double spacing = 1.0;             // the path is resampled to points this far apart (cells)
  double smoothness_weight = 1.0;
  double fidelity_weight = 0.03;
  double clearance_weight = 5.0;
  double safety_margin = 1.5;       // cells from the nearest obstacle cell centre
  int max_iterations = 100;
  int max_retries = 3;              // clearance weight x4 each retry

  template <class V>
  void Visit(V& v) {
    v.Field("spacing", spacing, "resample the FM² path to this point spacing before smoothing (cells)", 0.05, 10.0);
    v.Field("smoothness_weight", smoothness_weight, "weight of the second-difference residuals", 0.0, 1e6);
    v.Field("fidelity_weight", fidelity_weight, "weight of the residuals to the FM² path", 0.0, 1e6);
    v.Field("clearance_weight", clearance_weight, "weight of the clearance hinge residuals", 0.0, 1e6);
    v.Field("safety_margin", safety_margin, "clearance below which the penalty applies (cells)", 0.0, 100.0);
    v.Field("max_iterations", max_iterations, "Ceres iterations per solve", 1, 100000);
    v.Field("max_retries", max_retries, "re-solves with a stronger clearance weight", 0, 20);
  }
  bool IsValid(std::string* why) const;
};

enum class SmoothStatus { kConverged, kNoConvergence, kFellBack, kInvalidOptions, kInvalidInput, kFailure };
const char* ToString(SmoothStatus status);

struct SmoothSummary {
  SmoothStatus status = SmoothStatus::kInvalidInput;
  std::string message;           // includes Ceres' termination message
  int iterations = 0;
  int solves = 0;
  double initial_cost = 0.0, final_cost = 0.0;
  double curvature_raw = 0.0;    // summed squared curvature of the resampled raw path
  double curvature_smoothed = 0.0;
  double min_clearance_raw = 0.0, min_clearance = 0.0;
  double solve_ms = 0.0;
  // The returned path is usable (smoothed, or the raw fallback).
  bool ok() const { return status == SmoothStatus::kConverged || status == SmoothStatus::kNoConvergence || status == SmoothStatus::kFellBack; }
};

struct SmoothResult {
  SmoothSummary summary;
  Path path;
};

SmoothResult SmoothPath(const Path& raw, const ScalarField& clearance, const SmootherOptions& options = {});

}  // namespace wingman::planner
