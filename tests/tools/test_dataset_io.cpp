// Dataset directory format: round trips of every file and of a whole
// directory, and the reader's bad-input errors (file and line named).
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <tuple>

#include "tools/dataset/dataset.h"
#include "tools/dataset/dataset_feed.h"
#include "tools/dataset/machine_load.h"

using namespace balins;
using namespace balins::dataset;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

std::string tmpDir(const std::string& name) {
  const fs::path p = fs::path(BALINS_TEST_TMP_DIR) / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

void writeText(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

std::string readText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

LidarFrame sampleFrame(double ts, int n) {
  LidarFrame f;
  f.timestamp = ts;
  for (int i = 0; i < n; ++i) {
    LidarPoint p;
    p.p = Eigen::Vector3d(1.0 + i * 0.25, -2.0 + i * 0.125, 0.5 * i);  // exact in float
    p.intensity = static_cast<float>(i % 150);
    p.time_offset = i * 1e-5;
    p.line = static_cast<std::uint8_t>(i % 6);
    p.tag = static_cast<std::uint8_t>(i % 3 == 0 ? 0x10 : 0);
    f.points.push_back(p);
  }
  return f;
}

// A complete small dataset directory written by DatasetWriter.
std::string writeSmallDataset(const std::string& name, const std::string& accel_unit = "m/s^2") {
  const std::string dir = tmpDir(name);
  DatasetSensors s;
  s.accel_unit = accel_unit;
  s.imu_axes = "FRD";
  s.p_b_r = Eigen::Vector3d(0.1, -0.2, 0.3);
  s.q_b_r = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()));
  s.imu_noise.gyro_turn_on_bias_deg_h = 3600.5;  // not the default: the round trip must carry it
  s.imu_noise.accel_turn_on_bias_mg = 20.25;
  DatasetWriter w(dir, s);
  for (int k = 0; k < 400; ++k) {
    ImuSample m{1e9 + k * 0.005, Eigen::Vector3d(0.01 * k, -0.2, 0.3), Eigen::Vector3d(0.1, 0.2, 9.80665 + 1e-3 * k)};
    w.addImu(m);
    GroundTruthState g;
    g.t = m.t;
    g.p_w_b = Eigen::Vector3d(k * 0.01, 0, 0);
    g.v_w = Eigen::Vector3d(2, 0, 0);
    g.bg = Eigen::Vector3d(1e-4, 0, 0);
    w.addGroundTruth(g);
  }
  for (int f = 0; f < 10; ++f) w.addFrame(sampleFrame(1e9 + 0.05 + 0.1 * f, 100 + f));
  DatasetTruth t;
  t.sequence = "small";
  t.seed = 18446744073709551615ULL;
  t.time_delay = -0.0123;
  t.imu_errors.gyro_turn_on_bias = Eigen::Vector3d(1.1e-3, -2.2e-3, 3.3e-4);
  t.imu_errors.accel_turn_on_bias = Eigen::Vector3d(-0.0137, 0.021, 1e-5);
  t.imu_errors.gyro_turn_on_bias_std_deg_h = 1440;
  t.imu_errors.accel_turn_on_bias_std_mg = 1.4;
  t.imu_errors.gyro_scale_factor_ppm = Eigen::Vector3d(300, -200, 150);
  t.imu_errors.accel_scale_factor_ppm = Eigen::Vector3d(-100, 250, 50);
  t.imu_errors.gyro_misalignment_deg = Eigen::Vector3d(0.05, -0.03, 0.02);
  t.imu_errors.accel_misalignment_deg = Eigen::Vector3d(-0.04, 0.01, 0.05);
  t.imu_errors.in_run_bias = true;
  t.imu_errors.gyro_bias_std_deg_h = 50;
  t.imu_errors.accel_bias_std_mgal = 100;
  t.imu_errors.correlation_time_h = 0.5;
  w.finish(&t);
  return dir;
}

}  // namespace

