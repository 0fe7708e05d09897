#include "planner/maps.h"

#include <nlohmann/json.hpp>
#include <octomap/OcTree.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

#include "planner/random.h"

namespace wingman::planner {
namespace {

// ---- city ------------------------------------------------------------------------------------

// Splits [0, n) into alternating street / block intervals; returns the blocks.
std::vector<std::pair<int, int>> Blocks(int n, const CityOptions& o, Rng& rng) {
  std::vector<std::pair<int, int>> blocks;
  int x = rng.Int(o.street_min, o.street_max) / 2 + 1;  // a half street at the border
  while (x < n) {
    const int w = rng.Int(o.block_min, o.block_max);
    const int end = std::min(x + w, n) - 1;
    if (end - x + 1 >= std::max(2, o.block_min / 2)) blocks.push_back({x, end});
    x = end + 1 + rng.Int(o.street_min, o.street_max);
  }
  return blocks;
}

struct Lot {
  int x0, x1, y0, y1;
};

void SplitLot(const Lot& lot, int depth, const CityOptions& o, Rng& rng, std::vector<Lot>* out) {
  const int wx = lot.x1 - lot.x0 + 1, wy = lot.y1 - lot.y0 + 1;
  if (depth < 2 && std::max(wx, wy) >= 6 && rng.Bernoulli(o.split_probability)) {
    if (wx >= wy) {
      const int cut = lot.x0 + rng.Int(wx / 3, wx - wx / 3 - 1);
      SplitLot({lot.x0, cut, lot.y0, lot.y1}, depth + 1, o, rng, out);
      SplitLot({cut + 1, lot.x1, lot.y0, lot.y1}, depth + 1, o, rng, out);
    } else {
      const int cut = lot.y0 + rng.Int(wy / 3, wy - wy / 3 - 1);
      SplitLot({lot.x0, lot.x1, lot.y0, cut}, depth + 1, o, rng, out);
      SplitLot({lot.x0, lot.x1, cut + 1, lot.y1}, depth + 1, o, rng, out);
    }
    return;
  }
  out->push_back(lot);
}

// Sets CityOptions fields by name from text (the keys of a city: spec).
class KeySetter {
 public:
  KeySetter(const std::string& key, const std::string& value) : key_(key), value_(value) {}
  bool found() const { return found_; }
  template <class T>
  void Field(const char* name, T& field, const char*, double lo = -1e300, double hi = 1e300) {
    if (key_ != name) return;
    found_ = true;
    std::istringstream is(value_);
    T parsed{};
    if constexpr (std::is_same_v<T, bool>) {
      if (value_ == "true" || value_ == "1") parsed = true;
      else if (value_ == "false" || value_ == "0") parsed = false;
      else throw MapError("city spec: key '" + key_ + "': '" + value_ + "' is not true or false");
    } else {
      is >> parsed;
      if (!is || !is.eof()) throw MapError("city spec: key '" + key_ + "': '" + value_ + "' is not a number");
      if (static_cast<double>(parsed) < lo || static_cast<double>(parsed) > hi) {
        throw MapError("city spec: key '" + key_ + "': " + value_ + " is outside [" +
                       std::to_string(lo) + ", " + std::to_string(hi) + "]");
      }
    }
    field = parsed;
  }
  void Choice(const char*, std::string&, const char*, const std::vector<std::string>&) {}
  template <class S>
  void Section(const char*, S&) {}

