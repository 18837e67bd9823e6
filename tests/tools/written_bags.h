// Test helper: the bags of tests/tools/write_test_bags.py (Debian's
// python3-rosbag), written once per test process into BALINS_TEST_TMP_DIR.
// Needs the compile definition BALINS_BAG_WRITER_SCRIPT.
#pragma once

#include <catch2/catch.hpp>

#include <cstdlib>
#include <mutex>
#include <set>
#include <string>

// Writes the python3-rosbag bags once per process into the folder `name`
// (test executables that CTest may run at the same time use their own).
inline std::string writtenBagDir(const std::string& name = "python_bags") {
  static std::mutex mutex;
  static std::set<std::string> written;
  const std::lock_guard<std::mutex> lock(mutex);
  const std::string dir = std::string(BALINS_TEST_TMP_DIR) + "/" + name;
  if (written.count(name)) return dir;
  const std::string cmd = "mkdir -p '" + dir + "' && /usr/bin/python3 '" + std::string(BALINS_BAG_WRITER_SCRIPT) +
                          "' '" + dir + "' > '" + dir + "/writer.log' 2>&1";
  const int rc = std::system(cmd.c_str());
  if (rc != 0) {
    FAIL("the bag writer failed (" << rc << "); python3-rosbag, python3-sensor-msgs, python3-genpy and "
         "python3-roslz4 are needed (tools/install_deps.sh); see " << dir << "/writer.log");
  }
  written.insert(name);
  return dir;
}
