#pragma once
/// PNG figures for the experiments (OpenCV drawing; no Python needed): line plots and scatter panels.

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

namespace tipgrasp::apps {

struct PlotSeries {
  std::string label;
  std::vector<double> x, y;
  bool dashed = false;
  /// Palette index; -1: the series' own position.
  int colour = -1;
};

struct PlotSpec {
  std::string title, x_label, y_label;
  int width = 960, height = 600;
};

/// A line plot of every series (own colour each, legend top right). Throws FileError if it cannot write.
void writeLinePlot(const std::filesystem::path& file, const PlotSpec& spec,
                   const std::vector<PlotSeries>& series);

struct ScatterPanel {
  std::string title;
  Eigen::MatrixX2d points;      ///< grey
  Eigen::MatrixX2d highlights;  ///< blue (e.g. the experiences)
};

/// Panels side by side on shared axes (e.g. M_M of several generations under one PCA).
void writeScatterPanels(const std::filesystem::path& file, const std::string& title,
                        const std::string& x_label, const std::string& y_label,
                        const std::vector<ScatterPanel>& panels);

}  // namespace tipgrasp::apps
