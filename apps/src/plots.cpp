#include "tipgrasp/apps/plots.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tipgrasp/core/error.hpp"

namespace tipgrasp::apps {
namespace {

const std::vector<cv::Scalar> kPalette = {{180, 119, 31},  {14, 127, 255}, {44, 160, 44},   {40, 39, 214},
                                          {189, 103, 148}, {75, 86, 140},  {194, 119, 227}, {127, 127, 127},
                                          {34, 189, 188},  {207, 190, 23}};
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

std::string tick(double v) {
  if (std::abs(v) < 1e-12) v = 0;  // no "-0"
  char b[32];
  const double a = std::abs(v);
  std::snprintf(b, sizeof(b), a != 0 && (a < 1e-2 || a >= 1e5) ? "%.1e" : (a < 1 ? "%.3g" : "%.4g"), v);
  return b;
}

// Rounded tick step for a range.
double niceStep(double range, int target) {
  const double raw = range / target, mag = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (raw <= m * mag) return m * mag;
  return 10 * mag;
}

struct Axes {
  cv::Rect area;
  double x0, x1, y0, y1;
  cv::Point map(double x, double y) const {
    return {area.x + static_cast<int>((x - x0) / (x1 - x0) * area.width),
            area.y + area.height - static_cast<int>((y - y0) / (y1 - y0) * area.height)};
  }
  void draw(cv::Mat& img, const std::string& xl, const std::string& yl) const {
    cv::rectangle(img, area, {0, 0, 0}, 1);
    const double sx = niceStep(x1 - x0, 8), sy = niceStep(y1 - y0, 6);
    for (double x = std::ceil(x0 / sx) * sx; x <= x1 + 1e-12; x += sx) {
      const auto p = map(x, y0);
      cv::line(img, p, p + cv::Point(0, 5), {0, 0, 0});
      cv::putText(img, tick(x), p + cv::Point(-12, 20), kFont, 0.4, {0, 0, 0}, 1, cv::LINE_AA);
    }
    for (double y = std::ceil(y0 / sy) * sy; y <= y1 + 1e-12; y += sy) {
      const auto p = map(x0, y);
      cv::line(img, p, p - cv::Point(5, 0), {0, 0, 0});
      cv::line(img, p, map(x1, y), {230, 230, 230});
      cv::putText(img, tick(y), p + cv::Point(-60, 4), kFont, 0.4, {0, 0, 0}, 1, cv::LINE_AA);
    }
    cv::putText(img, xl,
                {area.x + area.width / 2 - 4 * static_cast<int>(xl.size()), area.y + area.height + 42}, kFont,
                0.5, {0, 0, 0}, 1, cv::LINE_AA);
    cv::putText(img, yl, {8, area.y - 10}, kFont, 0.5, {0, 0, 0}, 1, cv::LINE_AA);
  }
};

void range(const std::vector<double>& v, double& lo, double& hi) {
  for (double x : v)
    if (std::isfinite(x)) {
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
}

void pad(double& lo, double& hi) {
  if (!(hi > lo)) {
    lo -= 0.5;
    hi += 0.5;
  }
  const double p = 0.05 * (hi - lo);
  lo -= p;
  hi += p;
}

void save(const std::filesystem::path& file, const cv::Mat& img) {
  std::error_code ec;
  if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path(), ec);
  if (!cv::imwrite(file.string(), img))
    throw FileError(describeMismatch("plot", "a writable PNG path", file.string()));
}

}  // namespace

void writeLinePlot(const std::filesystem::path& file, const PlotSpec& spec,
                   const std::vector<PlotSeries>& series) {
  cv::Mat img(spec.height, spec.width, CV_8UC3, cv::Scalar(255, 255, 255));
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const auto& s : series) {
    range(s.x, x0, x1);
    range(s.y, y0, y1);
  }
  if (!std::isfinite(x0)) x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  pad(x0, x1);
  pad(y0, y1);
  y0 = std::min(y0, 0.0 + (y0 > 0 ? 0 : y0));
  Axes ax{cv::Rect(80, 62, spec.width - 300, spec.height - 132), x0, x1, y0, y1};
  ax.draw(img, spec.x_label, spec.y_label);
  cv::putText(img, spec.title, {80, 24}, kFont, 0.6, {0, 0, 0}, 1, cv::LINE_AA);
  for (std::size_t k = 0; k < series.size(); ++k) {
    const auto& s = series[k];
    const auto colour = kPalette[(s.colour >= 0 ? static_cast<std::size_t>(s.colour) : k) % kPalette.size()];
    std::vector<cv::Point> pts;
    for (std::size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i)
      if (std::isfinite(s.x[i]) && std::isfinite(s.y[i])) pts.push_back(ax.map(s.x[i], s.y[i]));
    for (std::size_t i = 1; i < pts.size(); ++i) {
      if (s.dashed) {
        const cv::Point2d d = pts[i] - pts[i - 1];
        const double len = std::hypot(d.x, d.y);
        for (double t = 0; t < len; t += 12)
          cv::line(img, pts[i - 1] + cv::Point(d * (t / len)),
                   pts[i - 1] + cv::Point(d * (std::min(len, t + 6) / len)), colour, 2, cv::LINE_AA);
      } else {
        cv::line(img, pts[i - 1], pts[i], colour, 2, cv::LINE_AA);
      }
    }
    if (pts.size() == 1) cv::circle(img, pts[0], 3, colour, cv::FILLED);
    const cv::Point l(spec.width - 205, 60 + 22 * static_cast<int>(k));
    cv::line(img, l, l + cv::Point(25, 0), colour, 2, cv::LINE_AA);
    cv::putText(img, s.label + (s.dashed ? " (dashed)" : ""), l + cv::Point(32, 5), kFont, 0.45, {0, 0, 0}, 1,
                cv::LINE_AA);
  }
  save(file, img);
}

