// SVG drawings of a map and paths: a top view (x-y; buildings shaded by height) and a side view
// (x-z; the buildings' silhouettes), with the master's path, the slave's raw FM² path and its
// smoothed path. Used by `wingman plan --svg FILE`.
#pragma once

#include <string>
#include <vector>

#include "planner/scenario.h"
#include "planner/voxel_map.h"

namespace wingman::planner {

struct SvgLayer {
  Path path;
  std::string colour;  // e.g. "#d62728"
  std::string label;
  bool dashed = false;
  double width = 1.5;
};

struct SvgMarker {
  Eigen::Vector3d at = Eigen::Vector3d::Zero();
  std::string colour;
  std::string label;
};

// The SVG document (both views side by side, with a legend and a title).
std::string RenderSvg(const VoxelMap& map, const std::vector<SvgLayer>& layers,
                      const std::vector<SvgMarker>& markers, const std::string& title);

}  // namespace wingman::planner
