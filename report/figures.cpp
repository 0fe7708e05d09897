#include "report/figures.h"

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "common/run_dir.h"

namespace wingman::report {
namespace fs = std::filesystem;

namespace {

const char* kPalette[] = {"#0072b2", "#d55e00", "#009e73", "#cc79a7", "#e69f00",
                          "#56b4e9", "#000000", "#f0e442", "#8c564b", "#7f7f7f"};

std::string Preamble(const std::string& title, const fs::path& file) {
  std::ostringstream gp;
  gp << "set terminal svg size 760,430 dynamic noenhanced font 'Helvetica,12' background '#ffffff'\n"
     << "set output " << GnuplotQuote(file.filename().string()) << "\n"
     << "set title " << GnuplotQuote(title) << "\n"
     << "set grid ytics lc rgb '#dddddd'\n"
     << "set border 3\nset tics nomirror\nset key outside right top box opaque\n";
  return gp.str();
}

void RunGnuplot(const std::string& script, const fs::path& file) {
  const std::string program = GnuplotProgram();
  if (program.empty()) throw std::runtime_error("gnuplot is not installed (apt-get install gnuplot-nox)");
  const fs::path dir = file.has_parent_path() ? file.parent_path() : fs::path(".");
  const fs::path gp = fs::path(file).replace_extension(".gp");
  const fs::path err = fs::path(file).replace_extension(".gnuplot.log");
  WriteFileAtomic(gp, script);
  fs::remove(file);
  const std::string cmd = "cd '" + dir.string() + "' && '" + program + "' '" + gp.filename().string() +
                          "' 2> '" + err.filename().string() + "'";
  const int rc = std::system(cmd.c_str());
  std::ifstream in(err);
  std::string message((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (rc != 0 || !fs::exists(file) || fs::file_size(file) == 0) {
    throw std::runtime_error("gnuplot failed on " + gp.string() + ": " + message);
  }
  fs::remove(err);
}

std::string Num(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

}  // namespace

std::string PaletteColour(size_t i) { return kPalette[i % (sizeof(kPalette) / sizeof(kPalette[0]))]; }

std::string GnuplotProgram() {
#ifdef WINGMAN_GNUPLOT
  if (fs::exists(WINGMAN_GNUPLOT)) return WINGMAN_GNUPLOT;
#endif
  for (const char* p : {"/usr/bin/gnuplot", "/usr/local/bin/gnuplot"}) {
    if (fs::exists(p)) return p;
  }
  return "";
}

std::string GnuplotQuote(const std::string& text) {
  std::string out = "'";
  for (char c : text) {
    if (c == '\'') out += "''";
    else if (c != '\n') out += c;
  }
  return out + "'";
}

void DrawLinePlot(const LinePlot& plot, const fs::path& file) {
  std::ostringstream gp;
  gp << Preamble(plot.title, file);
  gp << "set xlabel " << GnuplotQuote(plot.xlabel) << "\nset ylabel " << GnuplotQuote(plot.ylabel) << "\n";
  if (plot.yrange) gp << "set yrange [" << Num(plot.yrange->first) << ":" << Num(plot.yrange->second) << "]\n";
  gp << "set style fill transparent solid 0.18 noborder\n";
  std::vector<std::string> bands, parts;  // every band first, so no band hides another's line
  for (size_t i = 0; i < plot.lines.size(); ++i) {
    const PlotLine& l = plot.lines[i];
    if (l.x.empty()) continue;
    const bool band = l.lo.size() == l.x.size() && l.hi.size() == l.x.size();
    gp << "$d" << i << " << EOD\n";
    for (size_t k = 0; k < l.x.size(); ++k) {
      gp << Num(l.x[k]) << " " << Num(l.y[k]);
      if (band) gp << " " << Num(l.lo[k]) << " " << Num(l.hi[k]);
      gp << "\n";
    }
    gp << "EOD\n";
    const std::string colour = l.colour.empty() ? PaletteColour(i) : l.colour;
    if (band) {
      bands.push_back("$d" + std::to_string(i) + " using 1:3:4 with filledcurves lc rgb '" + colour +
                      "' notitle");
    }
    parts.push_back("$d" + std::to_string(i) + " using 1:2 with " +
                    (l.x.size() == 1 ? std::string("points pt 7") : std::string("lines")) + " lw 2 lc rgb '" +
                    colour + "'" + (l.dashed ? " dt 2" : "") + " title " + GnuplotQuote(l.title));
  }
  for (const auto& [y, label] : plot.hlines) {
    parts.push_back(Num(y) + " with lines lw 1.5 dt 3 lc rgb '#555555' title " + GnuplotQuote(label));
  }
  if (parts.empty()) throw std::runtime_error("figure '" + plot.title + "': no data to draw");
  parts.insert(parts.begin(), bands.begin(), bands.end());
  gp << "plot ";
  for (size_t i = 0; i < parts.size(); ++i) gp << (i ? ", \\\n     " : "") << parts[i];
  gp << "\n";
  RunGnuplot(gp.str(), file);
}

void DrawBarPlot(const BarPlot& plot, const fs::path& file) {
  if (plot.groups.empty() || plot.categories.empty()) {
    throw std::runtime_error("figure '" + plot.title + "': no data to draw");
  }
  std::ostringstream gp;
  gp << Preamble(plot.title, file);
  gp << "set key below horizontal maxcols 4\n";  // beside the bars it squeezes the clusters
  gp << "set ylabel " << GnuplotQuote(plot.ylabel) << "\nset yrange [0:*]\n";
  const bool errors = plot.errors.size() == plot.groups.size();
  gp << "set style data histogram\nset style histogram " << (errors ? "errorbars gap 1 lw 1" : "clustered gap 1")
     << "\nset style fill solid 0.85 border -1\nset boxwidth 0.9\nset xtics rotate by -20\n";
  gp << "$bars << EOD\n";
  for (size_t g = 0; g < plot.groups.size(); ++g) {
    gp << "\"" << plot.groups[g] << "\"";
    for (size_t c = 0; c < plot.categories.size(); ++c) {
      gp << " " << Num(plot.values.at(g).at(c));
      if (errors) gp << " " << Num(plot.errors.at(g).at(c));
    }
    gp << "\n";
  }
  gp << "EOD\n";
  std::vector<std::string> parts;
  for (size_t c = 0; c < plot.categories.size(); ++c) {
    const int col = errors ? 2 + 2 * static_cast<int>(c) : 2 + static_cast<int>(c);
    std::string using_ = errors ? std::to_string(col) + ":" + std::to_string(col + 1) : std::to_string(col);
    parts.push_back("$bars using " + using_ + (c == 0 ? ":xtic(1)" : "") + " lc rgb '" + PaletteColour(c) +
                    "' title " + GnuplotQuote(plot.categories[c]));
  }
  const char* ref_colours[] = {"#333333", "#b22222"};
  for (size_t i = 0; i < plot.hlines.size(); ++i) {
    parts.push_back(Num(plot.hlines[i].first) + " with lines lw 2 dt 2 lc rgb '" + ref_colours[i % 2] +
                    "' title " + GnuplotQuote(plot.hlines[i].second));
  }
  gp << "plot ";
  for (size_t i = 0; i < parts.size(); ++i) gp << (i ? ", \\\n     " : "") << parts[i];
  gp << "\n";
  RunGnuplot(gp.str(), file);
}

}  // namespace wingman::report
