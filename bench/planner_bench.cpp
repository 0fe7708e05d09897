// Planner benchmarks: the exact EDT (FM²'s first wave), one Fast Marching wave (untidy and heap
// queues) and the full FM² plan (EDT + W + second wave + descent) on the same city at three
// resolutions: 70x70x20, 140x140x40, 280x280x80 cells (every length of the city scaled with the
// grid, so that the three are one city sampled ever finer).
//
//   wingman_bench_planner [google benchmark flags]
//   wingman_bench_planner --export DIR   writes DIR/grid<N>_{occupancy,velocity,arrival}.npy and
//                                        DIR/grids.json for bench/peers/skfmm_fm2.py, then exits
//   wingman_bench_planner --accuracy     the untidy queue against the exact heap on the three grids
//                                        (largest and mean relative error of T, path lengths), one
//                                        JSON object
//   wingman_bench_planner --plans G N [QUEUE]
//                                        N full plans on grid G (0, 1, 2) and nothing else: the
//                                        min and median of each phase (for quick A/B runs, and
//                                        for valgrind, where Google Benchmark's timing loop is
//                                        too long)
#include <benchmark/benchmark.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "planner/edt.h"
#include "planner/fm2.h"
#include "planner/maps.h"

namespace wingman::planner {
namespace {

constexpr int kScales[3] = {1, 2, 4};

CityOptions ScaledCity(int s) {
  CityOptions o;
  o.nx *= s;
  o.ny *= s;
  o.nz *= s;
  o.block_min *= s;
  o.block_max *= s;
  o.street_min *= s;
  o.street_max *= s;
  o.height_min *= s;
  o.height_max *= s;
  o.low_min *= s;
  o.low_max *= s;
  return o;
}

Fm2Options ScaledFm2(int s) {
  Fm2Options o;
  o.saturation *= s;
  return o;
}

struct Grid {
  std::shared_ptr<const VoxelMap> map;
  Eigen::Vector3d start, goal;
};

// The city of scale s, and a start and goal at opposite corners in open air (clearance >= 1.5
// saturation), at a third of the height.
const Grid& GetGrid(int s) {
  static std::map<int, Grid> grids;
  auto it = grids.find(s);
  if (it != grids.end()) return it->second;
  Grid g;
  g.map = std::make_shared<const VoxelMap>(GenerateCity(ScaledCity(s), 1));
  const ScalarField c = ClearanceEdt(*g.map);
  const double want = 1.5 * ScaledFm2(s).saturation;
  auto find = [&](int i0, int j0, int di) {
    const int k = g.map->nz() / 3;
    for (int r = 0; r < g.map->nx(); ++r)
      for (int dj = 0; dj <= r; ++dj) {
        const int i = i0 + di * r, j = j0 + di * dj;
        if (g.map->InBounds(i, j, k) && c.At(i, j, k) >= want) return Eigen::Vector3d(i, j, k);
      }
    return Eigen::Vector3d(i0, j0, k);
  };
  g.start = find(2 * s, 2 * s, 1);
  g.goal = find(g.map->nx() - 1 - 2 * s, g.map->ny() - 1 - 2 * s, -1);
  return grids.emplace(s, g).first->second;
}

void Counters(benchmark::State& state, int64_t cells) {
  state.counters["cells"] = static_cast<double>(cells);
  state.counters["ns_per_cell"] = benchmark::Counter(static_cast<double>(cells),
                                                     benchmark::Counter::kIsIterationInvariantRate |
                                                         benchmark::Counter::kInvert);
}

void BM_Edt(benchmark::State& state) {
  const Grid& g = GetGrid(kScales[state.range(0)]);
  for (auto _ : state) benchmark::DoNotOptimize(ClearanceEdt(*g.map));
  Counters(state, g.map->cells());
}

void BM_Fmm(benchmark::State& state, const char* queue) {
  const int s = kScales[state.range(0)];
  const Grid& g = GetGrid(s);
  Fm2Options o = ScaledFm2(s);
  o.marching.queue = queue;
  Fm2Planner planner(o);
  planner.SetMap(g.map);
  // One wave before the timed ones: the first touches (page faults) of the wave's arrays are a
  // cost per planner, not per wave (see BM_Fm2).
  planner.SetGoal(g.goal + Eigen::Vector3d(0, 0, 1));
  bool flip = false;
  for (auto _ : state) {
    // Alternate between two goals so that the cached arrival time is never reused.
    const PlanSummary r = planner.SetGoal(g.goal + Eigen::Vector3d(0, 0, flip ? 1 : 0));
    flip = !flip;
    if (!r.ok()) state.SkipWithError(r.message.c_str());
  }
  Counters(state, g.map->cells());
}

void BM_Fm2(benchmark::State& state, const char* queue) {
  const int s = kScales[state.range(0)];
  const Grid& g = GetGrid(s);
  Fm2Options o = ScaledFm2(s);
  o.marching.queue = queue;
  Fm2Planner planner(o);
  // One plan before the timed ones, as a worker's planner has done: the first plan of a planner
  // also faults in its arrays (about 200 MB on 280x280x80, some 0.2-0.3 s there), which is paid
  // once per planner and grid size, not per plan. On the small grids Google Benchmark's hundreds
  // of iterations hide it; on 280x280x80 one iteration is all that fits in --benchmark_min_time.
  planner.SetMap(g.map);
  planner.Plan(g.start, g.goal);
  for (auto _ : state) {
    planner.SetMap(g.map);  // drops the cached W and T: both waves every iteration
    const PlanResult r = planner.Plan(g.start, g.goal);
    if (!r.summary.ok()) state.SkipWithError(r.summary.message.c_str());
    benchmark::DoNotOptimize(r.path.data());
  }
  Counters(state, g.map->cells());
}

BENCHMARK(BM_Edt)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Fmm, untidy, "untidy")->DenseRange(0, 2)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Fmm, heap, "heap")->DenseRange(0, 2)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Fm2, untidy, "untidy")->DenseRange(0, 2)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Fm2, heap, "heap")->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

