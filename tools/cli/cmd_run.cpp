// `balins run`: the BA-LINS estimator on a dataset directory or a ROS1 bag,
// writing a result folder (see kRunUsage).
#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/estimator.h"
#include "core/estimator_config.h"
#include "imu/gravity.h"
#include "solver/lie.h"
#include "core/config/sensor_setup.h"
#include "tools/cli/bag_feed.h"
#include "tools/cli/run_input.h"
#include "tools/cli/run_sensors.h"
#include "tools/cli/line_file.h"
#include "tools/cli/run_recorder.h"
#include "tools/cli/stop_signals.h"
#include "tools/dataset/machine_load.h"
#include "tools/dataset/dataset.h"
#include "tools/dataset/dataset_feed.h"
#include "tools/eval/json_value.h"
#include "tools/eval/metrics_report.h"
#include "tools/eval/streamed_evaluation.h"
#include "tools/eval/trajectory_metrics.h"
#include "tools/eval/tum_trajectory.h"

namespace balins::cli {
namespace {

const char* kRunUsage =
    "usage: balins run DATASET_DIR [--config FILE] --out RESULT_DIR [options]\n"
    "       balins run BAG --sensors SETUP.yaml [--config FILE] --out RESULT_DIR [options]\n"
    "\n"
    "  --config FILE        estimator options (YAML, core/estimator_config.h); over the dataset's\n"
    "                       sensors.yaml or the sensor setup (noise, gravity, extrinsic and t_d guesses);\n"
    "                       its `sensors:` section, if any, is a sensor setup\n"
    "  --sensors FILE       bag input: the sensor setup (docs/sensor_setup.md; presets in configs/sensors/):\n"
    "                       topics, message types, per-point time, accelerometer unit, extrinsic, noise\n"
    "  --model M            ba_lins (default) or ff_lins: overrides the config's `model`\n"
    "  --duration S         use only the first S seconds of IMU data\n"
    "  --lidar-topic T      bag input: LiDAR topic, over the setup's lidar.topic\n"
    "  --imu-topic T        bag input: IMU topic, over the setup's imu.topic\n"
    "  --accel-unit U       m/s^2 or g, over the setup's imu.accel_unit; on a dataset folder only its own unit\n"
    "  --quiet              no progress output\n"
    "\n"
    "RESULT_DIR receives: config.yaml (resolved options), trajectory_realtime.txt (TUM, IMU rate,\n"
    "the causal INS output), trajectory_keyframes.txt (TUM, states leaving the window),\n"
    "states_keyframes.csv (the same keyframes with velocity and biases),\n"
    "calibration.csv (extrinsic and t_d after every solve), timings.csv (per keyframe),\n"
    "events.txt, summary.txt, run.json, and with groundtruth.txt metrics.json (ATE/ARE of the\n"
    "real-time trajectory, format balins-eval/1) and metrics_keyframes.json (docs/result_folder.md).\n"
    "run.json and summary.txt record groundtruth.txt's absolute path (not copied), where\n"
    "`balins plot RESULT_DIR` and `balins eval RESULT_DIR` find it.\n"
    "Trajectories, calibration, timings and events are written as they are produced. SIGINT or\n"
    "SIGTERM stops reading, flushes the window and writes every file (run.json \"interrupted\": true);\n"
    "the exit status is then 130 or 143.\n";

void makeDirectory(const std::string& dir) {
  std::string partial;
  std::stringstream ss(dir);
  std::string part;
  if (!dir.empty() && dir[0] == '/') partial = "/";
  while (std::getline(ss, part, '/')) {
    if (part.empty()) continue;
    partial += part + "/";
    if (::mkdir(partial.c_str(), 0755) != 0 && errno != EEXIST) {
      throw std::runtime_error("cannot create directory " + partial);
    }
  }
}

struct RunArguments {
  std::string input, out, model;
  SensorFlags sensors;  // --sensors, --config, --lidar-topic, --imu-topic, --accel-unit
  double duration = 0.0;
  bool quiet = false;
};

RunArguments parseArguments(int argc, char** argv) {
  RunArguments a;
  auto value = [&](int& i, const char* name) -> std::string {
    if (i + 1 >= argc) throw std::invalid_argument(std::string(name) + " needs a value");
    return argv[++i];
  };
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--config") {
      a.sensors.config_file = value(i, "--config");
    } else if (arg == "--sensors") {
      a.sensors.sensors_file = value(i, "--sensors");
    } else if (arg == "--out") {
      a.out = value(i, "--out");
    } else if (arg == "--model") {
      a.model = value(i, "--model");
    } else if (arg == "--lidar-topic") {
      a.sensors.lidar_topic = value(i, "--lidar-topic");
    } else if (arg == "--imu-topic") {
      a.sensors.imu_topic = value(i, "--imu-topic");
    } else if (arg == "--accel-unit") {
      a.sensors.accel_unit = value(i, "--accel-unit");
    } else if (arg == "--duration") {
      const std::string v = value(i, "--duration");
      char* end = nullptr;
      a.duration = std::strtod(v.c_str(), &end);
      if (end == v.c_str() || *end != '\0' || !(a.duration > 0.0)) {
        throw std::invalid_argument("--duration needs a positive number of seconds, got '" + v + "'");
      }
    } else if (arg == "--quiet") {
      a.quiet = true;
    } else if (!arg.empty() && arg[0] == '-') {
      throw std::invalid_argument("unknown option '" + arg + "' (see --help)");
    } else if (a.input.empty()) {
      a.input = arg;
    } else {
      throw std::invalid_argument("more than one input given ('" + a.input + "', '" + arg + "')");
    }
  }
  if (a.input.empty() || a.out.empty()) throw std::invalid_argument("an input and --out are required (see --help)");
  if (!a.sensors.accel_unit.empty() && a.sensors.accel_unit != "m/s^2" && a.sensors.accel_unit != "g") {
    throw std::invalid_argument("--accel-unit must be m/s^2 or g, got '" + a.sensors.accel_unit + "'");
  }
  return a;
}

