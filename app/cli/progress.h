#pragma once
// Progress of a long step on the command line: while a ProgressPrinter lives, a
// background thread prints a line to stderr every interval (3 s, or
// $SKINNING_PROGRESS_INTERVAL seconds; 0 turns the lines off), with the stage the
// method last reported through the callback and the elapsed time, so a user can
// tell a long solve from a hung one. Steps shorter than one interval print nothing.
//
//   ProgressPrinter printer("weights: harmonic");
//   session.solveWeights(choice, printer.callback());
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>

#include "skinning/plugin/interfaces.h"

namespace skinning::cli {

class ProgressPrinter {
 public:
  explicit ProgressPrinter(std::string step);
  ~ProgressPrinter();
  ProgressPrinter(const ProgressPrinter&) = delete;
  ProgressPrinter& operator=(const ProgressPrinter&) = delete;

  // Records (fraction, stage) for the next line; never asks to cancel.
  ProgressCallback callback();

 private:
  void run();
  std::string step_;
  std::chrono::milliseconds interval_;
  std::chrono::steady_clock::time_point start_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool done_ = false;
  double fraction_ = -1;
  std::string stage_;
  std::thread thread_;
};

}  // namespace skinning::cli