TEST_CASE("dataset: directory round trip", "[dataset]") {
  const std::string dir = writeSmallDataset("ds_roundtrip");
  const Dataset ds = Dataset::open(dir);
  CHECK(ds.sensors().imu_axes == "FRD");
  CHECK(ds.sensors().p_b_r == Eigen::Vector3d(0.1, -0.2, 0.3));
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()));
  CHECK(ds.sensors().q_b_r.angularDistance(q) < 1e-15);
  REQUIRE(ds.imu().size() == 400);
  CHECK(ds.imu()[123].t == 1e9 + 123 * 0.005);  // full precision (shortest round-trip decimal)
  CHECK(ds.imu()[123].gyro.x() == 0.01 * 123);
  CHECK(ds.imu()[123].accel.z() == 9.80665 + 1e-3 * 123);
  REQUIRE(ds.frameCount() == 10);
  CHECK(ds.frameIndex(3).timestamp == 1e9 + 0.05 + 0.1 * 3);
  const LidarFrame f = ds.readFrame(3);
  const LidarFrame ref = sampleFrame(1e9 + 0.05 + 0.3, 103);
  CHECK(f.timestamp == ref.timestamp);
  REQUIRE(f.points.size() == ref.points.size());
  for (std::size_t i = 0; i < f.points.size(); ++i) {
    CHECK(f.points[i].p == ref.points[i].p);
    CHECK(f.points[i].intensity == ref.points[i].intensity);
    // Stored as float32: relative error <= 2^-24.
    CHECK(f.points[i].time_offset == Approx(ref.points[i].time_offset).epsilon(6e-8).margin(1e-12));
    CHECK(f.points[i].line == ref.points[i].line);
    CHECK(f.points[i].tag == ref.points[i].tag);
  }
  REQUIRE(ds.groundTruth().size() == 400);
  CHECK(ds.groundTruth()[7].p_w_b.x() == 0.07);
  CHECK(fs::path(ds.groundTruthPath()).is_absolute());
  CHECK(fs::equivalent(ds.groundTruthPath(), dir + "/groundtruth.txt"));
  const auto states = readGroundTruthStates(dir + "/groundtruth_states.csv");
  CHECK(states[5].v_w.x() == 2.0);
  CHECK(states[5].bg.x() == 1e-4);
  REQUIRE(ds.hasTruth());
  CHECK(ds.truth().seed == 18446744073709551615ULL);
  CHECK(ds.truth().time_delay == -0.0123);
  CHECK(ds.notes().empty());
}

// Rewrites dir/imu.csv without the samples whose 0-based index `drop` says.
template <class Drop>
void dropImuSamples(const std::string& dir, Drop drop) {
  std::ifstream in(dir + "/imu.csv");
  std::string line, kept;
  std::getline(in, line);
  kept = line + "\n";
  for (int k = 0; std::getline(in, line); ++k) {
    if (!drop(k)) kept += line + "\n";
  }
  writeText(dir + "/imu.csv", kept);
}

TEST_CASE("dataset: an IMU gap reaches the estimator, with a warning naming the file and line", "[dataset]") {
  const std::string dir = writeSmallDataset("ds_imu_gap");
  dropImuSamples(dir, [](int k) { return k >= 100 && k < 200; });  // 0.5 s at 200 Hz
  const Dataset ds = Dataset::open(dir);
  CHECK(ds.imu().size() == 300);
  REQUIRE(ds.warnings().size() == 1);
  // Header on line 1, samples 0..99 on lines 2..101, sample 200 on line 102.
  CHECK_THAT(ds.warnings()[0], Contains("imu.csv:102") && Contains("no IMU sample for 0.50") && Contains("estimator"));
  CHECK(Dataset::open(dir, DatasetReadOptions{0.6}).warnings().empty());

  const std::string many = writeSmallDataset("ds_imu_gaps");
  dropImuSamples(many, [](int k) { return k % 20 != 0; });  // 19 gaps of 0.1 s
  const Dataset ds2 = Dataset::open(many);
  REQUIRE(ds2.warnings().size() == 11);  // ten listed, then their count
  CHECK_THAT(ds2.warnings().back(), Contains("19 IMU gaps"));
}

