// balins simulate: write a simulated dataset directory from a sequence config.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "tools/dataset/dataset_bag.h"
#include "tools/sim/sim_config.h"
#include "tools/sim/simulation.h"

namespace balins::cli {

namespace {

void printSimulateHelp() {
  std::printf(
      "usage: balins simulate --config FILE --out DIR [--seed N] [--duration S] [--bag FILE] [--quiet]\n\n"
      "Simulates a LiDAR-inertial sequence (scene, trajectory, LiDAR, IMU) and writes a\n"
      "balins dataset directory: sensors.yaml, imu.csv, lidar/*.ply + lidar/index.csv,\n"
      "groundtruth.txt (TUM, IMU frame in w, IMU rate), groundtruth_states.csv, truth.yaml\n"
      "(true extrinsic and time delay) and sim_config.yaml (the config used).\n\n"
      "  --config FILE   sequence config (configs/sim/*.yaml)\n"
      "  --out DIR       output directory (created; files in it are overwritten)\n"
      "  --seed N        seed of every random choice (default 1); same seed, same data\n"
      "  --duration S    override the config's duration (s); the loop is rescaled to fit\n"
      "  --bag FILE      also write the sequence as a ROS1 bag, in the layout of its LiDAR's driver\n"
      "                  (Livox: livox_ros_driver/CustomMsg; spinning: PointCloud2, see --bag-layout)\n"
      "                  plus sensor_msgs/Imu in imu.csv's unit, and beside it FILE.sensors.yaml, the\n"
      "                  sensor setup for `balins run FILE --sensors FILE.sensors.yaml`\n"
      "  --bag-layout L  spinning LiDAR: velodyne (default; `time` float32 s, stamp at the sweep end)\n"
      "                  or ouster (`t` uint32 ns, stamp at the sweep start)\n"
      "  --bag-compression C  none (default), bz2 or lz4 chunks\n"
      "  --quiet         no progress output\n");
}

bool parseUnsigned(const char* s, unsigned long long* v) {
  char* end = nullptr;
  if (!s || *s == '-' || *s == '\0') return false;
  *v = std::strtoull(s, &end, 10);
  return *end == '\0';
}

}  // namespace

int runSimulate(int argc, char** argv) {
  std::string config_path, out_dir;
  unsigned long long seed = 1;
  double duration = -1.0;
  bool quiet = false;
  std::string bag_path, bag_layout, bag_compression = "none";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* name) -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "balins simulate: %s needs a value\n", name);
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--help" || a == "-h") {
      printSimulateHelp();
      return 0;
    } else if (a == "--config") {
      config_path = value("--config");
    } else if (a == "--out") {
      out_dir = value("--out");
    } else if (a == "--seed") {
      if (!parseUnsigned(value("--seed"), &seed)) {
        std::fprintf(stderr, "balins simulate: --seed needs a non-negative integer, got '%s'\n", argv[i]);
        return 2;
      }
    } else if (a == "--duration") {
      char* end = nullptr;
      duration = std::strtod(value("--duration"), &end);
      if (*end != '\0' || !(duration > 0.0)) {
        std::fprintf(stderr, "balins simulate: --duration needs a positive number of seconds, got '%s'\n", argv[i]);
        return 2;
      }
    } else if (a == "--bag") {
      bag_path = value("--bag");
    } else if (a == "--bag-layout") {
      bag_layout = value("--bag-layout");
    } else if (a == "--bag-compression") {
      bag_compression = value("--bag-compression");
    } else if (a == "--quiet") {
      quiet = true;
    } else {
      std::fprintf(stderr, "balins simulate: unknown option '%s' (see --help)\n", a.c_str());
      return 2;
    }
  }
  if (config_path.empty() || out_dir.empty()) {
    std::fprintf(stderr, "balins simulate: --config and --out are required (see --help)\n");
    return 2;
  }
  sim::SimConfig config = sim::loadSimConfig(config_path);
  if (duration > 0.0) config.duration = duration;
  // The bag options are checked before the simulation, not after it.
  dataset::DatasetBagOptions bag_options;
  if (bag_path.empty() && (!bag_layout.empty() || bag_compression != "none")) {
    std::fprintf(stderr, "balins simulate: --bag-layout and --bag-compression need --bag FILE\n");
    return 2;
  }
  if (!bag_layout.empty()) {
    if (config.lidar.model != "spinning") {
      std::fprintf(stderr, "balins simulate: --bag-layout is for a spinning LiDAR; %s's %s is written as Livox CustomMsg\n",
                   config_path.c_str(), config.lidar.model.c_str());
      return 2;
    }
    bag_options.spinning_layout = dataset::parseSpinningBagLayout(bag_layout);
  }
  if (bag_compression != "none" && bag_compression != "bz2" && bag_compression != "lz4") {
    std::fprintf(stderr, "balins simulate: --bag-compression must be none, bz2 or lz4, got '%s'\n", bag_compression.c_str());
    return 2;
  }
  bag_options.compression = bag::parseCompression(bag_compression, "--bag-compression");
  if (!quiet) {
    std::fprintf(stderr, "simulate %s: %.1f s, seed %llu, %s + %s (%s), scene %s -> %s\n", config.name.c_str(),
                 config.duration, seed, config.lidar.model.c_str(), config.imu.noise_preset.c_str(),
                 config.motion.style.c_str(), config.scene.type.c_str(), out_dir.c_str());
  }
  const auto start = std::chrono::steady_clock::now();
  int last_decile = -1;
  const auto summary = sim::simulate(config, seed, out_dir, [&](double f, const std::string& msg) {
    const int decile = static_cast<int>(f * 10.0);
    if (!quiet && (f == 0.0 || decile != last_decile)) {
      std::fprintf(stderr, "  [%3.0f%%] %s\n", 100.0 * f, msg.c_str());
      last_decile = decile;
    }
  });
  // Traceability: the config file next to the data, with seed and duration.
  {
    std::FILE* in = std::fopen(config_path.c_str(), "rb");
    std::FILE* out = std::fopen((out_dir + "/sim_config.yaml").c_str(), "wb");
    if (in && out) {
      std::fprintf(out, "# balins simulate --config %s --seed %llu --duration %.17g\n", config_path.c_str(), seed,
                   config.duration);
      char buf[4096];
      std::size_t n;
      while ((n = std::fread(buf, 1, sizeof(buf), in)) > 0) std::fwrite(buf, 1, n, out);
    }
    if (in) std::fclose(in);
    if (out) std::fclose(out);
  }
  if (!bag_path.empty()) {
    const auto bag = dataset::writeDatasetBag(out_dir, bag_path, bag_options);
    if (!quiet) {
      std::fprintf(stderr, "bag: %s (%s %zu messages, %s %zu messages, %s chunks); sensor setup %s\n",
                   bag_path.c_str(), bag.setup.lidar.topic.c_str(), bag.lidar_messages, bag.setup.imu.topic.c_str(),
                   bag.imu_messages, bag_compression.c_str(), dataset::setupPathForBag(bag_path).c_str());
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!quiet) {
    std::fprintf(stderr,
                 "done: %zu frames, %zu points (%.0f per frame), %zu IMU samples, %.1f m travelled\n"
                 "      %zu rays cast; world %.2f s, ray casting %.2f s (%.2f us/ray), output %.2f s, total %.2f s\n",
                 summary.frames, summary.points, summary.frames ? double(summary.points) / summary.frames : 0.0,
                 summary.imu_samples, summary.distance, summary.rays, summary.seconds_world, summary.seconds_lidar,
                 summary.rays ? 1e6 * summary.seconds_lidar / summary.rays : 0.0, summary.seconds_write, wall);
  }
  return 0;
}

}  // namespace balins::cli