// The full plan without the early stop: both waves over the whole grid, as scikit-fmm's.
void BM_Fm2Full(benchmark::State& state) {
  const int s = kScales[state.range(0)];
  const Grid& g = GetGrid(s);
  Fm2Options o = ScaledFm2(s);
  o.stop_at_start = false;
  Fm2Planner planner(o);
  planner.SetMap(g.map);
  planner.Plan(g.start, g.goal);
  for (auto _ : state) {
    planner.SetMap(g.map);
    const PlanResult r = planner.Plan(g.start, g.goal);
    if (!r.summary.ok()) state.SkipWithError(r.summary.message.c_str());
    benchmark::DoNotOptimize(r.path.data());
  }
  Counters(state, g.map->cells());
}
BENCHMARK(BM_Fm2Full)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

// .npy (version 1.0), C order, shape (nz, ny, nx): our storage is x fastest.
void WriteNpy(const std::filesystem::path& path, const char* descr, const void* data, size_t bytes, const VoxelMap& m) {
  std::string header = std::string("{'descr': '") + descr + "', 'fortran_order': False, 'shape': (" +
                       std::to_string(m.nz()) + ", " + std::to_string(m.ny()) + ", " + std::to_string(m.nx()) + "), }";
  const size_t total = 10 + header.size() + 1;
  header.append((64 - total % 64) % 64, ' ');
  header.push_back('\n');
  std::ofstream out(path, std::ios::binary);
  out.write("\x93NUMPY\x01\x00", 8);
  const uint16_t len = static_cast<uint16_t>(header.size());
  out.write(reinterpret_cast<const char*>(&len), 2);
  out << header;
  out.write(static_cast<const char*>(data), static_cast<std::streamsize>(bytes));
}

int Export(const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  nlohmann::json grids = nlohmann::json::array();
  for (int i = 0; i < 3; ++i) {
    const int s = kScales[i];
    const Grid& g = GetGrid(s);
    Fm2Planner planner(ScaledFm2(s));
    planner.SetMap(g.map);
    const PlanSummary r = planner.SetGoal(g.goal);
    if (!r.ok()) {
      std::cerr << "export: " << r.message << "\n";
      return 1;
    }
    std::vector<float> arrival;
    planner.ExportArrival(&arrival);
    for (float& t : arrival)
      if (t == kUnreached) t = -1.0f;
    const std::string name = "grid" + std::to_string(g.map->cells());
    WriteNpy(dir / (name + "_occupancy.npy"), "|u1", g.map->occupancy().data(), g.map->occupancy().size(), *g.map);
    WriteNpy(dir / (name + "_velocity.npy"), "<f4", planner.velocity().data(), planner.velocity().size() * 4, *g.map);
    WriteNpy(dir / (name + "_arrival.npy"), "<f4", arrival.data(), arrival.size() * 4, *g.map);
    grids.push_back({{"name", name},
                     {"cells", g.map->cells()},
                     {"shape", {g.map->nz(), g.map->ny(), g.map->nx()}},
                     {"goal", {g.goal.z(), g.goal.y(), g.goal.x()}},
                     {"start", {g.start.z(), g.start.y(), g.start.x()}},
                     {"saturation", planner.options().saturation},
                     {"min_velocity", planner.options().min_velocity}});
  }
  std::ofstream(dir / "grids.json") << grids.dump(1) << "\n";
  return 0;
}

