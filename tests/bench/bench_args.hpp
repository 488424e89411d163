// The benchmark executables' command line: the project's defaults first, the caller's flags after
// them (Google Benchmark takes the last value of a flag, so a flag on the command line wins).
//
// - repetitions: every figure is a median over repetitions, with their spread;
// - aggregates only: the summary lines, not every repetition;
// - random interleaving: the repetitions of all benchmarks run in a shuffled order, so that a
//   drift of a shared host (its clock, its neighbours) reaches a benchmark and its anchor alike.
#pragma once

#include <benchmark/benchmark.h>

#include <string>
#include <vector>

namespace bench {

class Args {
 public:
  Args(int argc, char** argv, int default_repetitions)
      : reps_("--benchmark_repetitions=" + std::to_string(default_repetitions)) {
    args_.assign(argv, argv + argc);
    args_.insert(args_.begin() + (argc > 0 ? 1 : 0), {reps_.data(), aggregates_.data(), interleave_.data()});
    argc_ = static_cast<int>(args_.size());
    args_.push_back(nullptr);
  }
  // Initializes Google Benchmark; false (after printing them) on flags it does not know.
  bool initialize() {
    benchmark::Initialize(&argc_, args_.data());
    return !benchmark::ReportUnrecognizedArguments(argc_, args_.data());
  }

 private:
  std::string reps_;
  std::string aggregates_ = "--benchmark_report_aggregates_only=true";
  std::string interleave_ = "--benchmark_enable_random_interleaving=true";
  std::vector<char*> args_;
  int argc_ = 0;
};

}  // namespace bench
