// Writing a pose estimate: particles.json (`"format": "ugrasp.particles/1"`, DESIGN "Command
// line"; every field is described in docs/estimate.md) and a PLY picture of the particles as
// small coordinate frames coloured by weight (red = low, blue = high, the paper's convention)
// for MeshLab or Open3D.
//
// The functions return the file contents; the caller writes them (atomically, see
// io/output_file.hpp). nlohmann/json stays inside the .cpp.
//
// Thread-safety: pure functions.
#pragma once

#include <string>

#include "ugrasp/core/pose.hpp"
#include "ugrasp/estimate/estimate.hpp"

namespace ugrasp::estimate {

/// What particles.json echoes besides the estimate itself.
struct ParticlesFileContext {
  std::string shape;              // the SPEC as given
  std::string shape_description;  // exact dimensions, e.g. "box:0.055,0.035,0.085"
  std::string cloud;              // the cloud file as given
  Vec3 viewpoint = Vec3::Zero();
  std::string viewpoint_source = "--viewpoint";  // or "cloud file"
  EstimateOptions options;
  double total_seconds = 0.0;  // wall time of the whole command, if known
};

/// particles.json text: particles sorted by weight (weights sum to 1), best, mean with the
/// 6×6 covariance in (x, y, z, rx, ry, rz) order, clusters, spread, ready_to_grasp, timing,
/// cap_hit, and the parameters.
std::string particles_json(const PoseEstimate& estimate, const ParticlesFileContext& context);

struct FramesPlyOptions {
  /// Length of each drawn axis (m). Range > 0.
  double axis_length = 0.01;
  /// Width of the thin triangle that draws an axis, as a fraction of axis_length.
  double axis_width = 0.12;
  /// At most this many particles (the heaviest) are drawn; 0 = all.
  std::size_t max_particles = 0;
};

/// Binary little-endian PLY: per particle, three thin triangles (its x, y and z axes) with the
/// particle's colour on every vertex. Colour = weight on a log scale from red (weight <= 1e-6 of
/// the largest) to blue (the largest).
std::string particle_frames_ply(const std::vector<Particle>& particles,
                                const FramesPlyOptions& options = {});

}  // namespace ugrasp::estimate