 private:
  std::string key_, value_;
  bool found_ = false;
};

VoxelMap CitySpec(const std::string& args, const MapOptions& options) {
  CityOptions city = options.city;
  uint64_t seed = 1;
  std::string style;
  std::vector<std::pair<std::string, std::string>> keys;
  std::stringstream ss(args);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    const auto eq = item.find('=');
    if (eq == std::string::npos) throw MapError("city spec: '" + item + "' is not key=value");
    const std::string key = item.substr(0, eq), value = item.substr(eq + 1);
    if (key == "seed") {
      char* end = nullptr;
      seed = std::strtoull(value.c_str(), &end, 10);
      if (value.empty() || *end != '\0' || value[0] == '-') {
        throw MapError("city spec: seed '" + value + "' is not a non-negative integer");
      }
    } else if (key == "style") {
      style = value;
    } else {
      keys.emplace_back(key, value);
    }
  }
  const auto apply_keys = [&] {
    for (const auto& [key, value] : keys) {
      KeySetter setter(key, value);
      city.Visit(setter);
      if (!setter.found()) throw MapError("city spec: unknown key '" + key + "'");
    }
  };
  apply_keys();  // the size first: the style scales its heights to it
  if (!style.empty()) {
    ApplyCityStyle(style, seed, &city);
    apply_keys();  // the spec's own keys override the style
  }
  return GenerateCity(city, seed);
}

std::string ReadFile(const std::string& path, bool binary = false) {
  std::ifstream in(path, binary ? std::ios::binary : std::ios::in);
  if (!in) throw MapError(path + ": cannot open the file: " + std::strerror(errno));
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// ---- boxes -----------------------------------------------------------------------------------

// One box list, already parsed into integers; `where(i)` names box i for messages.
struct BoxList {
  std::vector<int> size;
  double cell_size = 1.0;
  std::vector<std::pair<std::vector<int>, std::vector<int>>> boxes;
  std::vector<std::string> where;  // per box: e.g. "line 7" (YAML) or "" (JSON)
};

VoxelMap BuildBoxes(const std::string& path, const BoxList& list) {
  if (list.size.size() != 3) throw MapError(path + ": 'size' must be a list of 3 integers");
  for (int s : list.size) {
    if (s <= 0 || s > 4096) throw MapError(path + ": 'size' values must be in [1, 4096], got " + std::to_string(s));
  }
  if (!(list.cell_size > 0.0) || !std::isfinite(list.cell_size)) {
    throw MapError(path + ": 'cell_size' must be a positive number");
  }
  VoxelMap map(list.size[0], list.size[1], list.size[2], list.cell_size);
  for (size_t b = 0; b < list.boxes.size(); ++b) {
    const auto& [lo, hi] = list.boxes[b];
    const std::string at = path + ": box " + std::to_string(b) +
                           (list.where[b].empty() ? "" : " (" + list.where[b] + ")");
    for (int a = 0; a < 3; ++a) {
      if (lo[a] > hi[a]) throw MapError(at + ": min is greater than max on axis " + "xyz"[a]);
      if (lo[a] < 0 || hi[a] >= list.size[a]) {
        throw MapError(at + ": extends outside the map on axis " + std::string(1, "xyz"[a]) + " ([" +
                       std::to_string(lo[a]) + ", " + std::to_string(hi[a]) + "] not in [0, " +
                       std::to_string(list.size[a] - 1) + "])");
      }
    }
    map.FillBox({lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]});
  }
  return map;
}

std::vector<int> YamlInts(const YAML::Node& node, const std::string& what) {
  if (!node || !node.IsSequence() || node.size() != 3) {
    throw MapError(what + " must be a list of 3 integers");
  }
  std::vector<int> out;
  for (size_t i = 0; i < 3; ++i) {
    try {
      out.push_back(node[i].as<int>());
    } catch (const YAML::Exception&) {
      throw MapError(what + " must be a list of 3 integers ('" +
                     (node[i].IsScalar() ? node[i].Scalar() : std::string("?")) + "' is not one)");
    }
  }
  return out;
}

VoxelMap LoadBoxesYamlChecked(const std::string& path);

// Any yaml-cpp conversion error a hostile file still reaches (a key or value of the wrong kind:
// found by tests/fuzz/map_fuzz.cpp) becomes a MapError naming the file, line and column.
VoxelMap LoadBoxesYaml(const std::string& path) {
  try {
    return LoadBoxesYamlChecked(path);
  } catch (const YAML::Exception& e) {
    throw MapError(path + ": line " + std::to_string(e.mark.line + 1) + ", column " +
                   std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
}

VoxelMap LoadBoxesYamlChecked(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::Load(ReadFile(path));
  } catch (const YAML::ParserException& e) {
    throw MapError(path + ": line " + std::to_string(e.mark.line + 1) + ", column " +
                   std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
  if (!root.IsMap()) throw MapError(path + ": line 1: expected a map with 'size' and 'boxes'");
  auto line = [](const YAML::Node& n) { return "line " + std::to_string(n.Mark().line + 1); };
  for (auto it = root.begin(); it != root.end(); ++it) {
    const std::string key = it->first.as<std::string>();
    if (key != "size" && key != "cell_size" && key != "boxes") {
      throw MapError(path + ": " + line(it->first) + ": unknown key '" + key + "' (expected size, cell_size, boxes)");
    }
  }
  BoxList list;
  if (!root["size"]) throw MapError(path + ": missing key 'size'");
  list.size = YamlInts(root["size"], path + ": " + line(root["size"]) + ": 'size'");
  if (root["cell_size"]) {
    try {
      list.cell_size = root["cell_size"].as<double>();
    } catch (const YAML::Exception&) {
      throw MapError(path + ": " + line(root["cell_size"]) + ": 'cell_size' must be a number");
    }
  }
  const YAML::Node boxes = root["boxes"];
  if (!boxes) throw MapError(path + ": missing key 'boxes'");
  if (!boxes.IsSequence()) throw MapError(path + ": " + line(boxes) + ": 'boxes' must be a list");
  for (size_t b = 0; b < boxes.size(); ++b) {
    const YAML::Node box = boxes[b];
    const std::string at = path + ": box " + std::to_string(b) + " (" + line(box) + ")";
    if (!box.IsMap()) throw MapError(at + ": expected a map with 'min' and 'max'");
    for (auto it = box.begin(); it != box.end(); ++it) {
      const std::string key = it->first.as<std::string>();
      if (key != "min" && key != "max") throw MapError(at + ": unknown key '" + key + "' (expected min, max)");
    }
    if (!box["min"] || !box["max"]) throw MapError(at + ": needs both 'min' and 'max'");
    list.boxes.push_back({YamlInts(box["min"], at + ": 'min'"), YamlInts(box["max"], at + ": 'max'")});
    list.where.push_back(line(box));
  }
  return BuildBoxes(path, list);
}

std::vector<int> JsonInts(const nlohmann::json& node, const std::string& what) {
  if (!node.is_array() || node.size() != 3) throw MapError(what + " must be a list of 3 integers");
  std::vector<int> out;
  for (const auto& v : node) {
    if (!v.is_number_integer()) throw MapError(what + " must be a list of 3 integers ('" + v.dump() + "' is not one)");
    out.push_back(v.get<int>());
  }
  return out;
}

VoxelMap LoadBoxesJson(const std::string& path) {
  nlohmann::json root;
  try {
    root = nlohmann::json::parse(ReadFile(path));
  } catch (const nlohmann::json::parse_error& e) {
    // e.what() is "[json.exception.parse_error.101] parse error at line L, column C: ..."
    std::string msg = e.what();
    const auto pos = msg.find("] ");
    if (pos != std::string::npos) msg = msg.substr(pos + 2);
    throw MapError(path + ": byte " + std::to_string(e.byte) + ": " + msg);
  } catch (const nlohmann::json::exception& e) {  // e.g. a number too large (found by the fuzzer)
    std::string msg = e.what();
    const auto pos = msg.find("] ");
    if (pos != std::string::npos) msg = msg.substr(pos + 2);
    throw MapError(path + ": " + msg);
  }
  if (!root.is_object()) throw MapError(path + ": expected an object with 'size' and 'boxes'");
  for (auto it = root.begin(); it != root.end(); ++it) {
    if (it.key() != "size" && it.key() != "cell_size" && it.key() != "boxes") {
      throw MapError(path + ": unknown key '" + it.key() + "' (expected size, cell_size, boxes)");
    }
  }
  BoxList list;
  if (!root.contains("size")) throw MapError(path + ": missing key 'size'");
  list.size = JsonInts(root["size"], path + ": 'size'");
  if (root.contains("cell_size")) {
    if (!root["cell_size"].is_number()) throw MapError(path + ": 'cell_size' must be a number");
    list.cell_size = root["cell_size"].get<double>();
  }
  if (!root.contains("boxes")) throw MapError(path + ": missing key 'boxes'");
  if (!root["boxes"].is_array()) throw MapError(path + ": 'boxes' must be a list");
  const auto& boxes = root["boxes"];
  for (size_t b = 0; b < boxes.size(); ++b) {
    const auto& box = boxes[b];
    const std::string at = path + ": box " + std::to_string(b);
    if (!box.is_object()) throw MapError(at + ": expected an object with 'min' and 'max'");
    for (auto it = box.begin(); it != box.end(); ++it) {
      if (it.key() != "min" && it.key() != "max") throw MapError(at + ": unknown key '" + it.key() + "' (expected min, max)");
    }
    if (!box.contains("min") || !box.contains("max")) throw MapError(at + ": needs both 'min' and 'max'");
    list.boxes.push_back({JsonInts(box["min"], at + ": 'min'"), JsonInts(box["max"], at + ": 'max'")});
    list.where.push_back("");
  }
  return BuildBoxes(path, list);
}

constexpr const char* kRawMagic = "WINGMAN-VOXELS 1";

}  // namespace

VoxelMap GenerateCity(const CityOptions& o, uint64_t seed) {
  if (o.block_min > o.block_max) throw MapError("city: block_min > block_max");
  if (o.street_min > o.street_max) throw MapError("city: street_min > street_max");
  if (o.height_min > o.height_max) throw MapError("city: height_min > height_max");
  if (o.low_min > o.low_max) throw MapError("city: low_min > low_max");
  VoxelMap map(o.nx, o.ny, o.nz, o.cell_size);
  Rng rng(DeriveSeed(seed, 0xC17));
  const auto bx = Blocks(o.nx, o, rng);
  const auto by = Blocks(o.ny, o, rng);
  if (o.ground) map.FillBox({0, 0, 0}, {o.nx - 1, o.ny - 1, 0});
  std::vector<Lot> lots;
  for (const auto& [x0, x1] : bx) {
    for (const auto& [y0, y1] : by) SplitLot({x0, x1, y0, y1}, 0, o, rng, &lots);
  }
  for (const Lot& lot : lots) {
    if (rng.Bernoulli(o.park_probability)) continue;
    const bool low = rng.Bernoulli(o.low_fraction);
    int h = low ? rng.Int(o.low_min, o.low_max) : rng.Int(o.height_min, o.height_max);
    h = std::min(h, o.nz);
    map.FillBox({lot.x0, lot.y0, 0}, {lot.x1, lot.y1, h - 1});
  }
  return map;
}

const std::vector<std::string>& CityStyleNames() {
  static const std::vector<std::string> names = {"blocks", "dense", "sparse", "tall",  "low",
                                                 "wide",   "narrow", "open",  "towers"};
  return names;
}

void ApplyCityStyle(const std::string& style, uint64_t seed, CityOptions* city) {
  std::string name = style;
  CityOptions& c = *city;
  if (name == "mixed") {
    Rng rng(DeriveSeed(seed, 0x5791E));
    name = CityStyleNames()[rng.Next() % CityStyleNames().size()];
    const double u = rng.Uniform();
    const int size = u < 0.45 ? 70 : u < 0.75 ? 100 : 140;
    c.nx = c.ny = size;
    c.nz = size * 2 / 7;  // 20, 28, 40
  }
  const auto& names = CityStyleNames();
  if (std::find(names.begin(), names.end(), name) == names.end()) {
    std::string all;
    for (const auto& n : names) all += n + ", ";
    throw MapError("city spec: unknown style '" + style + "' (use " + all + "or mixed)");
  }
  // Heights are given for a 20-cell-high map and scaled to this one's height.
  const double k = c.nz / 20.0;
  const auto height = [&](int lo, int hi) {
    c.height_min = std::max(2, static_cast<int>(std::lround(lo * k)));
    c.height_max = std::min(c.nz, std::max(c.height_min, static_cast<int>(std::lround(hi * k))));
  };
  const CityOptions d;  // the blocks style
  c.block_min = d.block_min, c.block_max = d.block_max;
  c.street_min = d.street_min, c.street_max = d.street_max;
  c.split_probability = d.split_probability, c.park_probability = d.park_probability;
  c.low_fraction = d.low_fraction, c.low_min = d.low_min, c.low_max = d.low_max;
  height(d.height_min, d.height_max);
  if (name == "dense") {
    c.block_min = 6, c.block_max = 10, c.street_min = 2, c.street_max = 3;
    c.split_probability = 0.8, c.park_probability = 0.03, c.low_fraction = 0.15;
    height(8, 19);
  } else if (name == "sparse") {
    c.block_min = 7, c.block_max = 12, c.street_min = 5, c.street_max = 8;
    c.park_probability = 0.35;
  } else if (name == "tall") {
    c.low_fraction = 0.1, c.park_probability = 0.1;
    height(12, 19);
  } else if (name == "low") {
    c.low_fraction = 0.6, c.low_min = 2, c.low_max = 4;
    height(4, 9);
  } else if (name == "wide") {
    c.street_min = 6, c.street_max = 10;
  } else if (name == "narrow") {
    c.block_min = 8, c.block_max = 14, c.street_min = 2, c.street_max = 3;
  } else if (name == "open") {
    c.street_min = 4, c.street_max = 6, c.park_probability = 0.55;
  } else if (name == "towers") {
    c.block_min = 3, c.block_max = 5, c.street_min = 6, c.street_max = 10;
    c.split_probability = 0.0, c.park_probability = 0.2, c.low_fraction = 0.05;
    height(10, 19);
  }
}

VoxelMap LoadBoxesFile(const std::string& path) {
  if (EndsWith(path, ".json")) return LoadBoxesJson(path);
  if (EndsWith(path, ".yaml") || EndsWith(path, ".yml")) return LoadBoxesYaml(path);
  throw MapError(path + ": a box list must be a .yaml, .yml or .json file");
}

// OctoMap's reader recurses once per tree level as the file's child bits say, unbounded: a hostile
// .bt file overflows the stack (found by tests/fuzz/map_fuzz.cpp). Walks the node stream first,
// without recursion, and refuses a tree deeper than OctoMap's 16 levels or a truncated stream.
// The header is read as OctoMap 1.9's AbstractOcTree::readHeader reads it, token by token, so that
// the walk starts where OctoMap's reader will: after the first line, a "data" token ends the
// header (the rest of its line is skipped); a token starting with '#', or an unknown one, skips
// the rest of its line; "id", "res" and "size" take one more token. (An earlier version looked
// for a line that is exactly "data": a file with "data ..." on a line and a bare "data" line
// later had its later part checked while OctoMap read the earlier one; found by the fuzzer.)
void CheckOctomapDepth(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  std::getline(in, line);  // the file header, checked by the caller
  auto skip_line = [&in] {
    char c;
    do {
      c = static_cast<char>(in.get());
    } while (in.good() && c != '\n');
  };
  bool header_read = false;
  std::string token;
  while (in.good() && !header_read) {
    in >> token;
    if (token == "data") {
      header_read = true;
      skip_line();
    } else if (token.compare(0, 1, "#") == 0) {
      skip_line();
    } else if (token == "id") {
      std::string id;
      in >> id;
    } else if (token == "res") {
      double res;
      in >> res;
    } else if (token == "size") {
      unsigned size;
      in >> size;
    } else {
      skip_line();
    }
  }
  if (!header_read || !in) throw MapError(path + ": no 'data' line: the OctoMap header is truncated or malformed");
  constexpr int kMaxDepth = 16;
  std::vector<int> pending = {0};  // depths of the nodes still to read (depth-first)
  int64_t nodes = 0;
  while (!pending.empty()) {
    const int depth = pending.back();
    pending.pop_back();
    char bits[2];
    if (!in.read(bits, 2)) {
      throw MapError(path + ": the OctoMap tree data is truncated after " + std::to_string(nodes) +
                     " nodes");
    }
    ++nodes;
    for (int half = 0; half < 2; ++half) {
      const unsigned b = static_cast<unsigned char>(bits[half]);
      for (int i = 0; i < 4; ++i) {
        if (((b >> (2 * i)) & 3u) != 3u) continue;  // 11: an inner child with its own node
        if (depth + 1 >= kMaxDepth) {
          throw MapError(path + ": the OctoMap tree is deeper than " + std::to_string(kMaxDepth) +
                         " levels (node " + std::to_string(nodes) + ")");
        }
        pending.push_back(depth + 1);
      }
    }
  }
}

VoxelMap LoadOctomapFile(const std::string& path) {
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) throw MapError(path + ": cannot open the file: " + std::strerror(errno));
    std::string first;
    std::getline(probe, first);
    if (first.rfind("# Octomap OcTree binary file", 0) != 0) {
      throw MapError(path + ": line 1: not an OctoMap binary (.bt) file (expected the header '# Octomap OcTree binary file')");
    }
  }
  CheckOctomapDepth(path);
  octomap::OcTree tree(0.1);
  std::ifstream in(path, std::ios::binary);
  if (!tree.readBinary(in)) throw MapError(path + ": the OctoMap tree data is malformed or truncated");
  if (tree.size() == 0) throw MapError(path + ": the OctoMap tree is empty");
  const double res = tree.getResolution();
  double minx, miny, minz, maxx, maxy, maxz;
  tree.getMetricMin(minx, miny, minz);
  tree.getMetricMax(maxx, maxy, maxz);
  const int nx = std::max(1, static_cast<int>(std::lround((maxx - minx) / res)));
  const int ny = std::max(1, static_cast<int>(std::lround((maxy - miny) / res)));
  const int nz = std::max(1, static_cast<int>(std::lround((maxz - minz) / res)));
  if (static_cast<int64_t>(nx) * ny * nz > (int64_t{1} << 30)) {
    throw MapError(path + ": the tree spans " + std::to_string(nx) + "x" + std::to_string(ny) + "x" +
                   std::to_string(nz) + " cells, too many");
  }
  VoxelMap map(nx, ny, nz, res);
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const double half = it.getSize() / 2.0;
    const double cx = it.getX(), cy = it.getY(), cz = it.getZ();
    auto lo = [&](double c, double mn) { return static_cast<int>(std::floor((c - half - mn) / res + 1e-6)); };
    auto hi = [&](double c, double mn) { return static_cast<int>(std::ceil((c + half - mn) / res - 1e-6)) - 1; };
    map.FillBox({lo(cx, minx), lo(cy, miny), lo(cz, minz)}, {hi(cx, minx), hi(cy, miny), hi(cz, minz)});
  }
  return map;
}