double PathLength(const Path& p) {
  double l = 0.0;
  for (size_t i = 1; i < p.size(); ++i) l += (p[i] - p[i - 1]).norm();
  return l;
}

// The untidy queue's T and path against the heap's (the exact FMM order) on each grid: relative
// error |T_untidy - T_heap| / T_heap over the cells both reach (T_heap > 0), and path lengths.
int Accuracy() {
  nlohmann::json grids = nlohmann::json::array();
  for (int i = 0; i < 3; ++i) {
    const int s = kScales[i];
    const Grid& g = GetGrid(s);
    std::vector<float> t[2];
    double length[2] = {0.0, 0.0};
    for (int q = 0; q < 2; ++q) {
      Fm2Options o = ScaledFm2(s);
      o.marching.queue = q == 0 ? "untidy" : "heap";
      Fm2Planner planner(o);
      planner.SetMap(g.map);
      const PlanResult r = planner.Plan(g.start, g.goal);
      if (!r.summary.ok()) {
        std::cerr << "accuracy: " << r.summary.message << "\n";
        return 1;
      }
      planner.ExportArrival(&t[q]);
      length[q] = PathLength(r.path);
    }
    double max_rel = 0.0, sum_rel = 0.0, max_abs = 0.0;
    int64_t n = 0;
    for (size_t c = 0; c < t[0].size(); ++c) {
      if (t[0][c] == kUnreached || t[1][c] == kUnreached || !(t[1][c] > 0.0f)) continue;
      const double d = std::abs(static_cast<double>(t[0][c]) - t[1][c]);
      max_abs = std::max(max_abs, d);
      max_rel = std::max(max_rel, d / t[1][c]);
      sum_rel += d / t[1][c];
      ++n;
    }
    grids.push_back({{"cells", g.map->cells()},
                     {"untidy_max_rel_error", max_rel},
                     {"untidy_mean_rel_error", n ? sum_rel / n : 0.0},
                     {"untidy_max_abs_error", max_abs},
                     {"path_length_untidy", length[0]},
                     {"path_length_heap", length[1]},
                     {"path_length_diff", length[0] - length[1]}});
  }
  std::cout << nlohmann::json{{"grids", grids}}.dump() << "\n";
  return 0;
}

int Plans(int grid, int n, const char* queue) {
  const int s = kScales[std::clamp(grid, 0, 2)];
  const Grid& g = GetGrid(s);
  Fm2Options o = ScaledFm2(s);
  o.marching.queue = queue;
  Fm2Planner planner(o);
  std::vector<double> velocity, arrival, path, total;
  for (int i = 0; i < n; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const PlanSummary m = planner.SetMap(g.map);
    const PlanResult r = planner.Plan(g.start, g.goal);
    total.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    if (!m.ok() || !r.summary.ok()) {
      std::cerr << "plans: " << (m.ok() ? r.summary.message : m.message) << "\n";
      return 1;
    }
    velocity.push_back(m.velocity_ms);
    arrival.push_back(r.summary.arrival_ms);
    path.push_back(r.summary.path_ms);
  }
  auto line = [](const char* what, std::vector<double> v) {
    std::sort(v.begin(), v.end());
    std::printf("%-9s min %9.3f  median %9.3f ms\n", what, v.front(), v[v.size() / 2]);
  };
  std::printf("grid %d (%lld cells), %d plans, queue %s\n", grid, static_cast<long long>(g.map->cells()), n, queue);
  line("velocity", velocity);
  line("arrival", arrival);
  line("path", path);
  line("total", total);
  return 0;
}

}  // namespace
}  // namespace wingman::planner

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], "--accuracy") == 0) return wingman::planner::Accuracy();
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::strcmp(argv[i], "--export") == 0) return wingman::planner::Export(argv[i + 1]);
    if (std::strcmp(argv[i], "--plans") == 0 && i + 2 < argc)
      return wingman::planner::Plans(std::atoi(argv[i + 1]), std::atoi(argv[i + 2]), i + 3 < argc ? argv[i + 3] : "untidy");
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
