// Figures of the report, drawn by gnuplot (Debian's gnuplot-nox) as SVG files. Each figure keeps
// its gnuplot script next to it (<name>.gp, data inline), so a reader can redraw or restyle it.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace wingman::report {

struct PlotLine {
  std::string title;
  std::vector<double> x, y;
  std::vector<double> lo, hi;  // optional band (same length as x): drawn shaded
  std::string colour;          // "#rrggbb"; empty: the palette colour of the line's index
  bool dashed = false;
};

struct LinePlot {
  std::string title, xlabel, ylabel;
  std::vector<PlotLine> lines;
  std::optional<std::pair<double, double>> yrange;
  std::vector<std::pair<double, std::string>> hlines;  // reference lines y = value, labelled
};

struct BarPlot {
  std::string title, ylabel;
  std::vector<std::string> groups;      // clusters along x (e.g. algorithms)
  std::vector<std::string> categories;  // bars in a cluster (e.g. outcomes)
  std::vector<std::vector<double>> values;  // [group][category]
  std::vector<std::vector<double>> errors;  // optional, same shape: +- error bars
  std::vector<std::pair<double, std::string>> hlines;
};

// The colour of series i (a colour-blind-safe palette, cycled).
std::string PaletteColour(size_t i);

// The gnuplot program, or "" when none is installed.
std::string GnuplotProgram();

// Writes <file>.gp and runs gnuplot to draw <file> (SVG). Throws std::runtime_error with
// gnuplot's message when it fails.
void DrawLinePlot(const LinePlot& plot, const std::filesystem::path& file);
void DrawBarPlot(const BarPlot& plot, const std::filesystem::path& file);

// gnuplot's text quoting (single quotes, doubled inside; plain text: the terminal is noenhanced).
std::string GnuplotQuote(const std::string& text);

}  // namespace wingman::report