void writeScatterPanels(const std::filesystem::path& file, const std::string& title,
                        const std::string& x_label, const std::string& y_label,
                        const std::vector<ScatterPanel>& panels) {
  const int n = std::max<int>(1, static_cast<int>(panels.size()));
  const int pw = 380, ph = 380;
  cv::Mat img(ph + 130, 90 + n * (pw + 40), CV_8UC3, cv::Scalar(255, 255, 255));
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const auto& p : panels)
    for (const auto* m : {&p.points, &p.highlights})
      for (Eigen::Index i = 0; i < m->rows(); ++i) {
        x0 = std::min(x0, (*m)(i, 0));
        x1 = std::max(x1, (*m)(i, 0));
        y0 = std::min(y0, (*m)(i, 1));
        y1 = std::max(y1, (*m)(i, 1));
      }
  if (!std::isfinite(x0)) x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  pad(x0, x1);
  pad(y0, y1);
  cv::putText(img, title, {80, 28}, kFont, 0.6, {0, 0, 0}, 1, cv::LINE_AA);
  for (int k = 0; k < static_cast<int>(panels.size()); ++k) {
    Axes ax{cv::Rect(80 + k * (pw + 40), 70, pw, ph), x0, x1, y0, y1};
    ax.draw(img, x_label, k == 0 ? y_label : "");
    cv::putText(img, panels[k].title, {ax.area.x + ax.area.width / 2 - 50, 52}, kFont, 0.5, {0, 0, 0}, 1,
                cv::LINE_AA);
    for (Eigen::Index i = 0; i < panels[k].points.rows(); ++i)
      cv::circle(img, ax.map(panels[k].points(i, 0), panels[k].points(i, 1)), 1, {150, 150, 150}, cv::FILLED);
    for (Eigen::Index i = 0; i < panels[k].highlights.rows(); ++i)
      cv::circle(img, ax.map(panels[k].highlights(i, 0), panels[k].highlights(i, 1)), 3, {200, 80, 20},
                 cv::FILLED);
  }
  save(file, img);
}

}  // namespace tipgrasp::apps
