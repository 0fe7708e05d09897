// FM²'s floats, bit for bit: the velocity map W, the clearance, the arrival time T and the descent
// on the default city (and the same city at twice the resolution, the planner benchmark's second
// grid) hash to the values the planner gave before the memory and setup work of 2026-12-13
// (session 5). The scenario library and the learning tests depend on these floats (a change in
// the last bits once moved an in-process PPO figure from 0.930 to 0.810), so a faster wave or EDT
// must keep them exactly. A reused planner (another map in between, the old clearance still held
// by a caller) must give the same floats as a fresh one.
#include <gtest/gtest.h>

#include <cstring>

#include "planner/fm2.h"
#include "planner/maps.h"

namespace wingman::planner {
namespace {

// FNV-1a over the bytes of an array.
uint64_t Fnv1a(const void* data, size_t bytes) {
  const auto* b = static_cast<const uint8_t*>(data);
  uint64_t h = 1469598103934665603ull;
  for (size_t i = 0; i < bytes; ++i) {
    h ^= b[i];
    h *= 1099511628211ull;
  }
  return h;
}

CityOptions CityAtScale(int s) {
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

struct Hashes {
  uint64_t clearance = 0, velocity = 0, arrival = 0, path = 0;
};

// The first free cell centre from (i, j, k) down along x.
Eigen::Vector3d FirstFree(const VoxelMap& map, int i, int j, int k) {
  while (i > 0 && map.Occupied(i, j, k)) --i;
  return Eigen::Vector3d(i, j, k);
}

Hashes PlanAndHash(Fm2Planner* planner, const std::shared_ptr<const VoxelMap>& map) {
  Hashes h;
  EXPECT_TRUE(planner->SetMap(map).ok());
  const Eigen::Vector3d goal = FirstFree(*map, map->nx() - 10, map->ny() - 10, map->nz() / 3);
  const Eigen::Vector3d start = FirstFree(*map, 8, 8, map->nz() / 3);
  const PlanResult r = planner->Plan(start, goal);
  EXPECT_TRUE(r.summary.ok()) << r.summary.message;
  std::vector<float> arrival;
  planner->ExportArrival(&arrival);
  h.clearance = Fnv1a(planner->clearance()->values.data(), planner->clearance()->values.size() * sizeof(float));
  h.velocity = Fnv1a(planner->velocity().data(), planner->velocity().size() * sizeof(float));
  h.arrival = Fnv1a(arrival.data(), arrival.size() * sizeof(float));
  h.path = Fnv1a(r.path.data(), r.path.size() * sizeof(r.path[0]));
  return h;
}

void ExpectHashes(const Hashes& h, const Hashes& want) {
  EXPECT_EQ(h.clearance, want.clearance);
  EXPECT_EQ(h.velocity, want.velocity);
  EXPECT_EQ(h.arrival, want.arrival);
  EXPECT_EQ(h.path, want.path);
}

void PrintHashes(const char* what, const Hashes& h) {
  std::printf("%s: clearance 0x%016llxull velocity 0x%016llxull arrival 0x%016llxull path 0x%016llxull\n", what,
              static_cast<unsigned long long>(h.clearance), static_cast<unsigned long long>(h.velocity),
              static_cast<unsigned long long>(h.arrival), static_cast<unsigned long long>(h.path));
}

// Computed by the planner of commit 1bc4709 (before this test existed).
const Hashes kDefaultCity = {0x45062ed8238600a3ull, 0xf99c083db3e3b51eull, 0xb65d4e93452ebb33ull, 0xbb263c5ccb4b8c12ull};
const Hashes kCityTwiceAsFine = {0xbdac221e0936dc7cull, 0x6a010330e51ba42full, 0x4e431f2c1a7599b1ull, 0x1e54144d5519d2dcull};

TEST(Fm2Golden, DefaultCityIsBitIdentical) {
  Fm2Planner planner;
  const Hashes h = PlanAndHash(&planner, std::make_shared<const VoxelMap>(GenerateCity(CityAtScale(1), 1)));
  PrintHashes("default city", h);
  ExpectHashes(h, kDefaultCity);
}

TEST(Fm2Golden, CityTwiceAsFineIsBitIdentical) {
  Fm2Options o;
  o.saturation *= 2;
  Fm2Planner planner(o);
  const Hashes h = PlanAndHash(&planner, std::make_shared<const VoxelMap>(GenerateCity(CityAtScale(2), 1)));
  PrintHashes("city at scale 2", h);
  ExpectHashes(h, kCityTwiceAsFine);
}

TEST(Fm2Golden, AReusedPlannerGivesTheSameFloats) {
  auto city = std::make_shared<const VoxelMap>(GenerateCity(CityAtScale(1), 1));
  auto other = std::make_shared<const VoxelMap>(GenerateCity(CityAtScale(1), 7));
  auto fine = std::make_shared<const VoxelMap>(GenerateCity(CityAtScale(2), 1));
  Fm2Planner planner;
  ExpectHashes(PlanAndHash(&planner, city), kDefaultCity);
  // A caller keeps the first map's clearance while the planner moves on to other maps.
  const std::shared_ptr<const ScalarField> held = planner.clearance();
  const std::vector<float> held_copy = held->values;
  Fm2Planner fresh;
  const Hashes other_fresh = PlanAndHash(&fresh, other);
  const Hashes other_reused = PlanAndHash(&planner, other);
  EXPECT_EQ(other_reused.clearance, other_fresh.clearance);
  EXPECT_EQ(other_reused.velocity, other_fresh.velocity);
  EXPECT_EQ(other_reused.arrival, other_fresh.arrival);
  EXPECT_EQ(other_reused.path, other_fresh.path);
  EXPECT_TRUE(held->values == held_copy);
  PlanAndHash(&planner, fine);  // another grid size in between (saturation 4: not the golden one)
  ExpectHashes(PlanAndHash(&planner, city), kDefaultCity);
  ExpectHashes(PlanAndHash(&planner, city), kDefaultCity);  // the same map twice in a row
  EXPECT_TRUE(held->values == held_copy);
}

}  // namespace
}  // namespace wingman::planner
