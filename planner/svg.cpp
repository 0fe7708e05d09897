#include "planner/svg.h"

#include <algorithm>
#include <cstdio>
#include <sstream>

namespace wingman::planner {
namespace {

std::string Esc(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else if (c == '"') o += "&quot;";
    else o += c;
  }
  return o;
}

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

// Grey level of a building of height h (cells) in a map of nz layers: taller is darker.
std::string Shade(int h, int nz) {
  const int g = 225 - static_cast<int>(150.0 * std::min(1.0, static_cast<double>(h) / std::max(nz, 1)));
  char buf[16];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", g, g, std::min(255, g + 8));
  return buf;
}

}  // namespace

std::string RenderSvg(const VoxelMap& map, const std::vector<SvgLayer>& layers,
                      const std::vector<SvgMarker>& markers, const std::string& title) {
  const int nx = map.nx(), ny = map.ny(), nz = map.nz();
  const double scale = std::clamp(560.0 / std::max(nx, ny), 1.0, 12.0);
  const double pad = 30, top_w = nx * scale, top_h = ny * scale, side_h = nz * scale;
  const double width = pad * 3 + top_w * 2;
  const double height = pad + 20 + std::max(top_h, side_h) + 20.0 * ((layers.size() + markers.size() + 1) / 2) + 30;
  const int ground = [&] {
    // Layers that are fully occupied from the bottom (the ground) are not drawn as buildings.
    int g = 0;
    while (g < nz) {
      bool full = true;
      for (int j = 0; j < ny && full; ++j)
        for (int i = 0; i < nx && full; ++i) full = map.Occupied(i, j, g);
      if (!full) break;
      ++g;
    }
    return g;
  }();
  std::vector<int> height_map(static_cast<size_t>(nx) * ny, 0);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i)
      for (int k = nz - 1; k >= ground; --k)
        if (map.Occupied(i, j, k)) {
          height_map[i + static_cast<size_t>(nx) * j] = k + 1;
          break;
        }
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << Num(width) << "\" height=\"" << Num(height)
    << "\" viewBox=\"0 0 " << Num(width) << " " << Num(height) << "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  o << "<style>rect{shape-rendering:crispEdges}</style>\n";
  o << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  o << "<text x=\"" << pad << "\" y=\"20\" font-size=\"14\" font-weight=\"bold\">" << Esc(title) << "</text>\n";
  const double ox1 = pad, oy = pad + 20;
  const double ox2 = pad * 2 + top_w;
  // ---- top view: y grows upwards
  o << "<text x=\"" << ox1 << "\" y=\"" << oy - 4 << "\">top view (x right, y up)</text>\n";
  o << "<g transform=\"translate(" << Num(ox1) << "," << Num(oy) << ")\">\n";
  o << "<rect width=\"" << Num(top_w) << "\" height=\"" << Num(top_h) << "\" fill=\"#f7fbf3\" stroke=\"#999\"/>\n";
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx;) {
      const int h = height_map[i + static_cast<size_t>(nx) * j];
      int e = i + 1;
      while (e < nx && height_map[e + static_cast<size_t>(nx) * j] == h) ++e;
      if (h > 0) {
        o << "<rect x=\"" << Num(i * scale) << "\" y=\"" << Num((ny - 1 - j) * scale) << "\" width=\""
          << Num((e - i) * scale) << "\" height=\"" << Num(scale + 0.6) << "\" fill=\"" << Shade(h, nz) << "\"/>\n";
      }
      i = e;
    }
  }
  auto top_point = [&](const Eigen::Vector3d& p) {
    return Num((p.x() + 0.5) * scale) + "," + Num((ny - 0.5 - p.y()) * scale);
  };
  auto side_point = [&](const Eigen::Vector3d& p) {
    return Num((p.x() + 0.5) * scale) + "," + Num((nz - 0.5 - p.z()) * scale);
  };
  auto draw = [&](auto project) {
    for (const auto& l : layers) {
      if (l.path.empty()) continue;
      o << "<polyline fill=\"none\" stroke=\"" << l.colour << "\" stroke-width=\"" << Num(l.width) << "\""
        << (l.dashed ? " stroke-dasharray=\"4,3\"" : "") << " points=\"";
      for (const auto& p : l.path) o << project(p) << " ";
      o << "\"/>\n";
    }
    for (const auto& m : markers) {
      const std::string xy = project(m.at);
      const auto comma = xy.find(',');
      o << "<circle cx=\"" << xy.substr(0, comma) << "\" cy=\"" << xy.substr(comma + 1) << "\" r=\"4\" fill=\""
        << m.colour << "\" stroke=\"black\" stroke-width=\"0.7\"/>\n";
    }
  };
  draw(top_point);
  o << "</g>\n";
  // ---- side view: x right, z up; buildings as silhouettes (highest over y)
  o << "<text x=\"" << ox2 << "\" y=\"" << oy - 4 << "\">side view (x right, z up)</text>\n";
  o << "<g transform=\"translate(" << Num(ox2) << "," << Num(oy) << ")\">\n";
  o << "<rect width=\"" << Num(top_w) << "\" height=\"" << Num(side_h) << "\" fill=\"#f3f7fb\" stroke=\"#999\"/>\n";
  if (ground > 0) {
    o << "<rect x=\"0\" y=\"" << Num((nz - ground) * scale) << "\" width=\"" << Num(top_w) << "\" height=\""
      << Num(ground * scale) << "\" fill=\"#b5a58a\"/>\n";
  }
  // Every building column drawn translucent: overlapping buildings read darker.
  for (int i = 0; i < nx; ++i) {
    std::vector<int> seen;
    for (int j = 0; j < ny; ++j) {
      const int h = height_map[i + static_cast<size_t>(nx) * j];
      if (h > ground && std::find(seen.begin(), seen.end(), h) == seen.end()) seen.push_back(h);
    }
    for (int h : seen) {
      o << "<rect x=\"" << Num(i * scale) << "\" y=\"" << Num((nz - h) * scale) << "\" width=\"" << Num(scale)
        << "\" height=\"" << Num((h - ground) * scale) << "\" fill=\"#555\" fill-opacity=\"0.08\"/>\n";
    }
  }
  draw(side_point);
  o << "</g>\n";
  // ---- legend
  double ly = oy + std::max(top_h, side_h) + 20, lx = pad;
  int n = 0;
  for (const auto& l : layers) {
    o << "<line x1=\"" << Num(lx) << "\" y1=\"" << Num(ly) << "\" x2=\"" << Num(lx + 24) << "\" y2=\"" << Num(ly)
      << "\" stroke=\"" << l.colour << "\" stroke-width=\"2\"" << (l.dashed ? " stroke-dasharray=\"4,3\"" : "") << "/>\n";
    o << "<text x=\"" << Num(lx + 30) << "\" y=\"" << Num(ly + 4) << "\">" << Esc(l.label) << "</text>\n";
    lx += width / 2 - pad;
    if (++n % 2 == 0) {
      lx = pad;
      ly += 20;
    }
  }
  for (const auto& m : markers) {
    o << "<circle cx=\"" << Num(lx + 12) << "\" cy=\"" << Num(ly) << "\" r=\"4\" fill=\"" << m.colour << "\" stroke=\"black\" stroke-width=\"0.7\"/>\n";
    o << "<text x=\"" << Num(lx + 30) << "\" y=\"" << Num(ly + 4) << "\">" << Esc(m.label) << "</text>\n";
    lx += width / 2 - pad;
    if (++n % 2 == 0) {
      lx = pad;
      ly += 20;
    }
  }
  o << "</svg>\n";
  return o.str();
}

}  // namespace wingman::planner
