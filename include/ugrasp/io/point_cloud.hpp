// Point clouds: a plain value type and readers/writers for PLY, PCD v0.7 and .xyz text
// (docs/design.md "Command line": metres, world frame). Formats in detail: docs/io.md.
//
// Reading: PLY (ascii, binary_little_endian, binary_big_endian; any scalar properties and list
// properties, in any element, are skipped correctly; the "vertex" element must have float or double
// x, y, z), PCD v0.7 (DATA ascii or binary; FIELDS/SIZE/TYPE/COUNT in general; x, y, z of TYPE F),
// and .xyz (one "x y z [more columns]" per line, '#' comments and blank lines allowed). Writing:
// PLY (binary little-endian or ascii), PCD (binary or ascii), .xyz; float or double. The format is
// chosen by the file extension, case-insensitively (.ply, .pcd, .xyz).
//
// Every malformed input throws ugrasp::InputError whose message names the file and the line,
// header field, or point index: missing or unreadable file, malformed header, truncated body,
// counts that do not match the data, NaN/Inf coordinates, unknown property types, no x/y/z.
// The one exception: PCD points with x, y and z all NaN are skipped and counted
// (PointCloud::skipped_nan_points), as depth cameras write them for missing depth.
//
// Thread-safety: all functions are reentrant; they share no state. Writers write atomically
// (ugrasp::io::write_file_atomically): a failed write never leaves a partial file.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "ugrasp/core/pose.hpp"

namespace ugrasp {

/// A measured point cloud. Satisfies ugrasp::PointSet (core/point_set.hpp).
struct PointCloud {
  /// Points in metres, in the frame the file states (the world/robot frame for ugrasp tools).
  std::vector<Vec3> points;
  /// The sensor pose when the file records one (PCD "VIEWPOINT tx ty tz qw qx qy qz"; PLY: the
  /// comment ugrasp writes, or a PCL-style "camera" element's view_px/py/pz). Its translation
  /// is the viewpoint that the visibility test uses.
  std::optional<Pose> viewpoint;
  /// Points of a PCD file whose x, y and z were all NaN, left out by the reader: the pixels
  /// without depth of an organised cloud (WIDTH x HEIGHT) from a depth camera. A point with
  /// only some coordinates NaN, or any NaN in PLY or .xyz, is an error instead.
  std::size_t skipped_nan_points = 0;

  std::size_t size() const { return points.size(); }
  bool empty() const { return points.empty(); }
  const Vec3& point(std::size_t i) const { return points[i]; }
};

namespace io {

enum class CloudFormat { kPly, kPcd, kXyz };

/// The format of `path` from its extension (case-insensitive); InputError naming the path for
/// any other extension.
CloudFormat cloud_format_from_path(const std::string& path);

struct CloudReadOptions {
  /// Drop points with a NaN/Inf coordinate instead of rejecting the file (PCL writes NaN
  /// points in organised clouds). Default false: a non-finite coordinate is an InputError.
  bool skip_non_finite = false;
};

/// Reads the cloud at `path`, format by extension.
PointCloud read_point_cloud(const std::string& path, const CloudReadOptions& options = {});

/// Parses a cloud held in memory; `name` is used in error messages in place of the file name.
PointCloud parse_point_cloud(std::string_view contents, CloudFormat format, const std::string& name,
                             const CloudReadOptions& options = {});

struct CloudWriteOptions {
  /// Binary (PLY binary_little_endian, PCD DATA binary) or text. Ignored for .xyz (always text).
  bool binary = true;
  /// Coordinates as double (PLY "double", PCD SIZE 8) instead of float. Text output writes the
  /// shortest representation that reads back to the same float/double.
  bool double_precision = false;
};

/// The file contents for `cloud` in `format`. InputError if a coordinate is NaN/Inf.
std::string format_point_cloud(const PointCloud& cloud, CloudFormat format,
                               const CloudWriteOptions& options = {});

/// Writes `cloud` to `path` atomically, format by extension.
void write_point_cloud(const std::string& path, const PointCloud& cloud,
                       const CloudWriteOptions& options = {});

}  // namespace io
}  // namespace ugrasp