TEST_CASE("dataset: datasheet turn-on figures and the true IMU errors round trip", "[dataset]") {
  const std::string dir = writeSmallDataset("ds_imu_errors");
  const Dataset ds = Dataset::open(dir);
  // Shortest round-trip decimals: exact.
  CHECK(ds.sensors().imu_noise.gyro_turn_on_bias_deg_h == 3600.5);
  CHECK(ds.sensors().imu_noise.accel_turn_on_bias_mg == 20.25);
  REQUIRE(ds.hasTruth());
  const ImuErrorTruth& e = ds.truth().imu_errors;
  CHECK(e.gyro_turn_on_bias == Eigen::Vector3d(1.1e-3, -2.2e-3, 3.3e-4));
  CHECK(e.accel_turn_on_bias == Eigen::Vector3d(-0.0137, 0.021, 1e-5));
  CHECK(e.gyro_turn_on_bias_std_deg_h == 1440);
  CHECK(e.accel_turn_on_bias_std_mg == 1.4);
  CHECK(e.gyro_scale_factor_ppm == Eigen::Vector3d(300, -200, 150));
  CHECK(e.accel_scale_factor_ppm == Eigen::Vector3d(-100, 250, 50));
  CHECK(e.gyro_misalignment_deg == Eigen::Vector3d(0.05, -0.03, 0.02));
  CHECK(e.accel_misalignment_deg == Eigen::Vector3d(-0.04, 0.01, 0.05));
  CHECK(e.in_run_bias);
  CHECK(e.gyro_bias_std_deg_h == 50);
  CHECK(e.accel_bias_std_mgal == 100);
  CHECK(e.correlation_time_h == 0.5);
}

TEST_CASE("dataset: files written before the turn-on figures still read (not stated: 0)", "[dataset]") {
  const std::string dir = writeSmallDataset("ds_old_format");
  auto dropLine = [](std::string y, const std::string& key) {
    const std::size_t at = y.find(key);
    REQUIRE(at != std::string::npos);
    return y.substr(0, y.rfind('\n', at) + 1) + y.substr(y.find('\n', at) + 1);
  };
  std::string y = readText(dir + "/sensors.yaml");
  y = dropLine(dropLine(y, "gyro_turn_on_bias_deg_h"), "accel_turn_on_bias_mg");
  writeText(dir + "/sensors.yaml", y);
  const std::string t = readText(dir + "/truth.yaml");
  writeText(dir + "/truth.yaml", t.substr(0, t.find("imu_errors:")));
  const Dataset ds = Dataset::open(dir);
  CHECK(ds.sensors().imu_noise.gyro_turn_on_bias_deg_h == 0.0);
  CHECK(ds.sensors().imu_noise.accel_turn_on_bias_mg == 0.0);
  CHECK(ds.truth().imu_errors.gyro_turn_on_bias == Eigen::Vector3d::Zero());
  CHECK_FALSE(ds.truth().imu_errors.in_run_bias);
}

TEST_CASE("dataset: negative datasheet figures and true stds name the key", "[dataset]") {
  const std::string dir = writeSmallDataset("ds_bad_turn_on");
  const std::string y = readText(dir + "/sensors.yaml");
  auto replaced = [](const std::string& text, const std::string& from, const std::string& to) {
    const std::size_t at = text.find(from);
    REQUIRE(at != std::string::npos);
    return text.substr(0, at) + to + text.substr(at + from.size());
  };
  writeText(dir + "/sensors.yaml", replaced(y, "accel_turn_on_bias_mg: 20.25", "accel_turn_on_bias_mg: -1"));
  CHECK_THROWS_WITH(Dataset::open(dir), Contains("sensors.yaml:14") && Contains("imu.noise.accel_turn_on_bias_mg") &&
                                            Contains(">= 0"));
  writeText(dir + "/sensors.yaml", replaced(y, "gyro_turn_on_bias_deg_h: 3600.5", "gyro_turn_on_bias_deg_h: .inf"));
  CHECK_THROWS_WITH(Dataset::open(dir), Contains("sensors.yaml:13") && Contains("imu.noise.gyro_turn_on_bias_deg_h"));
  writeText(dir + "/sensors.yaml", y);
  const std::string t = readText(dir + "/truth.yaml");
  writeText(dir + "/truth.yaml", replaced(t, "accel_turn_on_bias_std_mg: 1.4", "accel_turn_on_bias_std_mg: -1.4"));
  CHECK_THROWS_WITH(Dataset::open(dir), Contains("truth.yaml") && Contains("imu_errors.accel_turn_on_bias_std_mg"));
}

