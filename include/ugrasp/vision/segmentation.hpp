// Object segmentation on a uniformly coloured table (paper §5.1, Fig. 10b): GrabCut (Rother,
// Kolmogorov & Blake, "GrabCut", SIGGRAPH 2004; cv::grabCut) initialised with a rectangle that
// covers roughly the tabletop, then every detected component that touches the rectangle's
// contour is dropped.
//
//   1. GrabCut with GC_INIT_WITH_RECT: the pixels outside the rectangle are background, those
//      inside "probably foreground"; colour mixture models for both and a graph cut are
//      alternated `iterations` times. The table's colour must appear outside the rectangle (the
//      rectangle lies within the table's image), or the table stays foreground.
//   2. Components (8-connected) of GrabCut's foreground (definite and probable) that come within
//      `contour_band` px of the rectangle's contour are removed: table borders, shadows and
//      background seen through the rectangle's corners (the paper's "additional step"). The
//      band, rather than the contour itself, because what crosses the contour is background
//      outside it, so GrabCut's background model learns its colours and pulls the component's
//      edge a few pixels inside. An object crossing the contour is removed with them.
//   3. Step 1 runs on the crop shrunk by `downscale`; the kept mask's boundary is then refined at
//      full resolution by GrabCut (GC_INIT_WITH_MASK) on the mask's bounding box, free to move
//      only within `refine_band` px of the coarse boundary.
//
// GrabCut runs on a crop of the image (the rectangle widened by `context_margin`), which gives the
// background model the table around the rectangle and costs a fraction of the whole image.
//
// The right image has no rectangle of its own in a scene: transfer_roi maps the left one through
// the calibration over a range of depths (the bounding box of where the rectangle's corners can
// appear in the right image for points at those depths).
//
// Thread-safety: reentrant (OpenCV may use its own threads inside). Lifetime: nothing is kept.
#pragma once

#include <cstddef>

#include "ugrasp/vision/calibration.hpp"
#include "ugrasp/vision/image.hpp"

namespace ugrasp::vision {

struct SegmentationOptions {
  /// GrabCut's iterations (mixture-model fits and graph cuts). Range >= 1; default 3: OpenCV's
  /// GrabCut tutorial uses 5, but on the composed test image the mask changes by < 0.1 % of the
  /// rectangle after the third, and on the rendered scenes 3 and 5 give the same masks within
  /// 0.1 % of the object (docs/vision.md).
  int iterations = 3;
  /// Pixels of image kept around the rectangle for GrabCut (px, clipped to the image). Range
  /// >= 0, or -1 for the whole image; default 32: the background model needs the table's colour
  /// around the rectangle, not the whole room, and the crop makes GrabCut several times faster.
  int context_margin = 32;
  /// Drop the components near the rectangle's contour (paper §5.1). Default on.
  bool drop_border_components = true;
  /// Width of the band inside the contour that marks a component as connected to it (px).
  /// Range >= 1; default 12: on the composed test image GrabCut ends a textured patch crossing
  /// the contour 4 px inside it at full resolution and 7-8 px inside with downscale 2 (1 px
  /// keeps it); 12 leaves a margin over the latter.
  int contour_band = 12;
  /// GrabCut runs on the crop shrunk by this factor (area averaging), its labels are scaled
  /// back (nearest); the contour rule runs at full resolution. Range [1, 8]; default 4: 1/16 of
  /// the pixels, and the graph cut's cost grows faster than the pixel count (on the rendered
  /// scenes 1, 2, 4 cost about 20 : 4 : 1); the boundary is then refined at full resolution
  /// (refine_band), which gives masks as good as full resolution (docs/vision.md).
  int downscale = 4;
  /// After the contour rule, the kept mask's boundary is refined at full resolution: GrabCut
  /// (GC_INIT_WITH_MASK) on the kept mask's bounding box, the pixels within this many px of the
  /// coarse boundary "probable" as the coarse labels say, the rest fixed. Range >= 0 (0: off;
  /// off at downscale 1); default 4 = the default downscale: nearest upsampling puts the coarse
  /// boundary up to one coarse pixel off.
  int refine_band = 4;
  /// GrabCut's iterations for the refinement. Range >= 1; default 1: the band is narrow and
  /// starts from the coarse labels (a second changed no rendered scene's mask by > 0.3 %).
  int refine_iterations = 1;
};

struct Segmentation {
  /// 255 on the object, 0 elsewhere; the image's size. Only pixels inside the rectangle.
  GrayImage mask;
  PixelRect roi;                   ///< the rectangle used
  std::size_t grabcut_pixels = 0;  ///< GrabCut's foreground (definite and probable)
  std::size_t dropped_pixels = 0;  ///< of those, in components touching the contour
  std::size_t object_pixels = 0;   ///< non-zero pixels of `mask`
  int components_kept = 0;         ///< 8-connected components of `mask`
  int components_dropped = 0;
};

/// Throws InputError(name, ...) for an option out of range.
void validate_segmentation_options(const SegmentationOptions& options);

/// Segments `image` inside `roi`. Throws InputError("image", ...) for an empty image,
/// InputError("roi", ...) when the rectangle is empty or leaves the image.
Segmentation segment_object(const ColorImage& image, const PixelRect& roi,
                            const SegmentationOptions& options = {});

/// The right-image rectangle for the left rectangle `left_roi`: the bounding box of the
/// right-image projections (with distortion) of the points at depths `min_depth`
/// and `max_depth` (m, along the left optical axis) on the rays through the left rectangle's
/// corners and edges, clipped to the image inset by the left rectangle's smallest distance to
/// the image border (at least 1 px: GrabCut needs background outside the rectangle). Throws
/// InputError("roi", ...) when `left_roi` leaves the image or no part of the result lies in the
/// right image, InputError("min_depth"/"max_depth", ...) for 0 < min_depth < max_depth < ∞ broken.
PixelRect transfer_roi(const StereoCalibration& calibration, const PixelRect& left_roi,
                       double min_depth, double max_depth);

}  // namespace ugrasp::vision
