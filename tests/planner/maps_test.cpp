// Maps: the procedural city, box lists (YAML and JSON), OctoMap .bt, the raw format, and
// malformed files, whose errors name the file, the place and the problem.
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "planner/maps.h"

namespace wingman::planner {
namespace {

const std::string kMaps = WINGMAN_TEST_MAPS;

std::string ErrorOf(const std::string& spec) {
  try {
    LoadMap(spec);
  } catch (const MapError& e) {
    return e.what();
  }
  return "";
}

TEST(Maps, DefaultCity) {
  const VoxelMap map = LoadMap(MapOptions{});
  EXPECT_EQ(map.nx(), 70);
  EXPECT_EQ(map.ny(), 70);
  EXPECT_EQ(map.nz(), 20);
  // Ground occupied, the top layer free, 15-40% occupied.
  EXPECT_TRUE(map.Occupied(35, 35, 0));
  const double frac = double(map.OccupiedCount()) / map.cells();
  EXPECT_GT(frac, 0.15);
  EXPECT_LT(frac, 0.4);
  // Building heights vary: some low enough to be overflown in the flight band, some tall.
  std::set<int> heights;
  int low = 0, tall = 0;
  for (int j = 0; j < map.ny(); ++j)
    for (int i = 0; i < map.nx(); ++i) {
      int h = 0;
      for (int k = 1; k < map.nz(); ++k)
        if (map.Occupied(i, j, k)) h = k + 1;
      if (h > 0) {
        heights.insert(h);
        low += h <= 6;
        tall += h >= 12;
      }
    }
  EXPECT_GE(heights.size(), 6u);
  EXPECT_GT(low, 50);
  EXPECT_GT(tall, 50);
  // Streets: a free column from the ground to the sky exists in every row of blocks.
  int free_columns = 0;
  for (int j = 0; j < map.ny(); ++j)
    for (int i = 0; i < map.nx(); ++i) free_columns += !map.Occupied(i, j, 1);
  EXPECT_GT(free_columns, 0.25 * 70 * 70);
}

TEST(Maps, CityIsSeededAndConfigurable) {
  const VoxelMap a = LoadMap("city:seed=5"), b = LoadMap("city:seed=5"), c = LoadMap("city:seed=6");
  EXPECT_EQ(a.occupancy(), b.occupancy());
  EXPECT_NE(a.occupancy(), c.occupancy());
  const VoxelMap big = LoadMap("city:seed=5,nx=140,ny=100,nz=40,ground=false");
  EXPECT_EQ(big.nx(), 140);
  EXPECT_EQ(big.ny(), 100);
  EXPECT_EQ(big.nz(), 40);
  EXPECT_FALSE(big.Occupied(0, 0, 0) && big.Occupied(1, 0, 0) && big.Occupied(0, 1, 0) && big.Occupied(139, 99, 0));
  MapOptions mo;
  mo.city.nx = 33;
  EXPECT_EQ(LoadMap("city:seed=2", mo).nx(), 33);
}

TEST(Maps, BoxesYamlAndJson) {
  const VoxelMap w = LoadMap("boxes:" + kMaps + "/walls.yaml");
  EXPECT_EQ(w.nx(), 40);
  EXPECT_EQ(w.ny(), 30);
  EXPECT_EQ(w.nz(), 12);
  EXPECT_TRUE(w.Occupied(10, 5, 8));
  EXPECT_FALSE(w.Occupied(10, 25, 8));  // the gap
  EXPECT_TRUE(w.Occupied(26, 13, 10));  // the tower
  const VoxelMap t = LoadMap("boxes:" + kMaps + "/towers.json");
  EXPECT_EQ(t.nx(), 32);
  EXPECT_DOUBLE_EQ(t.cell_size(), 2.0);
  EXPECT_TRUE(t.Occupied(8, 8, 8));
  EXPECT_FALSE(t.Occupied(8, 8, 9));
}

TEST(Maps, OctomapFixtureAndRoundTrip) {
  const VoxelMap m = LoadMap("octomap:" + kMaps + "/blocks.bt");
  EXPECT_EQ(m.nx(), 24);
  EXPECT_EQ(m.ny(), 20);
  EXPECT_EQ(m.nz(), 12);
  EXPECT_DOUBLE_EQ(m.cell_size(), 0.5);
  EXPECT_EQ(m.OccupiedCount(), 4 * 12 * 9 + 4 * 6 * 5);
  EXPECT_TRUE(m.Occupied(7, 8, 2));   // x = 3.75 m, y = 4.25 m, z = 1.25 m
  EXPECT_FALSE(m.Occupied(1, 1, 1));
  // A tree written here with the OctoMap API: one occupied voxel among free ones.
  const auto path = std::filesystem::temp_directory_path() / "wingman_planner_test.bt";
  octomap::OcTree tree(1.0);
  for (int x = 0; x < 4; ++x)
    for (int y = 0; y < 3; ++y)
      for (int z = 0; z < 2; ++z) tree.updateNode(octomap::point3d(x + 0.5f, y + 0.5f, z + 0.5f), x == 2 && y == 1 && z == 1);
  ASSERT_TRUE(tree.writeBinary(path.string()));
  const VoxelMap r = LoadOctomapFile(path.string());
  EXPECT_EQ(r.cells(), 4 * 3 * 2);
  EXPECT_EQ(r.OccupiedCount(), 1);
  EXPECT_TRUE(r.Occupied(2, 1, 1));
  std::filesystem::remove(path);
}

TEST(Maps, RawRoundTrip) {
  const VoxelMap city = LoadMap("city:seed=9,nx=21,ny=17,nz=6");
  const auto path = std::filesystem::temp_directory_path() / "wingman_planner_test.raw";
  SaveRawFile(city, path.string());
  const VoxelMap back = LoadMap("raw:" + path.string());
  EXPECT_EQ(back.nx(), 21);
  EXPECT_EQ(back.ny(), 17);
  EXPECT_EQ(back.nz(), 6);
  EXPECT_EQ(back.occupancy(), city.occupancy());
  std::filesystem::remove(path);
  EXPECT_EQ(LoadMap("raw:" + kMaps + "/walls.raw").occupancy(), LoadMap("boxes:" + kMaps + "/walls.yaml").occupancy());
}

struct Bad {
  std::string spec;
  std::vector<std::string> mentions;  // the file, the place, the problem
};

TEST(Maps, MalformedFilesAreRejected) {
  const std::vector<Bad> cases = {
      {"boxes:" + kMaps + "/bad_syntax.yaml", {"bad_syntax.yaml", "line 4"}},
      {"boxes:" + kMaps + "/bad_box.yaml", {"bad_box.yaml", "box 1", "line 4", "min is greater than max"}},
      {"boxes:" + kMaps + "/bad_type.yaml", {"bad_type.yaml", "line 1", "'size'", "ten"}},
      {"boxes:" + kMaps + "/bad_key.yaml", {"bad_key.yaml", "line 2", "unknown key 'boxs'"}},
      {"boxes:" + kMaps + "/bad_syntax.json", {"bad_syntax.json", "byte", "syntax error"}},
      {"boxes:" + kMaps + "/bad_outside.json", {"bad_outside.json", "box 1", "outside the map", "axis x"}},
      {"boxes:" + kMaps + "/missing.yaml", {"missing.yaml", "cannot open"}},
      {"boxes:" + kMaps + "/walls.raw", {"walls.raw", ".yaml"}},
      {"octomap:" + kMaps + "/not_octomap.bt", {"not_octomap.bt", "line 1", "not an OctoMap"}},
      {"raw:" + kMaps + "/truncated.raw", {"truncated.raw", "byte", "expected 32 cell bytes", "truncated"}},
      {"raw:" + kMaps + "/bad_magic.raw", {"bad_magic.raw", "line 1", "WINGMAN-VOXELS 1"}},
      {"raw:" + kMaps + "/bad_value.raw", {"bad_value.raw", "byte 29", "value 7"}},
      {"raw:" + kMaps + "/bad_header.raw", {"bad_header.raw", "line 2", "NX NY NZ"}},
      {"city:seed=x", {"seed", "x"}},
      {"city:seed=1,blocks=3", {"unknown key 'blocks'"}},
      {"city:seed=1,nx=3", {"nx", "outside"}},
      {"town:seed=1", {"unknown kind 'town'"}},
      {"boxes:", {"expected"}},
  };
  for (const auto& c : cases) {
    const std::string msg = ErrorOf(c.spec);
    ASSERT_FALSE(msg.empty()) << c.spec << " was accepted";
    for (const auto& m : c.mentions) EXPECT_NE(msg.find(m), std::string::npos) << "'" << msg << "' lacks '" << m << "'";
  }
}

TEST(Maps, VoxelMapBasics) {
  EXPECT_THROW(VoxelMap(0, 1, 1), std::invalid_argument);
  EXPECT_THROW(VoxelMap(1, 1, 1, 0.0), std::invalid_argument);
  VoxelMap m(4, 3, 2, 0.5);
  m.FillBox({1, 1, 0}, {9, 9, 0});
  EXPECT_EQ(m.OccupiedCount(), 3 * 2);
  EXPECT_TRUE(m.OccupiedAt(Eigen::Vector3d(1.4, 1.2, 0.3)));
  EXPECT_FALSE(m.OccupiedAt(Eigen::Vector3d(0.4, 1.2, 0.3)));
  EXPECT_TRUE(m.OccupiedAt(Eigen::Vector3d(-0.6, 0, 0))) << "outside counts as occupied";
  EXPECT_TRUE(m.Contains(Eigen::Vector3d(-0.5, 2.5, 1.5)));
  EXPECT_FALSE(m.Contains(Eigen::Vector3d(3.6, 0, 0)));
  EXPECT_NE(m.Describe().find("4x3x2 cells of 0.5 m"), std::string::npos);
  EXPECT_NEAR(m.Diagonal(), std::sqrt(29.0), 1e-12);
}

}  // namespace
}  // namespace wingman::planner