TEST_CASE("dataset: accel in g is converted once and noted", "[dataset]") {
  const std::string dir = writeSmallDataset("ds_in_g", "g");
  CHECK(readText(dir + "/imu.csv").rfind("t_s,gx_rad_s,gy_rad_s,gz_rad_s,ax_g,ay_g,az_g\n", 0) == 0);
  const Dataset ds = Dataset::open(dir);
  // Written as a / 9.80665 and scaled back: equal up to 2 roundings (1 ulp each).
  CHECK(ds.imu()[10].accel.z() == Approx(9.80665 + 1e-2).epsilon(1e-15));
  REQUIRE(ds.notes().size() == 1);
  CHECK_THAT(ds.notes()[0], Contains("g") && Contains("9.80665"));
}

TEST_CASE("dataset: reader rejects bad input naming file and line", "[dataset]") {
  SECTION("missing directory and missing files") {
    CHECK_THROWS_WITH(Dataset::open("/nonexistent/ds"), Contains("/nonexistent/ds"));
    const std::string dir = writeSmallDataset("ds_missing");
    fs::remove(dir + "/imu.csv");
    CHECK_THROWS_WITH(Dataset::open(dir), Contains("imu.csv") && Contains("cannot open"));
    const std::string dir2 = writeSmallDataset("ds_missing_frame");
    fs::remove(dir2 + "/lidar/000004.ply");
    const Dataset ds = Dataset::open(dir2);
    CHECK_THROWS_WITH(ds.readFrame(4), Contains("000004.ply") && Contains("cannot open"));
  }
  const std::string header = "t_s,gx_rad_s,gy_rad_s,gz_rad_s,ax_m_s2,ay_m_s2,az_m_s2\n";
  const std::string dir = tmpDir("ds_bad_imu");
  const std::string imu = dir + "/imu.csv";
  std::string unit;
  SECTION("malformed line") {
    writeText(imu, header + "0,0,0,0,0,0,9.8\n0.005,0,0,0,0,0\n");
    CHECK_THROWS_WITH(readImuCsv(imu, &unit), Contains("imu.csv:3") && Contains("7 comma-separated"));
    writeText(imu, header + "0,0,0,0,0,0,9.8\n0.005,0,0,x1,0,0,9.8\n");
    CHECK_THROWS_WITH(readImuCsv(imu, &unit), Contains("imu.csv:3") && Contains("'gz'") && Contains("not a number"));
  }
  SECTION("NaN") {
    writeText(imu, header + "0,0,0,0,0,0,9.8\n0.005,0,nan,0,0,0,9.8\n");
    CHECK_THROWS_WITH(readImuCsv(imu, &unit), Contains("imu.csv:3") && Contains("non-finite"));
  }
  SECTION("unordered and duplicated timestamps, gaps") {
    writeText(imu, header + "0,0,0,0,0,0,9.8\n0.01,0,0,0,0,0,9.8\n0.005,0,0,0,0,0,9.8\n");
    CHECK_THROWS_WITH(readImuCsv(imu, &unit), Contains("imu.csv:4") && Contains("not after"));
    writeText(imu, header + "0,0,0,0,0,0,9.8\n0,0,0,0,0,0,9.8\n");
    CHECK_THROWS_WITH(readImuCsv(imu, &unit), Contains("imu.csv:3") && Contains("not after"));
  }
  SECTION("a gap is no error: it is listed with its line") {
    writeText(imu, header + "0,0,0,0,0,0,9.8\n0.5,0,0,0,0,0,9.8\n0.505,0,0,0,0,0,9.8\n");
    std::vector<ImuGap> gaps;
    CHECK(readImuCsv(imu, &unit, 0.05, &gaps).size() == 3);
    REQUIRE(gaps.size() == 1);
    CHECK(gaps[0].line == 3);
    CHECK(gaps[0].t == 0.5);
    CHECK(gaps[0].duration == 0.5);
  }
  SECTION("wrong header, empty file, unit mismatch with sensors.yaml") {
    writeText(imu, "t,gx,gy,gz,ax,ay,az\n0,0,0,0,0,0,9.8\n");
    CHECK_THROWS_WITH(readImuCsv(imu, &unit), Contains("imu.csv:1") && Contains("header"));
    writeText(imu, header);
    CHECK_THROWS_WITH(readImuCsv(imu, &unit), Contains("no IMU samples"));
    const std::string ds = writeSmallDataset("ds_unit_mismatch");
    writeText(ds + "/imu.csv", "t_s,gx_rad_s,gy_rad_s,gz_rad_s,ax_g,ay_g,az_g\n0,0,0,0,0,0,1\n");
    CHECK_THROWS_WITH(Dataset::open(ds), Contains("imu.csv:1") && Contains("sensors.yaml"));
  }
  SECTION("frame index: unordered timestamps, bad index") {
    const std::string idx = dir + "/index.csv";
    writeText(idx, "index,timestamp_s,file,points\n0,1.0,000000.ply,5\n1,0.9,000001.ply,5\n");
    CHECK_THROWS_WITH(readFrameIndex(idx), Contains("index.csv:3") && Contains("not after"));
    writeText(idx, "index,timestamp_s,file,points\n0,1.0,000000.ply,5\n2,1.1,000001.ply,5\n");
    CHECK_THROWS_WITH(readFrameIndex(idx), Contains("index.csv:3") && Contains("expected 1"));
    writeText(idx, "index,timestamp_s,file,points\n0,inf,000000.ply,5\n");
    CHECK_THROWS_WITH(readFrameIndex(idx), Contains("index.csv:2") && Contains("non-finite"));
  }
  SECTION("PLY: truncated, trailing bytes, NaN vertex, missing timestamp, index mismatch") {
    const std::string ply = dir + "/f.ply";
    writePlyFrame(ply, sampleFrame(5.0, 20), 0);
    std::string bytes = readText(ply);
    writeText(ply, bytes.substr(0, bytes.size() - 7));
    CHECK_THROWS_WITH(readPlyFrame(ply), Contains("f.ply") && Contains("truncated"));
    writeText(ply, bytes + "x");
    CHECK_THROWS_WITH(readPlyFrame(ply), Contains("f.ply") && Contains("trailing"));
    LidarFrame bad = sampleFrame(5.0, 20);
    bad.points[13].p.y() = std::numeric_limits<double>::quiet_NaN();
    writePlyFrame(ply, bad, 0);
    CHECK_THROWS_WITH(readPlyFrame(ply), Contains("f.ply") && Contains("vertex 13") && Contains("non-finite"));
    writePlyFrame(ply, sampleFrame(5.0, 2), 0);
    bytes = readText(ply);
    const std::size_t at = bytes.find("comment frame_timestamp");
    writeText(ply, bytes.substr(0, at) + bytes.substr(bytes.find('\n', at) + 1));
    CHECK_THROWS_WITH(readPlyFrame(ply), Contains("f.ply") && Contains("frame_timestamp"));
    const std::string ds_dir = writeSmallDataset("ds_index_mismatch");
    writePlyFrame(ds_dir + "/lidar/000002.ply", sampleFrame(1e9 + 0.26, 102), 2);  // index.csv says 1e9 + 0.25
    const Dataset ds = Dataset::open(ds_dir);
    CHECK_THROWS_WITH(ds.readFrame(2), Contains("000002.ply") && Contains("index.csv line 4"));
  }
  SECTION("sensors.yaml: unknown key and bare quaternion") {
    const std::string ds = writeSmallDataset("ds_bad_yaml");
    std::string y = readText(ds + "/sensors.yaml");
    writeText(ds + "/sensors.yaml", y + "extra_key: 1\n");
    CHECK_THROWS_WITH(Dataset::open(ds), Contains("sensors.yaml") && Contains("unknown key 'extra_key'"));
    const std::size_t at = y.find("R_b_r:");
    writeText(ds + "/sensors.yaml", y.substr(0, at) + "R_b_r: [1, 0, 0, 0]\n" + y.substr(y.find('\n', at) + 1));
    CHECK_THROWS_WITH(Dataset::open(ds), Contains("sensors.yaml") && Contains("extrinsic.R_b_r") && Contains("bare"));
  }
}