void progress(bool quiet, double fraction, const std::string& what) {
  if (!quiet) std::fprintf(stderr, "  [%3.0f%%] %s\n", 100.0 * fraction, what.c_str());
}

// The last keyframe's biases against the initial bias prior (in sigmas of
// the prior, largest axis), and a warning line when one sits beyond
// kBiasWarningSigmas: the prior was too tight for this IMU, or the
// accelerometer's unit or scale is off.
constexpr double kBiasWarningSigmas = 3.0;

std::string biasSummary(const Estimator& estimator, const KeyframeEstimate& last) {
  BiasPrior prior;
  if (!estimator.initialBiasPrior(&prior)) return "";
  constexpr double kDegH = 180.0 / M_PI * 3600.0, kMg = 1.0 / (1e-3 * kStandardGravity);
  const double gyro_sigmas = (last.bg - prior.bg).cwiseAbs().maxCoeff() / prior.gyro_std;
  const double accel_sigmas = (last.ba - prior.ba).cwiseAbs().maxCoeff() / prior.accel_std;
  std::ostringstream os;
  os << std::fixed << std::setprecision(2) << "biases           gyro [" << (kDegH * last.bg).transpose()
     << "] deg/h, accel [" << (kMg * last.ba).transpose() << "] mg at the last keyframe; from the initial prior "
     << gyro_sigmas << " and " << accel_sigmas << " sigma (prior 1 sigma " << kDegH * prior.gyro_std << " deg/h, "
     << kMg * prior.accel_std << " mg)\n";
  const auto warn = [&](const char* name, double sigmas, const char* keys) {
    if (sigmas <= kBiasWarningSigmas) return;
    os << "WARNING          the " << name << " bias estimate is " << sigmas << " sigma from its initial prior: the"
       << " prior is too tight for this IMU (" << keys << "), or the data's unit or scale is off\n";
  };
  warn("gyro", gyro_sigmas, "priors.gyro_bias_std, imu.gyro_bias_std_deg_h");
  warn("accelerometer", accel_sigmas, "priors.accel_bias_std, imu.accel_turn_on_bias_mg");
  return os.str();
}

// The share of window solves that ended on a tolerance before their
// iteration caps; a capped window has not converged (see timings.csv).
double convergedFraction(const EstimatorStatistics& st) {
  return st.solved_windows > 0 ? static_cast<double>(st.converged_windows) / st.solved_windows : std::nan("");
}

std::string convergenceSummary(const EstimatorStatistics& st, double iterations_per_window) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(1) << iterations_per_window << " LM iterations per window; "
     << st.converged_windows << " of " << st.solved_windows
     << " windows converged before their iteration caps (" << 100.0 * convergedFraction(st) << " %); the first step"
     << " (before the outlier culling) in " << st.first_step_converged_windows;
  return os.str();
}