VoxelMap LoadRawFile(const std::string& path) {
  const std::string data = ReadFile(path, true);
  const size_t nl1 = data.find('\n');
  if (nl1 == std::string::npos || data.compare(0, nl1, kRawMagic) != 0) {
    throw MapError(path + ": line 1: expected the header '" + kRawMagic + "'");
  }
  const size_t nl2 = data.find('\n', nl1 + 1);
  if (nl2 == std::string::npos) throw MapError(path + ": line 2: missing 'NX NY NZ CELL_SIZE' line");
  std::istringstream dims(data.substr(nl1 + 1, nl2 - nl1 - 1));
  long long nx = 0, ny = 0, nz = 0;
  double cell = 0;
  std::string extra;
  if (!(dims >> nx >> ny >> nz >> cell) || (dims >> extra)) {
    throw MapError(path + ": line 2: expected 'NX NY NZ CELL_SIZE' (three integers and a number)");
  }
  if (nx <= 0 || ny <= 0 || nz <= 0 || nx > 4096 || ny > 4096 || nz > 4096) {
    throw MapError(path + ": line 2: sizes must be in [1, 4096]");
  }
  if (!(cell > 0.0) || !std::isfinite(cell)) throw MapError(path + ": line 2: CELL_SIZE must be positive");
  const size_t header = nl2 + 1;
  const size_t n = static_cast<size_t>(nx * ny * nz);
  if (data.size() - header != n) {
    throw MapError(path + ": byte " + std::to_string(std::min(data.size(), header + n)) + ": expected " +
                   std::to_string(n) + " cell bytes after the header, found " +
                   std::to_string(data.size() - header) + (data.size() - header < n ? " (truncated)" : " (trailing data)"));
  }
  VoxelMap map(static_cast<int>(nx), static_cast<int>(ny), static_cast<int>(nz), cell);
  auto& occ = map.occupancy();
  for (size_t c = 0; c < n; ++c) {
    const uint8_t v = static_cast<uint8_t>(data[header + c]);
    if (v > 1) {
      throw MapError(path + ": byte " + std::to_string(header + c) + ": cell value " + std::to_string(v) +
                     " is neither 0 (free) nor 1 (occupied)");
    }
    occ[c] = v;
  }
  return map;
}

