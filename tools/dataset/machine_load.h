// How busy the rest of the machine was while this process ran, for Table V.
//
// A single-threaded run's CPU time is not a fixed property of the build:
// other processes on the same cores (time-slicing that empties the caches,
// shared memory bandwidth, a busy SMT sibling) stretch it. Measured on a
// 2-core VM that another user loaded: one plan at --jobs 1 gave an FF-LINS
// average of 22.5 and, minutes later, 18.8 ms per keyframe, each with a
// spread over its repeats below 0.3 ms. So a run records the load it shared
// the machine with, and the tables say when it was there.
//
// Other load = (CPU time of every core, busy, from /proc/stat - this
// process's CPU time) / wall time, in cores: 0 on an idle machine, about
// 1 beside one other busy process. /proc/stat counts in clock ticks (10 ms),
// so runs of a few seconds get it to about 0.01 core.
#pragma once

#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

namespace balins::dataset {

// Busy ticks of the "cpu" (all cores) line of /proc/stat: user, nice,
// system, irq, softirq and steal (not idle or iowait; guest time is already
// in user). -1 for a line that is not a "cpu" total line.
inline long long busyTicks(const std::string& proc_stat_cpu_line) {
  std::istringstream in(proc_stat_cpu_line);
  std::string label;
  long long user = 0, nice = 0, system = 0, idle = 0, iowait = 0, irq = 0, softirq = 0, steal = 0;
  if (!(in >> label >> user >> nice >> system >> idle >> iowait >> irq >> softirq) || label != "cpu") return -1;
  if (!(in >> steal)) steal = 0;  // kernels before 2.6.11 have no steal column
  return user + nice + system + irq + softirq + steal;
}

class OtherLoadMeter {
 public:
  OtherLoadMeter() : start_(now()) {}

  // Cores busy with other processes since construction, averaged over the
  // wall time; NaN where /proc/stat cannot be read (not Linux) or no time passed.
  double otherCores() const {
    const Sample end = now();
    const double wall = end.wall - start_.wall;
    if (start_.busy_ticks < 0 || end.busy_ticks < 0 || !(wall > 0.0)) return std::nan("");
    const double machine = static_cast<double>(end.busy_ticks - start_.busy_ticks) / ticksPerSecond();
    return std::max(0.0, (machine - (end.own_cpu - start_.own_cpu)) / wall);
  }

 private:
  struct Sample {
    double wall = 0.0;     // s, steady clock
    double own_cpu = 0.0;  // s, this process
    long long busy_ticks = -1;
  };
  static double ticksPerSecond() { return static_cast<double>(::sysconf(_SC_CLK_TCK)); }
  static Sample now() {
    Sample s;
    s.wall = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    s.own_cpu = static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
    std::ifstream stat("/proc/stat");
    std::string line;
    if (std::getline(stat, line)) s.busy_ticks = busyTicks(line);
    return s;
  }
  Sample start_;
};

}  // namespace balins::dataset
