#include "tools/eval/streamed_evaluation.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <deque>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "tools/eval/alignment.h"

namespace balins::eval {
namespace {

// Pass 0: what one file holds.
struct FileScan {
  std::size_t poses = 0;
  StampedPose first, last;
};

FileScan scan(const std::string& path) {
  FileScan s;
  TumReader reader(path);
  StampedPose p;
  while (reader.next(&p)) {
    if (s.poses++ == 0) s.first = p;
    s.last = p;
  }
  return s;
}

// The association of associateByTime replayed over the files: on_match(gt,
// est) for each match, in time order. The file with fewer poses (the
// estimate on a tie) is the base; the nearest pose of the other moves
// forward monotonically, the earlier one kept on an exact tie.
template <class OnMatch>
void forEachMatch(const std::string& gt_path, const std::string& est_path, bool gt_is_base, double max_dt,
                  OnMatch on_match) {
  TumReader base(gt_is_base ? gt_path : est_path), other(gt_is_base ? est_path : gt_path);
  StampedPose b, current, ahead;
  if (!other.next(&current)) return;
  bool has_ahead = other.next(&ahead);
  while (base.next(&b)) {
    while (has_ahead && std::abs(ahead.t - b.t) < std::abs(current.t - b.t)) {
      current = ahead;
      has_ahead = other.next(&ahead);
    }
    if (std::abs(current.t - b.t) > max_dt) continue;
    if (gt_is_base) {
      on_match(b, current);
    } else {
      on_match(current, b);
    }
  }
}

// Pass 1.
struct MatchScan {
  std::size_t count = 0;
  double max_dt = 0.0;
  double gt_path_length = 0.0;
  StampedPose gt_first, est_first, gt_last, est_last;
  Eigen::Vector3d sum_est = Eigen::Vector3d::Zero(), sum_gt = Eigen::Vector3d::Zero();
};

// One error series over passes 3 to 5 (computeStatistics' numbers).
class SeriesStatistics {
 public:
  void addMoments(double e) {
    ++count_;
    sum_ += e;
    sum_sq_ += e * e;
    min_ = std::min(min_, e);
    max_ = std::max(max_, e);
  }
  void startSpread() {
    mean_ = count_ > 0 ? sum_ / double(count_) : 0.0;
    histogram_.assign(kMedianBins, 0);
  }
  void addSpread(double e) {
    var_sum_ += (e - mean_) * (e - mean_);
    ++histogram_[bin(e)];
  }
  // Finds the bins of the middle ranks (count - 1) / 2 and count / 2.
  void startMedian() {
    if (count_ == 0) return;
    const std::size_t ranks[2] = {(count_ - 1) / 2, count_ / 2};
    for (int r = 0; r < 2; ++r) {
      std::size_t below = 0, b = 0;
      while (below + histogram_[b] <= ranks[r]) below += histogram_[b++];
      middle_bin_[r] = b;
      rank_in_bin_[r] = ranks[r] - below;
    }
    histogram_.clear();
    histogram_.shrink_to_fit();
  }
  void addMedian(double e) {
    const std::size_t b = bin(e);
    for (int r = 0; r < 2; ++r) {
      if (b == middle_bin_[r]) in_bin_[r].push_back(e);
    }
  }
  ErrorStatistics result() {
    ErrorStatistics s;
    s.count = count_;
    if (count_ == 0) return s;
    const double n = double(count_);
    s.mean = mean_;
    s.rmse = std::sqrt(sum_sq_ / n);
    s.std = std::sqrt(var_sum_ / n);
    s.min = min_;
    s.max = max_;
    double middle[2];
    for (int r = 0; r < 2; ++r) {
      std::vector<double>& v = in_bin_[r];
      std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(rank_in_bin_[r]), v.end());
      middle[r] = v[rank_in_bin_[r]];
    }
    s.median = count_ % 2 ? middle[0] : 0.5 * (middle[0] + middle[1]);
    return s;
  }