// The first lines of summary.txt after SIGINT / SIGTERM.
std::string interruptionSummary(double duration, bool initialized) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(3) << "INTERRUPTED      by " << (stopSignal() == SIGINT ? "SIGINT" : "SIGTERM")
     << " after " << duration << " s of data; the results cover that part"
     << (initialized ? "" : " (the initialization had not finished: no trajectory)") << "\n";
  return os.str();
}

// What the SE(3) fit did to the real-time trajectory: on a short path its
// rotation can exceed the estimate's own attitude error, which the
// unaligned ARE then shows.
std::string alignmentSummary(const eval::EvaluationResult& rt) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(4) << "unaligned        real-time ARE " << rt.are_unaligned_deg.rmse
     << " deg (RMSE); the SE(3) fit rotates the estimate by " << rt.alignment_rotation_deg << " deg and moves it by "
     << rt.alignment.t.norm() << " m; end drift from the first pose " << rt.end_drift_first_pose_m << " m\n";
  return os.str();
}

std::string jsonNumber(double v) {
  if (!std::isfinite(v)) return "null";
  std::ostringstream os;
  os << std::setprecision(10) << v;
  return os.str();
}

// run.json's CPU-time figures (Table V of `balins ablate`; wall time varies
// with the machine's load) and the alignment's effect on the ARE, each line
// starting with ",\n" to follow the keys before it.
std::string cpuTimeJson(double estimator_cpu_s, double duration, double lidar_rate, int keyframes,
                        int num_threads, double other_load_cores) {
  std::ostringstream os;
  os << ",\n  \"estimator_cpu_s\": " << jsonNumber(estimator_cpu_s) << ",\n  \"estimator_threads\": " << num_threads
     << ",\n  \"other_load_cores\": " << jsonNumber(other_load_cores)
     << ",\n  \"cpu_ms_per_keyframe\": " << jsonNumber(keyframes > 0 ? 1e3 * estimator_cpu_s / keyframes : std::nan(""))
     << ",\n  \"cpu_equivalent_fps\": "
     << jsonNumber(estimator_cpu_s > 0.0 ? duration / estimator_cpu_s * lidar_rate : std::nan(""));
  return os.str();
}

std::string alignmentJson(const eval::EvaluationResult* rt) {
  std::ostringstream os;
  os << ",\n  \"are_unaligned_deg\": " << jsonNumber(rt ? rt->are_unaligned_deg.rmse : std::nan(""))
     << ",\n  \"alignment_rotation_deg\": " << jsonNumber(rt ? rt->alignment_rotation_deg : std::nan(""))
     << ",\n  \"end_drift_first_pose_m\": " << jsonNumber(rt ? rt->end_drift_first_pose_m : std::nan(""));
  return os.str();
}

}  // namespace

