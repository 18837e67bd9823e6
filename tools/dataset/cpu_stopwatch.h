// CPU time spent inside the estimator's calls, for Table V.
//
// Wall time counts whatever else the machine runs: the same ablation gave
// 56 ms and 35 ms per keyframe on two runs at two jobs. The process CPU
// clock counts only this process's threads, while they run: the caller's
// thread inside addImu / addLidarFrame / finish and the solver's worker
// threads (options.num_threads), which run only inside those calls. Reading
// and decoding the input happen between the calls and are not counted.
#pragma once

#include <time.h>

#include <type_traits>
#include <utility>

namespace balins::dataset {

inline double processCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct CpuStopwatch {
  double seconds = 0.0;  // accumulated over every measure() call

  // Runs f() and adds the CPU time it took to seconds; returns f()'s result.
  template <class F>
  decltype(auto) measure(F&& f) {
    const double start = processCpuSeconds();
    if constexpr (std::is_void_v<std::invoke_result_t<F>>) {
      std::forward<F>(f)();
      seconds += processCpuSeconds() - start;
    } else {
      auto result = std::forward<F>(f)();
      seconds += processCpuSeconds() - start;
      return result;
    }
  }
};

// Runs f() with stopwatch->measure when a stopwatch is given, else plainly.
template <class F>
decltype(auto) measuredBy(CpuStopwatch* stopwatch, F&& f) {
  if (stopwatch) return stopwatch->measure(std::forward<F>(f));
  return std::forward<F>(f)();
}

}  // namespace balins::dataset