 private:
  std::size_t bin(double e) const {
    if (!(max_ > min_)) return 0;
    return std::min(kMedianBins - 1, static_cast<std::size_t>((e - min_) / (max_ - min_) * double(kMedianBins)));
  }
  std::size_t count_ = 0;
  double sum_ = 0.0, sum_sq_ = 0.0, var_sum_ = 0.0, mean_ = 0.0;
  double min_ = std::numeric_limits<double>::infinity(), max_ = -std::numeric_limits<double>::infinity();
  std::vector<std::uint64_t> histogram_;
  std::size_t middle_bin_[2] = {0, 0}, rank_in_bin_[2] = {0, 0};
  std::vector<double> in_bin_[2];
};

// The RPE segments of computeRpe over matched pairs arriving in time order:
// for each length, the start i (every stride-th pair) ends at the first
// pair j whose ground-truth distance exceeds d_i + length. Only the pairs
// from the oldest waiting start on are kept.
class RpeWindow {
 public:
  RpeWindow(const std::vector<double>& lengths, std::size_t stride)
      : lengths_(lengths), stride_(stride), next_start_(lengths.size(), 0) {}

  // emit(length index, segment error) for the segments ending at this pair.
  template <class Emit>
  void add(const StampedPose& gt, const StampedPose& est, Emit emit) {
    distance_ += count_ > 0 ? (gt.p_w_b - last_gt_.p_w_b).norm() : 0.0;
    last_gt_ = gt;
    window_.push_back({gt, est, distance_});
    ++count_;
    for (std::size_t l = 0; l < lengths_.size(); ++l) {
      while (next_start_[l] < count_ && distance_ > at(next_start_[l]).distance + lengths_[l]) {
        const Pair& s = at(next_start_[l]);
        emit(l, rpeSegmentError(s.gt, gt, s.est, est, lengths_[l]));
        next_start_[l] += stride_;
      }
    }
    const std::size_t oldest = *std::min_element(next_start_.begin(), next_start_.end());
    while (front_index_ < oldest && !window_.empty()) {
      window_.pop_front();
      ++front_index_;
    }
  }

 private:
  struct Pair {
    StampedPose gt, est;
    double distance = 0.0;
  };
  const Pair& at(std::size_t index) const { return window_[index - front_index_]; }

  std::vector<double> lengths_;
  std::size_t stride_;
  std::vector<std::size_t> next_start_;
  std::deque<Pair> window_;
  std::size_t front_index_ = 0, count_ = 0;
  double distance_ = 0.0;
  StampedPose last_gt_;
};

class StreamedEvaluation {
 public:
  StreamedEvaluation(const std::string& gt_path, const std::string& est_path, const EvaluationOptions& options)
      : gt_path_(gt_path), est_path_(est_path), options_(options) {}

  EvaluationResult run() {
    checkEvaluationOptions(options_);
    const FileScan gt = scan(gt_path_), est = scan(est_path_);
    result_.options = options_;
    result_.gt_poses = gt.poses;
    result_.est_poses = est.poses;
    result_.end_to_end_m = (est.last.p_w_b - est.first.p_w_b).norm();
    result_.gt_end_to_end_m = (gt.last.p_w_b - gt.first.p_w_b).norm();
    gt_is_base_ = gt.poses < est.poses;
    const MatchScan m = scanMatches();
    if (m.count < 3) throw std::runtime_error(tooFewMatches(m.count, gt, est));
    fillMatchFigures(m);
    align(m);
    errorStatistics();
    return result_;
  }

 private:
  template <class OnMatch>
  void matches(OnMatch on_match) const {
    forEachMatch(gt_path_, est_path_, gt_is_base_, options_.max_dt, on_match);
  }

  MatchScan scanMatches() const {
    MatchScan m;
    matches([&](const StampedPose& g, const StampedPose& e) {
      if (m.count++ == 0) {
        m.gt_first = g;
        m.est_first = e;
      } else {
        m.gt_path_length += (g.p_w_b - m.gt_last.p_w_b).norm();
      }
      m.gt_last = g;
      m.est_last = e;
      m.max_dt = std::max(m.max_dt, std::abs(g.t - e.t));
      m.sum_est += e.p_w_b;
      m.sum_gt += g.p_w_b;
    });
    return m;
  }

  std::string tooFewMatches(std::size_t count, const FileScan& gt, const FileScan& est) const {
    std::ostringstream msg;
    msg.precision(15);
    msg << "only " << count << " poses associated within max_dt = " << options_.max_dt
        << " s (need 3); ground truth " << gt_path_ << " spans [" << gt.first.t << ", " << gt.last.t
        << "] s, estimate " << est_path_ << " [" << est.first.t << ", " << est.last.t << "] s (same clock?)";
    return msg.str();
  }