int runRun(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--help" || std::string(argv[i]) == "-h") {
      std::printf("%s", kRunUsage);
      return 0;
    }
  }
  const RunArguments args = parseArguments(argc, argv);
  const bool is_bag = detectInput(args.input) == InputKind::kRos1Bag;

  // Options: defaults, then the dataset's sensors.yaml or the bag's sensor
  // setup, then the config file.
  EstimatorOptions options;
  dataset::Dataset ds;
  config::SensorSetup setup;
  bool has_dataset = false;
  if (!is_bag) {
    dataset::DatasetReadOptions read;
    read.hold_samples = false;  // read as fed: a long run holds no per-sample data
    ds = dataset::Dataset::open(args.input, read);
    has_dataset = true;
    checkFlagsForDataset(args.sensors, ds.sensors().accel_unit);
    dataset::applySensors(ds.sensors(), &options);
  } else {
    setup = resolveSensorSetup(args.sensors);
    applySensorSetup(setup, &options);
  }
  if (!args.sensors.config_file.empty()) options = loadEstimatorConfig(args.sensors.config_file, options);
  if (!args.model.empty()) options.model = parseMeasurementModel(args.model);
  validate(options);
  std::vector<std::string> warnings = is_bag ? defaultSensorWarnings(setup, options) : std::vector<std::string>{};

  makeDirectory(args.out);
  const std::string dir = args.out + "/";
  eval::writeTextFile(dir + "config.yaml", estimatorConfigToYaml(options));
  if (is_bag) eval::writeTextFile(dir + "sensor_setup.yaml", config::sensorSetupToYaml(setup));
  if (!args.quiet) {
    std::fprintf(stderr, "run %s: model %s, window %d -> %s\n", args.input.c_str(), toString(options.model),
                 options.window_size, args.out.c_str());
    if (has_dataset) {
      for (const std::string& n : ds.notes()) std::fprintf(stderr, "  %s\n", n.c_str());
    }
    for (const std::string& w : warnings) std::fprintf(stderr, "  WARNING %s\n", w.c_str());
  }

  Estimator estimator(options);
  RunRecorder recorder(args.out, options, args.quiet);
  recorder.attach(estimator);
  installStopHandlers();
  const auto wall_start = std::chrono::steady_clock::now();
  const dataset::OtherLoadMeter other_load;
  dataset::FeedOptions feed;
  feed.duration = args.duration;
  feed.stop = stopRequested;
  if (!args.quiet) feed.progress = [](double fraction, const std::string& line) { progress(false, fraction, line); };
  dataset::CpuStopwatch estimator_cpu;
  feed.estimator_cpu = &estimator_cpu;
  std::vector<std::string> imu_gaps;
  feed.warnings = &imu_gaps;
  const double duration =
      is_bag ? feedBag(args.input, setup, {args.duration, args.quiet, stopRequested, &estimator_cpu}, estimator, &warnings)
             : dataset::feedDataset(ds, estimator, feed);
  estimator_cpu.measure([&] { estimator.finish(); });
  recorder.close();
  for (const std::string& w : imu_gaps) {
    if (!args.quiet) std::fprintf(stderr, "  WARNING %s\n", w.c_str());
    warnings.push_back(w);
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  const double other_load_cores = other_load.otherCores();  // over the same interval as wall
  const bool interrupted = stopRequested();
  if (!estimator.isInitialized() && !interrupted) {
    throw std::runtime_error("initialization never finished: " +
                             (recorder.lastEvent().empty() ? std::string("no IMU data") : recorder.lastEvent()) +
                             " (the data must start with a still period; see initialization options)");
  }

  // Table V figures: state-estimation time per keyframe, equivalent FPS.
  const EstimatorStatistics& st = estimator.statistics();
  const double lidar_rate = has_dataset ? ds.sensors().lidar_rate : setup.lidar.frame_rate;
  const double equivalent_fps = st.time_total > 0.0 ? duration / st.time_total * lidar_rate : 0.0;
  const double per_keyframe_ms = st.keyframes > 0 ? 1e3 * st.time_state_estimation / st.keyframes : 0.0;
  std::ostringstream summary;
  summary << std::fixed << std::setprecision(3);
  if (interrupted) summary << interruptionSummary(duration, estimator.isInitialized());
  summary << "input            " << args.input << "\nmodel            " << toString(options.model)
          << "\nduration         " << duration << " s\nframes           " << st.frames_processed << " processed, "
          << st.frames_dropped << " dropped of " << st.frames_received << "\nkeyframes        " << st.keyframes
          << "\nstate estimation " << per_keyframe_ms << " ms per keyframe (association, solves, culling, "
          << "marginalization)\nprocessing       " << st.time_total << " s in the estimator (" << wall
          << " s wall incl. reading; " << estimator_cpu.seconds << " s CPU)\nequivalent FPS   " << equivalent_fps << " (duration / processing x "
          << lidar_rate << " Hz)\nwindows          " << st.degenerate_windows << " degenerate, "
          << st.few_constraint_windows << " with too few LiDAR constraints, " << st.rejected_solves
          << " rejected solves, " << st.time_delay_resets << " t_d resets\n"
          << "convergence      " << convergenceSummary(st, recorder.iterationsPerWindow()) << "\n";
  const CalibrationEstimate cal = estimator.calibration();
  summary << std::setprecision(5) << "extrinsic        p_b_r [" << cal.p_b_r.transpose() << "] m, q_wxyz ["
          << cal.q_b_r.w() << " " << cal.q_b_r.x() << " " << cal.q_b_r.y() << " " << cal.q_b_r.z()
          << "]\ntime delay       " << 1e3 * cal.time_delay << " ms\n";
  if (recorder.keyframeCount() > 0) summary << biasSummary(estimator, recorder.lastKeyframe());
  for (const std::string& w : warnings) summary << "WARNING          " << w << "\n";
  double ext_rot_err = std::nan(""), ext_pos_err = std::nan(""), td_err = std::nan("");
  if (has_dataset && ds.hasTruth()) {
    const auto& tr = ds.truth();
    ext_rot_err = so3Log(tr.q_b_r.conjugate() * cal.q_b_r).norm() * 180.0 / M_PI;
    ext_pos_err = (tr.p_b_r - cal.p_b_r).norm();
    td_err = cal.time_delay - tr.time_delay;
    summary << "vs truth         extrinsic " << ext_rot_err << " deg, " << 100.0 * ext_pos_err << " cm; t_d "
            << 1e3 * td_err << " ms\n";
  }
  std::string metrics_json = "null", keyframe_json = "null";
  double ate = std::nan(""), are = std::nan(""), kf_ate = std::nan(""), kf_are = std::nan("");
  std::string alignment_json = alignmentJson(nullptr);
  if (has_dataset && ds.hasGroundTruth() && recorder.realtimeCount() >= 3) {  // 3: an alignment's minimum
    const eval::EvaluationResult rt =
        eval::evaluateTrajectoryFiles(ds.groundTruthPath(), dir + "trajectory_realtime.txt");
    alignment_json = alignmentJson(&rt);
    metrics_json = eval::evaluationToJson(rt);
    writeFileAtomically(dir + "metrics.json", metrics_json);
    ate = rt.ate_m.rmse;
    are = rt.are_deg.rmse;
    if (recorder.keyframeCount() >= 3) {
      const eval::EvaluationResult kf =
          eval::evaluateTrajectoryFiles(ds.groundTruthPath(), dir + "trajectory_keyframes.txt");
      keyframe_json = eval::evaluationToJson(kf);
      writeFileAtomically(dir + "metrics_keyframes.json", keyframe_json);
      kf_ate = kf.ate_m.rmse;
      kf_are = kf.are_deg.rmse;
    }
    summary << std::setprecision(4) << "ATE / ARE        real-time " << ate << " m / " << are << " deg; keyframes "
            << kf_ate << " m / " << kf_are << " deg (SE(3)-aligned RMSE)\n"
            << alignmentSummary(rt);
  }
  // Recorded for `balins plot` and `balins eval` of this folder, which has no copy of it.
  const std::string gt_path = has_dataset ? ds.groundTruthPath() : "";
  summary << "ground truth     " << (gt_path.empty() ? "none" : gt_path) << "\n";
  writeFileAtomically(dir + "summary.txt", summary.str());
  std::ostringstream run;
  run << "{\n  \"format\": \"balins-run/1\",\n  \"interrupted\": " << (interrupted ? "true" : "false")
      << ",\n  \"model\": \"" << toString(options.model) << "\",\n"
      << "  \"duration_s\": " << jsonNumber(duration) << ",\n  \"frames_processed\": " << st.frames_processed
      << ",\n  \"keyframes\": " << st.keyframes << ",\n  \"state_estimation_ms_per_keyframe\": "
      << jsonNumber(per_keyframe_ms) << ",\n  \"processing_s\": " << jsonNumber(st.time_total)
      << ",\n  \"equivalent_fps\": " << jsonNumber(equivalent_fps) << ",\n  \"ate_m\": " << jsonNumber(ate)
      << ",\n  \"are_deg\": " << jsonNumber(are) << ",\n  \"keyframe_ate_m\": " << jsonNumber(kf_ate)
      << ",\n  \"keyframe_are_deg\": " << jsonNumber(kf_are) << ",\n  \"extrinsic_rotation_error_deg\": "
      << jsonNumber(ext_rot_err) << ",\n  \"extrinsic_position_error_m\": " << jsonNumber(ext_pos_err)
      << ",\n  \"time_delay_error_s\": " << jsonNumber(td_err) << ",\n  \"degenerate_windows\": "
      << st.degenerate_windows << ",\n  \"rejected_solves\": " << st.rejected_solves
      << ",\n  \"solved_windows\": " << st.solved_windows << ",\n  \"converged_windows\": " << st.converged_windows
      << ",\n  \"windows_converged_fraction\": " << jsonNumber(convergedFraction(st))
      << ",\n  \"lm_iterations_per_window\": " << jsonNumber(recorder.iterationsPerWindow())
      << cpuTimeJson(estimator_cpu.seconds, duration, lidar_rate, st.keyframes, options.optimization.num_threads,
                     other_load_cores)
      << alignment_json
      << ",\n  \"groundtruth\": " << (gt_path.empty() ? "null" : eval::jsonString(gt_path))
      << "\n}\n";
  writeFileAtomically(dir + "run.json", run.str());
  if (!args.quiet) std::fprintf(stderr, "%s", summary.str().c_str());
  std::printf("%s", summary.str().c_str());
  return stopExitStatus();
}

}  // namespace balins::cli
