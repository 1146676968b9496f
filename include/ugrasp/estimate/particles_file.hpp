// particles.json (`"format": "ugrasp.particles/1"`, the file `ugrasp estimate` writes; every
// field is described in docs/estimate.md): the writer, its strict inverse for the grasp and plan
// stages, and a PLY picture of the particles as small coordinate frames coloured by weight
// (red = low, blue = high, the paper's convention) for MeshLab or Open3D.
//
// The writers return the file contents; the caller writes them (atomically, see
// io/output_file.hpp). The reader accepts what the writer produces (in any key order or layout)
// and rejects anything else with an InputError naming the file and the field (e.g.
// "particles[17].weight").
// nlohmann/json stays inside the .cpp.
//
// Thread-safety: pure functions. Lifetime: the results own their data.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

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

/// A cluster as particles.json records it (§3.3).
struct ParticleFileCluster {
  std::size_t size = 0;
  double weight = 0.0;  // as written (a fraction of the file's total weight)
  Pose mean;
  bool kept = false;
};

/// What the grasp and plan stages need from particles.json, read back exactly: every number is
/// the double the writer held (shortest round-trip digits), so a file read back gives the
/// estimate's poses and weights bit for bit.
struct ParticleFile {
  std::string path;               // the file (or the label given to parse_particles_json)
  std::string shape;              // parameters.shape, the SPEC as given
  std::string shape_description;  // parameters.shape_description, e.g. "box:0.055,0.035,0.085"
  std::string cloud;              // parameters.cloud
  Vec3 viewpoint = Vec3::Zero();  // parameters.viewpoint (world frame)
  std::uint64_t seed = 0;         // parameters.seed
  /// Heaviest first, as in the file; weights sum to 1 (see parse_particles_json). `ball` is not
  /// recorded in the file and reads as 0; a log_likelihood written as null reads as -infinity.
  std::vector<Particle> particles;
  /// Per particle: index into `clusters`, -1 for the negligible tail.
  std::vector<int> cluster;
  std::vector<ParticleFileCluster> clusters;
  Particle best;  // "best", weight scaled like the particles'
  Pose mean;      // "mean": mean pose of the kept cluster
  /// mean.covariance, (x, y, z, rx, ry, rz), rotation as the world-frame rotation vector about
  /// the mean.
  Mat6 mean_covariance = Mat6::Zero();
  double kept_weight = 0.0;
  bool ready_to_grasp = false;
  std::string readiness_reason;
  RotationFold rotation_fold = RotationFold::kNone;
  BallRadius final_radius;  // the set's resolution δ_N

  /// Whether particle i belongs to a kept cluster (the particles the mean describes).
  bool kept(std::size_t i) const {
    const int c = cluster.at(i);
    return c >= 0 && clusters[static_cast<std::size_t>(c)].kept;
  }
};

/// Reads particles.json (read_particles_file) or its text (parse_particles_json; `label` names
/// it in messages). Strict: "format" must be "ugrasp.particles/1"; at least one particle; each
/// needs position (3 finite numbers), orientation (4 finite numbers of non-zero norm, normalised
/// unless already unit to within 4 ulp), a finite weight >= 0, log_likelihood (a number or null)
/// and an integer cluster in [-1, clusters); weights in non-increasing order; their sum must be 1
/// within 1e-9. The weights are then divided by their (compensated) sum unless it is already 1
/// within N·2⁻⁵² — the rounding of one normalisation of N weights, which the writer's own sum
/// carries — so that a file written by particles_json reads back bit for bit. Malformed JSON is
/// reported with its line, column and byte. Fields not listed above are not read. Throws
/// InputError(label or path, "<field>: <problem>").
ParticleFile read_particles_file(const std::string& path);
ParticleFile parse_particles_json(const std::string& text, const std::string& label);

/// Checks that `file` was estimated for the shape described by `shape_description` (compare
/// with ugrasp::describe(shape), include/ugrasp/shape/any_shape.hpp): the two strings must be
/// equal, otherwise InputError(where, ...) quoting both.
void check_particles_shape(const ParticleFile& file, const std::string& shape_description,
                           const std::string& where);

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
