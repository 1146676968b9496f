// Force closure and the Ferrari-Canny ε metric of a grasp (paper §4.1.2, test (2): "the grasp
// must be stable (force-closure criterion)"), with Coulomb friction and linearised cones.
//
// Contact i at p_i with inward normal n_i = −normal_i and tangents t1, t2 has m cone edges
//   f_ij = n_i + μ (cos θ_j t1 + sin θ_j t2),  θ_j = 2πj/m,  j = 0..m−1,
// each with a unit normal component (a contact force of unit normal magnitude; GraspIt! and
// Dex-Net build their cones the same way), and primitive wrenches
//   w_ij = [f_ij ; (p_i − c) × f_ij / λ]
// about the object centre c, torque divided by the length λ (the object's bounding radius, as
// GraspIt! divides by the object's maximum radius) so that forces and torques are comparable.
// The grasp wrench space is GWS = conv(∪ w_ij), the L1 space of Ferrari & Canny ("Planning
// optimal grasps", ICRA 1992): the wrenches the contacts can exert with normal forces summing to
// at most 1. The grasp is in force closure when 0 lies in the interior of the GWS, and
//   ε = min over unit u of max_ij u·w_ij
// is the radius of the largest origin-centred ball inside it; computed with Qhull as the least
// distance from 0 to a hull facet's plane. t1 is the part of the lever arm p_i − c orthogonal to
// n_i (so ε does not change when the contacts and the centre move rigidly together), or, when
// that part is shorter than 1e-6 λ, the world axis least aligned with n_i.
//
// Soft fingers add, per contact, the two generators [n_i ; (p_i − c) × n_i / λ ± γ n_i]: a unit
// normal force with the largest torsion about the normal it can carry, γ = torsion_ratio (a
// torsional friction length divided by λ). With the cone edges they span the bipyramid inscribed
// in the elliptic soft-finger model (f_t/μ)² + (τ_n/γ)² ≤ f_n². Torsion thus needs a normal
// force, unlike Dex-Net's pure-torsion generators [0 ; ±γ n_i], which resist torsion without
// squeezing.
//
// The verdict: force closure only when ε > kClosureMargin (1e-6 in wrench units, a millionth of
// the unit normal force; nearer the boundary rounding decides). Qhull in 6-D costs milliseconds
// per grasp (docs/force_closure.md), so in_force_closure reaches the same verdict by cheaper
// exact steps, each with a certificate checked in floating point:
//  1. degenerate: the wrenches' affine hull is thinner than the margin in some direction (every
//     2-contact point grasp; every grasp whose contacts share one normal, as all its wrenches
//     have n·f = 1), so no ball wider than the margin fits;
//  2. open: a direction u with u·w_ij ≤ kClosureMargin·|u| for every wrench (from 4 Gilbert
//     iterations towards the hull point nearest 0, else from the dual of step 3), so ε ≤ margin;
//  3. closed: the linear programme max s s.t. Σ λ_j w_j = 0, Σ λ_j = 1, λ_j ≥ s (a qualitative
//     LP test like Liu's, IEEE T-RA 15(1), 1999), whose solution bounds ε from below by
//     (sσ − |r|)/(1 + sN), σ ≤ the smallest singular value of the wrenches, r the residual; a
//     bound above the margin proves closure.
// Qhull decides only what none of these proves (1 in 10,000 random box grasps).
// evaluate_force_closure takes the same steps but skips Qhull only for grasps proved degenerate or
// open: ε needs the hull.
//
// Thread-safety: every function is safe to call from many threads at once (each call uses its
// own reentrant Qhull instance, libqhull_r, and a per-thread null stream for Qhull's messages).
// Lifetime: nothing is kept after a call returns.
#pragma once

#include <span>
#include <vector>

#include "ugrasp/core/pose.hpp"

