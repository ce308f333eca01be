// PNG plots: the file decodes to the requested size, series are drawn where their data say, bad paths throw.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "tipgrasp/apps/plots.hpp"
#include "tipgrasp/core/error.hpp"

using namespace tipgrasp;

TEST(Plots, LinePlotDecodesAndDrawsTheSeries) {
  const auto file =
      std::filesystem::temp_directory_path() / ("tipgrasp_plot_" + std::to_string(::getpid()) + ".png");
  apps::PlotSpec spec{"title", "x", "y", 640, 400};
  // A rising line and a flat dashed one.
  apps::writeLinePlot(file, spec,
                      {{"up", {0, 1, 2, 3}, {0, 1, 2, 3}, false}, {"flat", {0, 3}, {1.5, 1.5}, true}});
  const cv::Mat img = cv::imread(file.string());
  std::filesystem::remove(file);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 640);
  EXPECT_EQ(img.rows, 400);
  // The plot area is (80, 62) to (80 + 640 - 300, 62 + 400 - 132): its top-right region holds the rising
  // line's end (blue-ish), its bottom-right region none of it.
  auto coloured = [&](cv::Rect r) {
    int n = 0;
    for (int y = r.y; y < r.y + r.height; ++y)
      for (int x = r.x; x < r.x + r.width; ++x) {
        const auto p = img.at<cv::Vec3b>(y, x);
        n += p[0] > 150 && p[2] < 80;  // the palette's first colour (BGR 180, 119, 31)
      }
    return n;
  };
  EXPECT_GT(coloured({330, 64, 88, 40}), 10);
  EXPECT_EQ(coloured({330, 280, 88, 40}), 0);
  EXPECT_THROW(apps::writeLinePlot("/proc/forbidden/plot.png", spec, {}), FileError);
}