TEST_CASE("dataset: samples read as fed reach the estimator as the held ones do", "[dataset]") {
  const std::string dir = writeSmallDataset("ds_streamed_feed");
  dropImuSamples(dir, [](int k) { return k >= 100 && k < 200; });  // one gap, reported either way
  const auto feedAll = [&](bool hold) {
    DatasetReadOptions read;
    read.hold_samples = hold;
    const Dataset ds = Dataset::open(dir, read);
    CHECK(ds.imu().empty() == !hold);
    CHECK(ds.groundTruth().empty() == !hold);
    CHECK(ds.hasGroundTruth());
    balins::EstimatorOptions o;
    applySensors(ds.sensors(), &o);
    balins::Estimator e(o);
    std::vector<std::string> events, warnings = ds.warnings();
    e.setEventCallback([&](const balins::EstimatorEvent& ev) { events.push_back(ev.message); });
    FeedOptions feed;
    feed.warnings = &warnings;
    const double fed = feedDataset(ds, e, feed);
    return std::make_tuple(fed, e.statistics().imu_samples, e.statistics().frames_received, events, warnings);
  };
  const auto held = feedAll(true), streamed = feedAll(false);
  CHECK(std::get<1>(held) == 300);
  CHECK(held == streamed);
  REQUIRE(std::get<4>(streamed).size() == 1);
  CHECK_THAT(std::get<4>(streamed)[0], Contains("imu.csv:102"));
}

