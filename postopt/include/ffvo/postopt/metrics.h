// Trajectory error metrics as evo (MichaelGrupp/evo) computes them: APE after Umeyama
// alignment, RPE over frame or path-length deltas, and evo's statistics. The semantics (which
// pairs, which error, which order of operations) are written out in docs/eval.md.
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "ffvo/postopt/sim3.h"
#include "ffvo/postopt/trajectory_io.h"
#include "ffvo/runtime/json.h"

namespace ffvo::postopt {

enum class Alignment { kNone, kSE3, kSim3, kScaleOnly };
enum class PoseRelation { kTranslation, kRotationAngleDeg, kRotationAngleRad, kFull, kRotationPart };
enum class DeltaUnit { kFrames, kMeters };

Alignment parse_alignment(const std::string& s);        // none | se3 | sim3 | scale
PoseRelation parse_pose_relation(const std::string& s);  // trans | angle_deg | angle_rad | full | rot_part
const char* alignment_name(Alignment a);
const char* pose_relation_name(PoseRelation r);

// evo's statistics of an error array: rmse, mean, median (numpy: mean of the two middle values
// for even counts), std (population, ddof = 0), min, max, sse.
struct ErrorStats {
  size_t n = 0;
  double rmse = 0, mean = 0, median = 0, std = 0, min = 0, max = 0, sse = 0;
};
ErrorStats error_stats(const std::vector<double>& errors);  // throws on an empty array
// {n, rmse, mean, median, std, min, max, sse}: the form of every metrics JSON file.
Json error_stats_json(const ErrorStats& s);

// Timestamp association exactly as evo's sync.associate_trajectories: every stamp of the
// shorter trajectory (the estimate when lengths are equal) takes the nearest stamp of the longer
// one (first on ties, after adding `est_offset` to the estimate's stamps); a pair is kept when
// |diff| <= max_diff. A stamp of the longer trajectory may be used more than once, as in evo.
// Returns the two trajectories reduced to the matched pairs; throws when nothing matches.
std::pair<Trajectory, Trajectory> associate_by_time(const Trajectory& ref, const Trajectory& est,
                                                    double max_diff = 0.01,
                                                    double est_offset = 0.0);

// Umeyama on positions (est -> ref), as evo's PoseTrajectory.align. `n_first` > 0 uses only the
// first n poses. Returns the transform (scale 1 for SE(3); rotation I, t 0 for scale-only).
Sim3 alignment_transform(const Trajectory& est, const Trajectory& ref, Alignment a,
                         size_t n_first = 0);
// Applies it the way evo does: positions scaled, then the rigid part left-multiplied.
Trajectory apply_alignment(const Trajectory& est, const Sim3& S);

// Per-pose absolute errors (est already aligned): translation = |p_est - p_ref|; the others
// use E = est^-1 * ref.
std::vector<double> ape_errors(const Trajectory& ref, const Trajectory& est, PoseRelation r);

// evo's pair selection. Frames: consecutive (0,d),(d,2d).. or all (i,i+d). Meters, consecutive:
// walk the trajectory accumulating path length; every pose at which the running length reaches
// delta is an id (the running length restarts there); pairs are consecutive ids - note the first
// id is NOT frame 0. Meters, all pairs: for each i the j > i whose path length from i is
// nearest to delta, kept when within rel_tol * delta (path lengths as differences of the running
// sum, as evo >= 2019; evo 2018 binary-searched per-slice sums - same pairs barring exact ties).
// Pairs come from `t`: evo uses the estimate by default, the reference with
// --pairs_from_reference; evo 2018's rpe-for-each used the reference (docs/eval.md).
using IdPairs = std::vector<std::pair<size_t, size_t>>;
IdPairs rpe_pairs(const Trajectory& t, double delta, DeltaUnit unit, bool all_pairs,
                  double rel_tol = 0.1);
// E_ij = (Q_i^-1 Q_j)^-1 (P_i^-1 P_j) with Q reference, P estimate.
std::vector<double> rpe_errors(const Trajectory& ref, const Trajectory& est, const IdPairs& pairs,
                               PoseRelation r);

// The rotation angle evo reports (scipy Rotation.from_matrix(...).magnitude()).
double evo_rotation_angle(const Eigen::Matrix3d& R);
// Total path length of the positions.
double path_length(const Trajectory& t);

}  // namespace ffvo::postopt
