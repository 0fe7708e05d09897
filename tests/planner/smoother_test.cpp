// Ceres smoothing: cost functors against ceres::GradientChecker; smoothing reduces the summed
// squared curvature by at least half, keeps the clearance above the margin, keeps the end points.
#include <ceres/ceres.h>
#include <ceres/gradient_checker.h>
#include <gtest/gtest.h>

#include "planner/edt.h"
#include "planner/fm2.h"
#include "planner/maps.h"
#include "planner/path.h"
#include "planner/random.h"
#include "planner/smoother.h"
#include "planner/smoother_costs.h"

namespace wingman::planner {
namespace {

const std::string kMaps = WINGMAN_TEST_MAPS;

// ProbeResults holds Eigen matrices, whose alignment differs between this -march=native build and
// Debian's Ceres; so no results are asked for (Probe allows nullptr) and failures are explained
// by comparing one Jacobian ourselves.
// The checker differentiates with Ridders' method, whose first steps are ~30% of |x| by default;
// the clearance is trilinear per cell, so the steps are kept well inside one cell.
void ExpectGradientsOk(const ceres::CostFunction* cost, std::vector<const double*> params) {
  ceres::NumericDiffOptions nd;
  nd.ridders_relative_initial_step_size = 5e-5;
  ceres::GradientChecker checker(cost, static_cast<const std::vector<const ceres::Manifold*>*>(nullptr), nd);
  EXPECT_TRUE(checker.Probe(params.data(), 1e-6, nullptr)) << "Jacobian differs from central differences at ("
                                                         << params[0][0] << ", " << params[0][1] << ", " << params[0][2] << ")";
}

TEST(SmootherCosts, GradientCheck) {
  const double a[3] = {1.2, 3.4, 5.1}, b[3] = {2.3, 3.9, 5.7}, c[3] = {3.1, 4.8, 5.3};
  auto* smooth = new ceres::AutoDiffCostFunction<SmoothnessCost, 3, 3, 3, 3>(new SmoothnessCost(1.7));
  ExpectGradientsOk(smooth, {a, b, c});
  delete smooth;
  auto* fid = new ceres::AutoDiffCostFunction<FidelityCost, 3, 3>(new FidelityCost(Eigen::Vector3d(0.5, 1, 2), 0.3));
  ExpectGradientsOk(fid, {a});
  delete fid;
  // Clearance: a city's field, at points inside cells (the trilinear interpolant is smooth there)
  // where the hinge is active.
  const VoxelMap map = GenerateCity(CityOptions{}, 1);
  const ScalarField field = ClearanceEdt(map);
  auto* clear = new ceres::AutoDiffCostFunction<ClearanceCost, 1, 3>(new ClearanceCost(&field, 3.0, 2.0));
  Rng rng(4);
  int active = 0;
  for (int n = 0; n < 400 && active < 20; ++n) {
    const double p[3] = {rng.Int(1, 67) + rng.Uniform(0.2, 0.8), rng.Int(1, 67) + rng.Uniform(0.2, 0.8),
                         rng.Int(1, 17) + rng.Uniform(0.2, 0.8)};
    const double d = field.Interpolate(Eigen::Vector3d(p[0], p[1], p[2]));
    if (d > 2.8 || d < 0.2) continue;
    ++active;
    // The templated interpolation equals ScalarField::Interpolate.
    double r;
    const double* ps[1] = {p};
    clear->Evaluate(ps, &r, nullptr);
    EXPECT_NEAR(r, 2.0 * (3.0 - d), 1e-9);
    ExpectGradientsOk(clear, {p});
  }
  EXPECT_GE(active, 10);
  delete clear;
}

struct Planned {
  std::shared_ptr<const VoxelMap> map;
  std::shared_ptr<const ScalarField> clearance;
  std::vector<Path> paths;
};

Planned PlanRandom(const std::string& spec, uint64_t seed, int count) {
  Planned out;
  out.map = std::make_shared<const VoxelMap>(LoadMap(spec));
  Fm2Planner planner;
  EXPECT_TRUE(planner.SetMap(out.map).ok());
  out.clearance = planner.clearance();
  Rng rng(seed);
  while (static_cast<int>(out.paths.size()) < count) {
    auto pick = [&] {
      while (true) {
        const int i = rng.Int(0, out.map->nx() - 1), j = rng.Int(0, out.map->ny() - 1), k = rng.Int(0, out.map->nz() - 1);
        if (out.clearance->At(i, j, k) >= 2.0) return Eigen::Vector3d(i, j, k);
      }
    };
    const Eigen::Vector3d s = pick(), g = pick();
    if ((s - g).norm() < 15) continue;
    const PlanResult r = planner.Plan(s, g);
    if (r.summary.ok()) out.paths.push_back(r.path);
  }
  return out;
}

TEST(Smoother, HalvesCurvatureKeepsClearanceAndEndPoints) {
  for (const std::string& spec : {std::string("city:seed=1"), "boxes:" + kMaps + "/walls.yaml"}) {
    SCOPED_TRACE(spec);
    const Planned p = PlanRandom(spec, 11, 15);
    SmootherOptions o;
    for (const Path& raw : p.paths) {
      const SmoothResult s = SmoothPath(raw, *p.clearance, o);
      ASSERT_TRUE(s.summary.ok()) << s.summary.message;
      EXPECT_EQ(s.path.front(), raw.front());
      EXPECT_EQ(s.path.back(), raw.back());
      EXPECT_TRUE(CollisionFree(*p.map, s.path, 0.05));
      const double margin = std::min(o.safety_margin, s.summary.min_clearance_raw);
      EXPECT_GE(MinClearance(*p.clearance, s.path, 0.05), margin - 0.1);
      EXPECT_NEAR(s.summary.curvature_raw, SummedSquaredCurvature(Resample(raw, o.spacing)), 1e-9);
      EXPECT_NEAR(s.summary.curvature_smoothed, SummedSquaredCurvature(s.path), 1e-9);
      if (s.summary.curvature_raw > 1e-3 && s.summary.status != SmoothStatus::kFellBack) {
        EXPECT_LE(s.summary.curvature_smoothed, 0.5 * s.summary.curvature_raw)
            << "raw " << s.summary.curvature_raw << " smoothed " << s.summary.curvature_smoothed;
      }
      EXPECT_NE(s.summary.status, SmoothStatus::kFellBack) << s.summary.message;
      // Points stay about `spacing` apart.
      for (size_t i = 1; i < s.path.size(); ++i) EXPECT_LT((s.path[i] - s.path[i - 1]).norm(), 2.0 * o.spacing);
    }
  }
}

TEST(Smoother, ClearancePenaltyPushesAwayFromObstacles) {
  // A straight path grazing a wall: the clearance term moves it out to the margin.
  VoxelMap map(30, 12, 5);
  map.FillBox({0, 0, 0}, {29, 4, 4});
  const ScalarField field = ClearanceEdt(map);
  Path raw;
  for (int i = 0; i <= 29; ++i) raw.push_back(Eigen::Vector3d(i, 5.5 + (i == 0 || i == 29 ? 2.0 : 0.0), 2));
  SmootherOptions o;
  o.safety_margin = 2.5;
  o.fidelity_weight = 0.01;
  const SmoothResult s = SmoothPath(raw, field, o);
  ASSERT_TRUE(s.summary.ok()) << s.summary.message;
  EXPECT_LT(s.summary.min_clearance_raw, 2.0);
  // The interior points move out to ~ the margin (the end points are fixed at clearance 4).
  for (size_t i = 5; i + 5 < s.path.size(); ++i) EXPECT_GT(field.Interpolate(s.path[i]), 2.2) << i;
}

TEST(Smoother, OptionsAndInputs) {
  SmootherOptions bad;
  bad.spacing = -1;
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("spacing"), std::string::npos);
  ScalarField f;
  f.nx = f.ny = f.nz = 2;
  f.values.assign(8, 5.0f);
  EXPECT_EQ(SmoothPath({Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones()}, f, bad).summary.status,
            SmoothStatus::kInvalidOptions);
  EXPECT_EQ(SmoothPath({Eigen::Vector3d::Zero()}, f).summary.status, SmoothStatus::kInvalidInput);
  const SmoothResult two = SmoothPath({Eigen::Vector3d::Zero(), Eigen::Vector3d(0.5, 0, 0)}, f);
  EXPECT_TRUE(two.summary.ok());
  EXPECT_EQ(two.path.size(), 2u);
}

}  // namespace
}  // namespace wingman::planner
