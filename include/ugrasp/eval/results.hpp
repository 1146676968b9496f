// The evaluation's files and statistics: per-scene rows (CSV, JSON), the aggregate (JSON: success
// per method with 95 % Wilson intervals, the paired sign tests of robust against each single
// estimate, the pose errors of the best particle and of ICP, truth coverage, success versus point
// count, per object), time per stage (JSON), a Markdown
// report and PNG plots; shards (`--shard K/N` takes the scenes with index % N == K - 1) and
// their merge. The aggregate is computed from the rows alone, in index order, so merging the
// shards of a run gives byte for byte the aggregate of the unsharded run; timings are kept out
// of it (timing.json) because they are not reproducible. Formats: docs/eval.md.
//
// Thread-safety: all functions are reentrant. Lifetime: values only.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "ugrasp/eval/evaluate.hpp"

namespace ugrasp::eval {

struct Shard {
  int k = 1, n = 1;  ///< 1 <= k <= n
};
/// "K/N" with 1 <= K <= N <= 10^6; InputError(what, ...) otherwise.
Shard parse_shard(const std::string& text, const std::string& what);
inline bool in_shard(int index, Shard s) { return index % s.n == s.k - 1; }

/// What makes a run: equal parameters are required to merge.
struct RunParameters {
  std::uint64_t seed = 2014;
  int scenes = 0;  ///< scene indices 0 .. scenes-1 before sharding
  std::vector<std::string> objects;
  EvalOptions options;  ///< threads is not recorded (it does not change the rows)
};

struct EvalRun {
  RunParameters parameters;
  int shard_count = 1;
  std::vector<int> shards;     ///< the K of each shard held, ascending
  std::vector<SceneRow> rows;  ///< ascending index
};

/// The 95 % Wilson score interval of k successes in n trials ({0, 1} for n = 0).
std::pair<double, double> wilson_interval(int k, int n);
/// Exact two-sided sign test: P of a split at least as uneven as (a, b) under p = 1/2.
double sign_test_p(int a, int b);
/// Point-count bins of the success-versus-points table: [8, 11], [12, 15], [16, 19], [20, 25];
/// for stereo clouds (any size from kMinStereoPoints on) [8, 15], [16, 31], [32, 63], [64, 10^6].
std::vector<std::pair<int, int>> point_bins(bool stereo = false);

std::string rows_csv(const EvalRun& run);
std::string rows_json(const EvalRun& run);
std::string aggregate_json(const EvalRun& run);
std::string timing_json(const EvalRun& run);
/// The report: parameters, `command`, the comparison table, per object, the two single
/// estimates' pose errors, success versus points, coverage, the scenes where best-particle or
/// ICP succeeds and robust fails, timings.
std::string results_markdown(const EvalRun& run, const std::string& command);

/// Writes rows.csv, rows.json, aggregate.json, timing.json, results.md,
/// success_vs_points.png and time_per_stage.png into `dir` (created if missing).
void write_run(const EvalRun& run, const std::string& dir, const std::string& command);

/// Reads `dir`/rows.json; InputError names the file and the field.
EvalRun read_run(const std::string& dir);
/// Combines runs of equal parameters and shard count with disjoint shards; InputError names
/// the directory (dirs[i] for runs[i]) and the field that differs.
EvalRun merge_runs(const std::vector<EvalRun>& runs, const std::vector<std::string>& dirs);

}  // namespace ugrasp::eval
