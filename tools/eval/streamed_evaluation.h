// evaluateTrajectory (trajectory_metrics.h) on two TUM files, in memory that
// does not grow with their length: the files are read again for each pass
// instead of being held, so that `balins run` on a long sequence needs no
// more memory at the end than at the start.
//
// Passes, each a replay of the association (associateByTime's rule) over
// both files: (0) pose counts, first and last poses; (1) the matches'
// count, largest dt, first and last pair, path length and position sums;
// (2) the centred moments of the alignment (umeyamaFromMoments); then for
// the errors (ATE, ARE, unaligned ARE, RPE per length and over all lengths)
// (3) count, sums, min, max, (4) the spread about the mean and a histogram
// of kMedianBins bins over [min, max], (5) the values of the bins holding
// the middle ranks, which give the exact median. RPE segments come from a
// sliding window of the matched poses within the longest segment length
// of path (what it holds grows with that path, not with the run).
//
// The numbers equal evaluateTrajectory's up to the order of summation of
// the RPE over all lengths (there, length after length; here, in time
// order). pose_errors, gt_matched and est_aligned are left empty (the
// plots, which need them, read the files with evaluateTrajectory).
#pragma once

#include <string>

#include "tools/eval/trajectory_metrics.h"

namespace balins::eval {

constexpr std::size_t kMedianBins = 4096;

// Throws as evaluateTrajectory, and std::runtime_error naming the file and
// line for a bad TUM line.
EvaluationResult evaluateTrajectoryFiles(const std::string& gt_path, const std::string& est_path,
                                         const EvaluationOptions& options = {});

}  // namespace balins::eval
