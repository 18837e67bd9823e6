// The simulated sequences that test_sim_bags and test_sim_bag_runs write
// as bags with `balins simulate --bag`: quick_campus (3 s still, then up to
// 1.5 m/s; Mid-70 CustomMsg, lz4 chunks) and
// tests/data/rosbag/sim_campus_spinning.yaml (7.5 s on an epoch clock, 16
// rings at 4 deg azimuth steps: 1440 rays a sweep) in the Velodyne layout
// (uncompressed) and in the Ouster layout (bz2), each from its own folder.
#pragma once

#include <catch2/catch.hpp>

#include <cstdlib>
#include <string>
#include <vector>

namespace balins::test {

struct SimBag {
  std::string dir;     // the test's folder under BALINS_TEST_TMP_DIR
  std::string name;    // its dataset folder and bag name in dir
  std::string layout;  // check_sim_bag.py's: livox, velodyne, ouster
  std::string dataset() const;
  std::string bag() const;
  std::string setup() const;  // the setup written beside the bag
};

inline std::string SimBag::dataset() const { return dir + "/" + name; }
inline std::string SimBag::bag() const { return dir + "/" + name + ".bag"; }
inline std::string SimBag::setup() const { return dir + "/" + name + ".sensors.yaml"; }

inline int runShell(const std::string& command) { return std::system(command.c_str()); }
inline std::string balinsExecutable() { return std::string("'") + BALINS_EXECUTABLE + "'"; }

// Simulates the three sequences and their bags into BALINS_TEST_TMP_DIR/<folder>
// (its own per test executable: ctest runs them side by side): quick_campus
// cut to livox_duration s, and the spinning sequence in both layouts.
inline std::vector<SimBag> prepareSimBags(const std::string& folder, double livox_duration) {
  const std::string dir = std::string(BALINS_TEST_TMP_DIR) + "/" + folder;
  const std::vector<SimBag> bags = {
      {dir, "livox", "livox"}, {dir, "spinning_velodyne", "velodyne"}, {dir, "spinning_ouster", "ouster"}};
  REQUIRE(runShell("rm -rf '" + dir + "' && mkdir -p '" + dir + "'") == 0);
  const std::string source = BALINS_SOURCE_DIR;
  const auto simulate = [&](const SimBag& b, const std::string& config, const std::string& args) {
    INFO(b.name << ": see " << dir << "/" << b.name << ".log");
    REQUIRE(runShell(balinsExecutable() + " simulate --config '" + source + "/" + config + "' --seed 1 --out '" +
                     b.dataset() + "' --bag '" + b.bag() + "' " + args + " --quiet > '" + dir + "/" + b.name +
                     ".log' 2>&1") == 0);
  };
  simulate(bags[0], "configs/sim/quick_campus.yaml",
           "--duration " + std::to_string(livox_duration) + " --bag-compression lz4");
  simulate(bags[1], "tests/data/rosbag/sim_campus_spinning.yaml", "--bag-layout velodyne");
  simulate(bags[2], "tests/data/rosbag/sim_campus_spinning.yaml", "--bag-layout ouster --bag-compression bz2");
  return bags;
}

}  // namespace balins::test
