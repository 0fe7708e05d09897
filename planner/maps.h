// Voxel maps from a spec string (thesis section 6.2: a 3D city of 70 x 70 x 20 cells):
//
//   city:seed=S[,key=value...]   procedural city (CityOptions; keys override them: nx, ny, nz, ...)
//   boxes:FILE.yaml|FILE.json    a list of boxes (docs/map-formats.md)
//   octomap:FILE.bt              an OctoMap binary tree (occupied leaves -> occupied cells)
//   raw:FILE                     Wingman's raw voxel format (docs/map-formats.md)
//
// Malformed specs and files throw MapError, whose message names the file, the place (line, byte
// or box index) and the problem.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "planner/voxel_map.h"

namespace wingman::planner {

class MapError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The procedural city: a grid of blocks separated by streets; each block holds one to four
// buildings (or is a park); building heights vary so that low ones can be overflown.
struct CityOptions {
  int nx = 70, ny = 70, nz = 20;
  double cell_size = 1.0;       // metres per cell
  int block_min = 7, block_max = 13;   // block side, cells
  int street_min = 3, street_max = 5;  // street width, cells
  double split_probability = 0.6;      // chance a block (and each half) is split in two buildings
  double park_probability = 0.08;      // chance a building lot stays empty
  int height_min = 6, height_max = 18; // tall buildings, cells (including the ground layer)
  double low_fraction = 0.3;           // share of low buildings, which can be overflown
  int low_min = 2, low_max = 5;        // low buildings' heights, cells
  bool ground = true;                  // the z = 0 layer is occupied (the ground)

  template <class V>
  void Visit(V& v) {
    v.Field("nx", nx, "city size along x, cells", 8, 2048);
    v.Field("ny", ny, "city size along y, cells", 8, 2048);
    v.Field("nz", nz, "city size along z (up), cells", 4, 1024);
    v.Field("cell_size", cell_size, "metres per cell", 0.01, 100.0);
    v.Field("block_min", block_min, "smallest block side, cells", 2, 256);
    v.Field("block_max", block_max, "largest block side, cells", 2, 256);
    v.Field("street_min", street_min, "narrowest street, cells", 1, 64);
    v.Field("street_max", street_max, "widest street, cells", 1, 64);
    v.Field("split_probability", split_probability, "chance a lot is split into two buildings", 0.0, 1.0);
    v.Field("park_probability", park_probability, "chance a lot stays empty (a park)", 0.0, 1.0);
    v.Field("height_min", height_min, "lowest tall building, cells", 1, 1024);
    v.Field("height_max", height_max, "highest tall building, cells", 1, 1024);
    v.Field("low_fraction", low_fraction, "share of low buildings (can be overflown)", 0.0, 1.0);
    v.Field("low_min", low_min, "lowest low building, cells", 1, 1024);
    v.Field("low_max", low_max, "highest low building, cells", 1, 1024);
    v.Field("ground", ground, "the z = 0 layer is occupied (the ground)");
  }
};

struct MapOptions {
  std::string spec = "city:seed=1";  // see the top of this file
  CityOptions city;                  // defaults for city: specs (the spec's keys override them)

  template <class V>
  void Visit(V& v) {
    v.Field("spec", spec,
            "map: city:seed=S[,nx=..,ny=..,..] | boxes:FILE.yaml|json | octomap:FILE.bt | raw:FILE");
    v.Section("city", city);
  }
};

// Builds the procedural city. Throws MapError on inconsistent options (e.g. block_min > block_max).
VoxelMap GenerateCity(const CityOptions& options, uint64_t seed);

// City styles (`city:seed=S,style=NAME`): presets of CityOptions, applied before the spec's other
// keys, so that training sees many kinds of city:
//   blocks   the default city          dense    small blocks, narrow streets, tall
//   sparse   wide streets, many parks  tall     mostly high-rises
//   low      mostly low buildings      wide     wide streets
//   narrow   narrow streets            open     large open areas
//   towers   isolated thin towers
// and `mixed`, which draws one of them and a size (70x70x20, 100x100x30 or 140x140x40, with
// probabilities 0.45, 0.3, 0.25) from the seed. Building heights scale with the map's height.
const std::vector<std::string>& CityStyleNames();  // the nine styles (without mixed)
// Applies `style` (a name of CityStyleNames() or "mixed") to `city`. Throws MapError naming the
// style for an unknown one.
void ApplyCityStyle(const std::string& style, uint64_t seed, CityOptions* city);

// Loads the map a spec names. Throws MapError.
VoxelMap LoadMap(const std::string& spec, const MapOptions& options = {});
inline VoxelMap LoadMap(const MapOptions& options) { return LoadMap(options.spec, options); }

// The individual loaders (each throws MapError naming the file).
VoxelMap LoadBoxesFile(const std::string& path);
VoxelMap LoadOctomapFile(const std::string& path);
VoxelMap LoadRawFile(const std::string& path);
// Writes the raw format (docs/map-formats.md). Throws MapError when the file cannot be written.
void SaveRawFile(const VoxelMap& map, const std::string& path);

}  // namespace wingman::planner
