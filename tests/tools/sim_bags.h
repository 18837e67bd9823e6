// The simulated sequences that test_sim_bags and test_sim_bag_runs write
// as bags with `balins simulate --bag`, each from its own dataset folder:
// - the run bags (prepareSimBags): quick_campus (3 s still, then up to
//   1.5 m/s; Mid-70 CustomMsg, lz4 chunks) and
//   tests/data/rosbag/sim_campus_spinning.yaml (on an epoch clock, 16 rings
//   at 4 deg azimuth steps: 1440 rays a sweep) in the Velodyne layout
//   (uncompressed) and in the Ouster layout (bz2), at the durations asked
//   (--duration: the same still start, the loop scaled to the driving time);
// - every layout with every chunk compression (prepareAllLayoutBags), on
//   the short sequences tests/tools/sim_bag_short_{livox,spinning}.yaml.
#pragma once

#include <catch2/catch.hpp>

#include <cstdlib>
#include <string>
#include <vector>

#include "tests/tools/child_process.h"

namespace balins::test {

struct SimBag {
  std::string dir;          // the test's folder under BALINS_TEST_TMP_DIR
  std::string name;         // its dataset folder and bag name in dir
  std::string layout;       // check_sim_bag.py's: livox, velodyne, ouster
  std::string compression;  // the chunks': none, bz2, lz4
  std::string dataset() const;
  std::string bag() const;
  std::string setup() const;  // the setup written beside the bag
};

inline std::string SimBag::dataset() const { return dir + "/" + name; }
inline std::string SimBag::bag() const { return dir + "/" + name + ".bag"; }
inline std::string SimBag::setup() const { return dir + "/" + name + ".sensors.yaml"; }

// Creates BALINS_TEST_TMP_DIR/<folder> afresh (one per test executable:
// ctest runs them side by side) and returns it.
inline std::string freshSimBagDir(const std::string& folder) {
  const std::string dir = std::string(BALINS_TEST_TMP_DIR) + "/" + folder;
  REQUIRE(runShell("rm -rf '" + dir + "' && mkdir -p '" + dir + "'") == 0);
  return dir;
}

// `balins simulate` of config (relative to the source tree) into b's folder
// and bag, in b's layout and compression; extra: further options.
inline void simulateBag(const SimBag& b, const std::string& config, const std::string& extra = "") {
  INFO(b.name << ": see " << b.dir << "/" << b.name << ".log");
  const std::string layout = b.layout == "livox" ? "" : " --bag-layout " + b.layout;
  REQUIRE(runShell(balinsExecutable() + " simulate --config '" + std::string(BALINS_SOURCE_DIR) + "/" + config +
                   "' --seed 1 --out '" + b.dataset() + "' --bag '" + b.bag() + "'" + layout +
                   " --bag-compression " + b.compression + " " + extra + " --quiet > '" + b.dir + "/" + b.name +
                   ".log' 2>&1") == 0);
}

// The run bags: quick_campus cut to livox_duration s, and the spinning
// sequence at spinning_duration s in both layouts.
inline std::vector<SimBag> prepareSimBags(const std::string& folder, double livox_duration,
                                          double spinning_duration) {
  const std::string dir = freshSimBagDir(folder);
  const std::vector<SimBag> bags = {{dir, "livox", "livox", "lz4"},
                                    {dir, "spinning_velodyne", "velodyne", "none"},
                                    {dir, "spinning_ouster", "ouster", "bz2"}};
  simulateBag(bags[0], "configs/sim/quick_campus.yaml", "--duration " + std::to_string(livox_duration));
  for (const SimBag& b : {bags[1], bags[2]}) {
    simulateBag(b, "tests/data/rosbag/sim_campus_spinning.yaml", "--duration " + std::to_string(spinning_duration));
  }
  return bags;
}

// Every bag the simulator can write: each LiDAR layout with each chunk
// compression, on the short sequences (5.5 s, about 1 MB: two chunks each).
inline std::vector<SimBag> prepareAllLayoutBags(const std::string& folder) {
  const std::string dir = freshSimBagDir(folder);
  std::vector<SimBag> bags;
  for (const char* layout : {"livox", "velodyne", "ouster"}) {
    for (const char* compression : {"none", "bz2", "lz4"}) {
      bags.push_back({dir, std::string(layout) + "_" + compression, layout, compression});
      simulateBag(bags.back(), std::string("tests/tools/sim_bag_short_") +
                                   (bags.back().layout == "livox" ? "livox" : "spinning") + ".yaml");
    }
  }
  return bags;
}

}  // namespace balins::test
