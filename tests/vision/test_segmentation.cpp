// GrabCut segmentation (paper §5.1, Fig. 10b) on images composed here: a textured square on a
// uniform table, mask coverage against the drawn square; the contour rule dropping a component
// that crosses the rectangle (and keeping it when the rule is off); bad rectangles; and the
// transfer of the left rectangle to the right image against the disparity formula.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "ugrasp/core/error.hpp"
#include "ugrasp/vision/image.hpp"
#include "ugrasp/vision/segmentation.hpp"
#include "vision/vision_test_util.hpp"

namespace ugrasp::vision {
namespace {

struct Rgb {
  std::uint8_t r, g, b;
};

ColorImage uniform(int w, int h, Rgb c) {
  ColorImage im;
  im.width = w;
  im.height = h;
  im.pixels.resize(3 * static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  for (std::size_t i = 0; i < im.pixels.size(); i += 3) {
    im.pixels[i] = c.r;
    im.pixels[i + 1] = c.g;
    im.pixels[i + 2] = c.b;
  }
  return im;
}

void set(ColorImage& im, int x, int y, Rgb c) {
  const std::size_t i = 3 * (static_cast<std::size_t>(y) * static_cast<std::size_t>(im.width) +
                             static_cast<std::size_t>(x));
  im.pixels[i] = c.r;
  im.pixels[i + 1] = c.g;
  im.pixels[i + 2] = c.b;
}

// A square of 6-px cells in random reds and blues (a printed box face).
void textured_square(ColorImage& im, const PixelRect& r, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> v(0, 255);
  const int cells_x = (r.width + 5) / 6, cells_y = (r.height + 5) / 6;
  std::vector<Rgb> cell(static_cast<std::size_t>(cells_x * cells_y));
  for (Rgb& c : cell)
    c = {static_cast<std::uint8_t>(120 + v(rng) / 2), static_cast<std::uint8_t>(v(rng) / 5),
         static_cast<std::uint8_t>(v(rng) / 2)};
  for (int y = 0; y < r.height; ++y)
    for (int x = 0; x < r.width; ++x)
      set(im, r.x + x, r.y + y, cell[static_cast<std::size_t>((y / 6) * cells_x + x / 6)]);
}

// Adds deterministic noise of +-amp grey levels (a sensor).
void add_noise(ColorImage& im, int amp, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> n(-amp, amp);
  for (std::uint8_t& p : im.pixels) p = static_cast<std::uint8_t>(std::clamp(p + n(rng), 0, 255));
}

std::size_t count_in(const GrayImage& m, const PixelRect& r) {
  std::size_t n = 0;
  for (int y = r.y; y < r.y + r.height; ++y)
    for (int x = r.x; x < r.x + r.width; ++x)
      n += m.pixels[static_cast<std::size_t>(y * m.width + x)] != 0;
  return n;
}

constexpr Rgb kTable{205, 195, 170};
const PixelRect kSquare{280, 200, 80, 70};
const PixelRect kRoi{150, 120, 340, 260};

ColorImage scene_image() {
  ColorImage im = uniform(640, 480, Rgb{40, 50, 70});  // the room
  for (int y = 90; y < 480; ++y)                       // the table, wider than the rectangle
    for (int x = 100; x < 560; ++x) set(im, x, y, kTable);
  textured_square(im, kSquare, 1);
  add_noise(im, 3, 2);
  return im;
}

TEST(Segmentation, CoversTheDrawnSquareAndNotTheTable) {
  const ColorImage im = scene_image();
  const Segmentation s = segment_object(im, kRoi);
  const std::size_t area = static_cast<std::size_t>(kSquare.width * kSquare.height);
  const std::size_t on_square = count_in(s.mask, kSquare);
  EXPECT_GE(static_cast<double>(on_square), 0.95 * static_cast<double>(area)) << on_square;
  const std::size_t off_square = s.object_pixels - on_square;
  EXPECT_LE(static_cast<double>(off_square), 0.01 * kRoi.width * kRoi.height) << off_square;
  EXPECT_EQ(s.components_kept, 1);
  EXPECT_EQ(count_in(s.mask, {0, 0, 640, kRoi.y}), 0u);  // nothing outside the rectangle
  EXPECT_EQ(s.roi.x, kRoi.x);
}

TEST(Segmentation, IterationsAndContextMarginGiveTheSameMask) {
  const ColorImage im = scene_image();
  const Segmentation base = segment_object(im, kRoi);
  for (const int iterations : {3, 8}) {
    SegmentationOptions o;
    o.iterations = iterations;
    const Segmentation s = segment_object(im, kRoi, o);
    std::size_t differ = 0;
    for (std::size_t i = 0; i < s.mask.pixels.size(); ++i)
      differ += s.mask.pixels[i] != base.mask.pixels[i];
    EXPECT_LE(differ, 0.001 * kRoi.width * kRoi.height) << iterations;
  }
  SegmentationOptions half;
  half.downscale = 2;
  const Segmentation h = segment_object(im, kRoi, half);
  EXPECT_GE(count_in(h.mask, kSquare), 0.95 * kSquare.width * kSquare.height);
  EXPECT_LE(h.object_pixels - count_in(h.mask, kSquare), 0.01 * kRoi.width * kRoi.height);
  SegmentationOptions whole;
  whole.context_margin = -1;
  const Segmentation s = segment_object(im, kRoi, whole);
  EXPECT_GE(count_in(s.mask, kSquare), 0.95 * kSquare.width * kSquare.height);
}

TEST(Segmentation, DropsAComponentCrossingTheRectangleContour) {
  ColorImage im = scene_image();
  const PixelRect crossing{kRoi.x - 20, 300, 60, 50};  // over the rectangle's left edge
  textured_square(im, crossing, 7);
  const PixelRect inside{kRoi.x, crossing.y, crossing.width - 20, crossing.height};
  // Defaults (downscale 4): GrabCut already gives the patch to the background model (its colours
  // are outside the rectangle), and whatever of it remains is dropped.
  const Segmentation d = segment_object(im, kRoi);
  EXPECT_EQ(count_in(d.mask, inside), 0u);
  EXPECT_GE(count_in(d.mask, kSquare), 0.95 * kSquare.width * kSquare.height);
  // At downscale 2 GrabCut keeps the patch's inside part as foreground: the rule drops it.
  SegmentationOptions half;
  half.downscale = 2;
  const Segmentation s = segment_object(im, kRoi, half);
  EXPECT_EQ(count_in(s.mask, inside), 0u);
  EXPECT_GE(s.components_dropped, 1);
  EXPECT_GE(s.dropped_pixels, static_cast<std::size_t>(0.7 * inside.width * inside.height));
  EXPECT_GE(count_in(s.mask, kSquare), 0.95 * kSquare.width * kSquare.height);
  // Mutation: without the rule, the crossing square's inside part is foreground.
  SegmentationOptions keep = half;
  keep.drop_border_components = false;
  const Segmentation k = segment_object(im, kRoi, keep);
  EXPECT_GE(count_in(k.mask, inside), 0.7 * inside.width * inside.height);
  EXPECT_EQ(k.dropped_pixels, 0u);
  // GrabCut ends the crossing patch a few pixels inside the contour: a 1-px band misses it.
  SegmentationOptions thin = half;
  thin.contour_band = 1;
  EXPECT_GE(count_in(segment_object(im, kRoi, thin).mask, inside),
            0.7 * inside.width * inside.height);
}

TEST(Segmentation, RejectsBadRectanglesAndOptions) {
  const ColorImage im = scene_image();
  EXPECT_THROW(segment_object(im, {600, 100, 50, 50}), InputError);  // leaves the image
  EXPECT_THROW(segment_object(im, {-1, 100, 50, 50}), InputError);
  EXPECT_THROW(segment_object(im, {10, 10, 0, 50}), InputError);
  SegmentationOptions o;
  o.iterations = 0;
  EXPECT_THROW(segment_object(im, kRoi, o), InputError);
  try {
    segment_object(im, {600, 100, 50, 50});
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("roi"), std::string::npos) << e.what();
  }
}

// Parallel cameras (vision_test_util.hpp): a point at depth z moves by f·B/z to the left in the
// right image.
using test::parallel_pair;

TEST(TransferRoi, SpansTheDisparityRange) {
  const StereoCalibration c = parallel_pair();
  const PixelRect left{200, 20, 240, 200};  // 20 px from the top, the smallest margin
  const PixelRect r = transfer_roi(c, left, 0.2, 1.0);
  const double f = 445, b = 0.068;
  EXPECT_NEAR(r.x, left.x - f * b / 0.2, 1.0);                         // 48.7
  EXPECT_NEAR(r.x + r.width, left.x + left.width - f * b / 1.0, 1.5);  // 409.7
  EXPECT_NEAR(r.y, left.y, 1.0);
  EXPECT_NEAR(r.y + r.height, left.y + left.height, 1.0);
  // A narrower depth range gives a narrower rectangle (the check depends on the depths).
  const PixelRect n = transfer_roi(c, left, 0.4, 0.5);
  EXPECT_NEAR(n.x, left.x - f * b / 0.4, 1.0);
  EXPECT_LT(n.width, r.width - 80);
  // Clipped at small depths to the image inset by the left rectangle's smallest margin.
  EXPECT_EQ(transfer_roi(c, left, 0.05, 1.0).x, 20);
  EXPECT_EQ(transfer_roi(c, {0, 150, 240, 200}, 0.05, 1.0).x, 1);
  EXPECT_THROW(transfer_roi(c, left, 0.0, 1.0), InputError);
  EXPECT_THROW(transfer_roi(c, left, 0.5, 0.4), InputError);
  EXPECT_THROW(transfer_roi(c, {600, 0, 50, 10}, 0.2, 1.0), InputError);
}

}  // namespace
}  // namespace ugrasp::vision