namespace ugrasp::grasp {

/// 0 must be at least this far inside the grasp wrench space for force closure (see above).
inline constexpr double kClosureMargin = 1e-6;

/// One hand-object contact, world frame.
struct ContactPoint {
  Vec3 point;   ///< on the object surface (m)
  Vec3 normal;  ///< the object's outward surface normal at `point` (normalised here if it is not)
};

struct FrictionModel {
  /// Coulomb friction coefficient. Range (0, 2]; default 0.5 (the paper gives no value; 0.5 is
  /// Dex-Net's mean friction coefficient).
  double mu = 0.5;
  /// Edges m of each linearised cone (the inscribed m-gon: its tangential reach is μ cos(π/m)
  /// in the worst direction, 0.92 μ at 8). Range [3, 64]; default 8 (GraspIt!, Dex-Net).
  int cone_edges = 8;
  /// Add torsional friction about each contact normal (soft-finger model, header comment).
  /// Default false: point contacts with friction, as in the paper.
  bool soft_finger = false;
  /// γ: the largest torsional moment per unit normal force, divided by λ. Range (0, 1]; default
  /// 0.05: a fingertip patch of radius a under uniform pressure carries (2/3) μ a of torsion per
  /// unit normal force, 2.5 mm at μ = 0.5 and a = 7.5 mm, i.e. 0.05 of a 5 cm bounding radius.
  /// Used only with soft_finger.
  double torsion_ratio = 0.05;
};

struct ForceClosureResult {
  /// 0 strictly inside the grasp wrench space (ε > kClosureMargin), the hull full 6-D.
  bool force_closure = false;
  /// Ferrari-Canny ε (L1 / Q1): radius of the largest origin-centred ball in the GWS, in wrench
  /// units (unit normal force; torque / λ). 0 when not force closure.
  double epsilon = 0.0;
  /// 6-D volume of the GWS (a secondary metric); 0 when not force closure.
  double volume = 0.0;
  /// The wrenches' affine hull is not 6-D: the smallest singular value of the centred wrenches
  /// is ≤ kClosureMargin or ≤ 1e-6 of the largest, Qhull refused them as flat, or there are no
  /// contacts. Implies no force closure.
  bool degenerate = false;
  /// Number of primitive wrenches (contacts × (cone_edges + 2 if soft_finger)).
  int wrenches = 0;
};

/// Throws InputError("friction model", ...) naming the field when a value is out of range.
void validate(const FrictionModel& model);

/// The primitive wrenches w_ij, contact by contact, cone edges in order of θ_j, then (soft
/// fingers) the +γ and −γ torsion generators. `torque_scale` λ > 0 (m). Throws InputError for an
/// invalid model or λ, and for a non-finite contact or a normal shorter than 1e-12 (naming the
/// contact's index).
std::vector<Vec6> grasp_wrenches(std::span<const ContactPoint> contacts, const Vec3& centre,
                                 double torque_scale, const FrictionModel& model = {});

/// True when a unit direction u with u·w ≤ kClosureMargin for every wrench was found within
/// `iterations` steps of Gilbert's algorithm towards the hull point nearest 0: a proof that the
/// set is not in force closure. False is inconclusive. An empty set is separable.
bool separable_from_origin(std::span<const Vec6> wrenches, int iterations = 32);

/// Force closure, ε and volume of conv(wrenches) with Qhull after step 1 alone (no screens).
/// Never throws; non-finite wrenches come out degenerate.
ForceClosureResult evaluate_wrench_hull(std::span<const Vec6> wrenches);

/// ε and volume of a grasp: grasp_wrenches, steps 1–3 and Qhull. Results are the same as
/// evaluate_wrench_hull(grasp_wrenches(...)) field by field; the screens only save time. No
/// contacts: degenerate, not force closure. Throws InputError as grasp_wrenches does. Costs a
/// Qhull run (milliseconds) for every grasp not proved degenerate or open: use in_force_closure
/// where only the verdict counts.
ForceClosureResult evaluate_force_closure(std::span<const ContactPoint> contacts,
                                          const Vec3& centre, double torque_scale,
                                          const FrictionModel& model = {});

/// The force-closure verdict alone, without ε: steps 1–3, Qhull only when none proves either
/// answer. Equals evaluate_force_closure(...).force_closure except within rounding of the
/// margin, at a few microseconds instead of milliseconds. Throws InputError as grasp_wrenches
/// does.
bool in_force_closure(std::span<const ContactPoint> contacts, const Vec3& centre,
                      double torque_scale, const FrictionModel& model = {});
/// The same verdict for a wrench set (never throws; non-finite wrenches are not closure).
bool in_force_closure(std::span<const Vec6> wrenches);

}  // namespace ugrasp::grasp
