// balins: LiDAR-inertial navigation by plane-point bundle adjustment.
#include <cstdio>
#include <cstring>
#include <exception>

#include "git_commit.h"  // generated at build time (cmake/BalinsGitCommit.cmake)
#include "tools/cli/commands.h"

namespace balins::cli {
// Subcommands register here (one line each); their code lives in cmd_<name>.cpp.
int runEval(int argc, char** argv);  // cmd_eval.cpp
int runPlot(int argc, char** argv);  // cmd_plot.cpp
int cmdBag(int argc, char** argv);   // cmd_bag.cpp
int runSimulate(int argc, char** argv);  // cmd_simulate.cpp
int runRun(int argc, char** argv);       // cmd_run.cpp
int runAblate(int argc, char** argv);    // cmd_ablate.cpp
const Command kCommands[] = {
    {"eval", "trajectory accuracy against ground truth: ATE, ARE, RPE, end-to-end", runEval},
    {"plot", "SVG plots: trajectory vs ground truth, position and attitude errors", runPlot},
    {"bag", "inspect ROS1 bags (bag info FILE)", &cmdBag},
    {"simulate", "simulate a LiDAR-inertial sequence into a dataset directory", runSimulate},
    {"run", "run the BA-LINS estimator on a dataset directory or a ROS1 bag", runRun},
    {"ablate", "Tables IV, V, VI: variants x simulated suite, parallel, resumable", runAblate},
    {nullptr, nullptr, nullptr},
};
}  // namespace balins::cli

namespace {

void printUsage() {
  std::printf("usage: balins <command> [options]   (balins <command> --help for details)\n"
              "       balins --version\n\ncommands:\n");
  for (const auto& c : balins::cli::kCommands) {
    if (c.name) std::printf("  %-10s %s\n", c.name, c.summary);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
    printUsage();
    return argc < 2 ? 2 : 0;
  }
  if (!std::strcmp(argv[1], "--version") || !std::strcmp(argv[1], "version")) {
    std::printf("balins %s (git %s)\n", BALINS_VERSION, BALINS_GIT_COMMIT);
    return 0;
  }
  for (const auto& c : balins::cli::kCommands) {
    if (c.name && !std::strcmp(argv[1], c.name)) {
      try {
        return c.run(argc - 1, argv + 1);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "balins %s: error: %s\n", c.name, e.what());
        return 1;
      }
    }
  }
  std::fprintf(stderr, "balins: unknown command '%s'\n\n", argv[1]);
  printUsage();
  return 2;
}
