// The evaluation's PNG plots, drawn with OpenCV (gnuplot is not a dependency): success rate
// versus point count per method with the 95 % Wilson intervals, and mean time per stage.
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "ugrasp/core/error.hpp"
#include "ugrasp/eval/results.hpp"

namespace ugrasp::eval::detail {

namespace {

const cv::Scalar kBlack(0, 0, 0), kGrey(200, 200, 200);
const cv::Scalar kColours[kMethodCount] = {cv::Scalar(180, 90, 20), cv::Scalar(40, 40, 210),
                                           cv::Scalar(40, 160, 40)};

void text(cv::Mat& img, const std::string& s, cv::Point at, double scale = 0.5) {
  cv::putText(img, s, at, cv::FONT_HERSHEY_SIMPLEX, scale, kBlack, 1, cv::LINE_AA);
}

void save(const cv::Mat& img, const std::string& file) {
  if (!cv::imwrite(file, img)) throw InputError(file, "cannot write the PNG");
}

}  // namespace

void write_plots(const EvalRun& run, const std::string& dir) {
  // Success versus points: grouped bars with interval whiskers, y from 0 to 100 %.
  {
    const int w = 640, h = 400, left = 60, right = 20, top = 40, bottom = 60;
    cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
    const int ph = h - top - bottom, pw = w - left - right;
    auto y_of = [&](double v) { return top + int((1.0 - v) * ph); };
    for (int t = 0; t <= 10; t += 2) {
      cv::line(img, {left, y_of(t / 10.0)}, {w - right, y_of(t / 10.0)}, kGrey);
      text(img, std::to_string(10 * t) + "%", {8, y_of(t / 10.0) + 5}, 0.4);
    }
    text(img, "success at the true pose vs point count (95% Wilson)", {left, 24});
    const auto bins = point_bins(run.parameters.options.stereo);
    const int group = pw / int(bins.size()), bar = group / (kMethodCount + 1);
    for (std::size_t b = 0; b < bins.size(); ++b) {
      const auto [lo, hi] = bins[b];
      int n = 0;
      std::array<int, kMethodCount> k{};
      for (const SceneRow& r : run.rows)
        if (r.points >= lo && r.points <= hi) {
          ++n;
          for (int m = 0; m < kMethodCount; ++m) k[m] += r.methods[m].success;
        }
      const int x0 = left + int(b) * group + bar / 2;
      for (int m = 0; m < kMethodCount; ++m) {
        const double rate = n ? double(k[m]) / n : 0.0;
        const int x = x0 + m * bar;
        cv::rectangle(img, {x, y_of(rate)}, {x + bar - 4, y_of(0.0)}, kColours[m], cv::FILLED);
        const auto [wlo, whi] = wilson_interval(k[m], n);
        const int xc = x + (bar - 4) / 2;
        cv::line(img, {xc, y_of(wlo)}, {xc, y_of(whi)}, kBlack);
        cv::line(img, {xc - 4, y_of(whi)}, {xc + 4, y_of(whi)}, kBlack);
        cv::line(img, {xc - 4, y_of(wlo)}, {xc + 4, y_of(wlo)}, kBlack);
      }
      const std::string range =
          hi >= 1000000 ? std::to_string(lo) + "+" : std::to_string(lo) + "-" + std::to_string(hi);
      text(img, range + " (n=" + std::to_string(n) + ")", {x0 - 10, h - bottom + 20}, 0.45);
    }
    for (int m = 0; m < kMethodCount; ++m) {
      cv::rectangle(img, {left + 10 + 180 * m, h - 25}, {left + 24 + 180 * m, h - 11}, kColours[m],
                    cv::FILLED);
      text(img, kMethodNames[m], {left + 30 + 180 * m, h - 13});
    }
    save(img, dir + "/success_vs_points.png");
  }
  // Mean time per stage: horizontal bars.
  {
    std::vector<std::string> names = {"estimate", "robust plan", "best-particle plan",
                                      "icp",      "icp plan",    "check at truth"};
    std::vector<double> v(names.size(), 0.0);
    for (const SceneRow& r : run.rows) {
      v[0] += r.estimate_seconds;
      v[1] += r.methods[kRobust].plan_seconds;
      v[2] += r.methods[kBestParticle].plan_seconds;
      v[3] += r.icp_seconds;
      v[4] += r.methods[kIcp].plan_seconds;
      v[5] += r.check_seconds;
    }
    if (run.parameters.options.stereo) {  // rendering and the chain first, as in results.md
      double cloud = 0.0;
      for (const SceneRow& r : run.rows) cloud += r.cloud_seconds;
      names.insert(names.begin(), "render + stereo");
      v.insert(v.begin(), cloud);
    }
    const double n = std::max<double>(1.0, double(run.rows.size()));
    double vmax = 1e-9;
    for (double& x : v) vmax = std::max(vmax, x /= n);
    const int w = 640, left = 170, right = 90, top = 40, row = 45;
    const int h = top + row * int(v.size()) + 20;
    cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
    text(img, "mean wall time per scene and stage (s)", {20, 24});
    for (int i = 0; i < int(v.size()); ++i) {
      const int y = top + i * row + 10;
      const int len = int((w - left - right) * v[std::size_t(i)] / vmax);
      cv::rectangle(img, {left, y}, {left + std::max(len, 1), y + row - 15},
                    cv::Scalar(120, 150, 60), cv::FILLED);
      text(img, names[std::size_t(i)], {10, y + 20});
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.2f", v[std::size_t(i)]);
      text(img, buf, {left + len + 6, y + 20});
    }
    save(img, dir + "/time_per_stage.png");
  }
}

}  // namespace ugrasp::eval::detail
