#include "progress.h"

#include <cstdio>

namespace skinning::cli {

ProgressPrinter::ProgressPrinter(std::string step, std::chrono::milliseconds interval)
    : step_(std::move(step)), interval_(interval), start_(std::chrono::steady_clock::now()) {
  thread_ = std::thread([this] { run(); });
}

ProgressPrinter::~ProgressPrinter() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    done_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

ProgressCallback ProgressPrinter::callback() {
  return [this](double fraction, std::string_view stage) {
    std::lock_guard<std::mutex> lock(mutex_);
    fraction_ = fraction;
    stage_ = std::string(stage);
    return true;
  };
}

void ProgressPrinter::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!wake_.wait_for(lock, interval_, [this] { return done_; })) {
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    std::string line = step_ + ": still working after " + std::to_string(static_cast<long long>(seconds)) + " s";
    if (!stage_.empty()) line += " (" + stage_;
    if (!stage_.empty() && fraction_ >= 0)
      line += ", " + std::to_string(static_cast<int>(100 * fraction_)) + "%";
    if (!stage_.empty()) line += ")";
    std::fprintf(stderr, "%s\n", line.c_str());
    std::fflush(stderr);
  }
}

}  // namespace skinning::cli