  void fillMatchFigures(const MatchScan& m) {
    result_.matched_poses = m.count;
    result_.max_matched_dt = m.max_dt;
    result_.matched_duration = m.gt_last.t - m.gt_first.t;
    result_.gt_path_length = m.gt_path_length;
    // As firstPoseEndDrift: T_gt0 T_est0^-1 applied to the last matched estimate.
    const Eigen::Quaterniond R = m.gt_first.q_w_b * m.est_first.q_w_b.conjugate();
    result_.end_drift_first_pose_m =
        (R * (m.est_last.p_w_b - m.est_first.p_w_b) + m.gt_first.p_w_b - m.gt_last.p_w_b).norm();
  }

  // Pass 2: umeyamaAlignment's centred moments, in its order.
  void align(const MatchScan& m) {
    if (options_.alignment != AlignmentMode::kNone) {
      const Eigen::Vector3d mu_x = m.sum_est / double(m.count), mu_y = m.sum_gt / double(m.count);
      double sigma2_x = 0.0;
      Eigen::Matrix3d sigma_xy = Eigen::Matrix3d::Zero();
      matches([&](const StampedPose& g, const StampedPose& e) {
        const Eigen::Vector3d dx = e.p_w_b - mu_x;
        sigma2_x += dx.squaredNorm();
        sigma_xy += (g.p_w_b - mu_y) * dx.transpose();
      });
      result_.alignment = umeyamaFromMoments(mu_x, mu_y, sigma2_x / double(m.count), sigma_xy / double(m.count),
                                             options_.alignment == AlignmentMode::kSim3);
    }
    result_.alignment_rotation_deg = rotationAngleDeg(Eigen::Quaterniond(result_.alignment.R));
  }

  // Series: ATE, ARE, unaligned ARE, then per length translation and
  // rotation, then translation and rotation over all lengths.
  template <class Visit>
  void forEachError(Visit visit) const {
    const std::size_t lengths = options_.rpe_segment_lengths.size();
    RpeWindow rpe(options_.rpe_segment_lengths, options_.rpe_start_stride);
    matches([&](const StampedPose& g, const StampedPose& e_raw) {
      const StampedPose e = alignedPose(result_.alignment, e_raw);
      visit(0, (e.p_w_b - g.p_w_b).norm());
      visit(1, rotationAngleDeg(g.q_w_b.conjugate() * e.q_w_b));
      visit(2, rotationAngleDeg(g.q_w_b.conjugate() * e_raw.q_w_b));
      rpe.add(g, e, [&](std::size_t l, const RpeSegmentError& s) {
        visit(3 + 2 * l, s.translation_pct);
        visit(4 + 2 * l, s.rotation_deg_per_100m);
        visit(3 + 2 * lengths, s.translation_pct);
        visit(4 + 2 * lengths, s.rotation_deg_per_100m);
      });
    });
  }

  // Passes 3 to 5.
  void errorStatistics() {
    const std::size_t lengths = options_.rpe_segment_lengths.size();
    std::vector<SeriesStatistics> series(5 + 2 * lengths);
    forEachError([&](std::size_t k, double e) { series[k].addMoments(e); });
    for (auto& s : series) s.startSpread();
    forEachError([&](std::size_t k, double e) { series[k].addSpread(e); });
    for (auto& s : series) s.startMedian();
    forEachError([&](std::size_t k, double e) { series[k].addMedian(e); });
    result_.ate_m = series[0].result();
    result_.are_deg = series[1].result();
    result_.are_unaligned_deg = series[2].result();
    for (std::size_t l = 0; l < lengths; ++l) {
      RpeStatistics r;
      r.segment_length = options_.rpe_segment_lengths[l];
      r.translation_pct = series[3 + 2 * l].result();
      r.rotation_deg_per_100m = series[4 + 2 * l].result();
      result_.rpe.push_back(r);
    }
    result_.rpe_translation_pct = series[3 + 2 * lengths].result();
    result_.rpe_rotation_deg_per_100m = series[4 + 2 * lengths].result();
  }

  std::string gt_path_, est_path_;
  EvaluationOptions options_;
  bool gt_is_base_ = false;
  EvaluationResult result_;
};

}  // namespace

EvaluationResult evaluateTrajectoryFiles(const std::string& gt_path, const std::string& est_path,
                                         const EvaluationOptions& options) {
  return StreamedEvaluation(gt_path, est_path, options).run();
}

}  // namespace balins::eval