void SaveRawFile(const VoxelMap& map, const std::string& path) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw MapError(path + ": cannot write the file: " + std::strerror(errno));
  std::ostringstream head;
  head.precision(17);
  head << kRawMagic << "\n" << map.nx() << " " << map.ny() << " " << map.nz() << " " << map.cell_size() << "\n";
  out << head.str();
  out.write(reinterpret_cast<const char*>(map.occupancy().data()), static_cast<std::streamsize>(map.occupancy().size()));
  if (!out) throw MapError(path + ": write failed");
}

VoxelMap LoadMap(const std::string& spec, const MapOptions& options) {
  const auto colon = spec.find(':');
  const std::string kind = spec.substr(0, colon);
  const std::string arg = colon == std::string::npos ? "" : spec.substr(colon + 1);
  if (kind == "city") return CitySpec(arg, options);
  if (arg.empty()) {
    throw MapError("map spec '" + spec + "': expected city:seed=S, boxes:FILE, octomap:FILE.bt or raw:FILE");
  }
  if (kind == "boxes") return LoadBoxesFile(arg);
  if (kind == "octomap") return LoadOctomapFile(arg);
  if (kind == "raw") return LoadRawFile(arg);
  throw MapError("map spec '" + spec + "': unknown kind '" + kind + "' (expected city, boxes, octomap or raw)");
}

}  // namespace wingman::planner