TEST_CASE("dataset: a bad IMU line read as fed is an error naming file and line", "[dataset]") {
  const std::string dir = writeSmallDataset("ds_streamed_bad");
  std::ifstream in(dir + "/imu.csv");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t line50 = [&] {
    std::size_t at = 0;
    for (int n = 1; n < 50; ++n) at = text.find('\n', at) + 1;
    return at;
  }();
  text.replace(line50, text.find(',', line50) - line50, "0.5");  // goes back in time
  writeText(dir + "/imu.csv", text);
  DatasetReadOptions read;
  read.hold_samples = false;
  const Dataset ds = Dataset::open(dir, read);  // the header only
  balins::EstimatorOptions o;
  applySensors(ds.sensors(), &o);
  balins::Estimator e(o);
  CHECK_THROWS_WITH(feedDataset(ds, e), Contains("imu.csv:50") && Contains("not after"));
  CHECK_THROWS_WITH(Dataset::open(dir), Contains("imu.csv:50") && Contains("not after"));
}

TEST_CASE("machine load: busy ticks of the all-cores line of /proc/stat", "[dataset]") {
  // user nice system idle iowait irq softirq steal guest guest_nice: busy =
  // 10 + 20 + 30 + 6 + 7 + 8 (idle, iowait and the guest columns left out).
  CHECK(busyTicks("cpu  10 20 30 400 50 6 7 8 90 100") == 81);
  CHECK(busyTicks("cpu 10 20 30 400 50 6 7") == 73);  // no steal column
  CHECK(busyTicks("cpu0 10 20 30 400 50 6 7 8 0 0") == -1);  // one core's line
  CHECK(busyTicks("intr 1 2 3") == -1);
  CHECK(busyTicks("cpu 10 20") == -1);
  // On Linux the meter reads /proc/stat: a load in cores, never negative.
  const double cores = OtherLoadMeter().otherCores();
  CHECK((std::isnan(cores) || cores >= 0.0));
}
