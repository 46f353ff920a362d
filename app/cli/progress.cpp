#include "progress.h"

#include <cstdio>
#include <cstdlib>

#include "skinning/error.h"
#include "skinning/io/number_parsing.h"

namespace skinning::cli {
namespace {
std::chrono::milliseconds intervalFromEnvironment() {
  const char* text = std::getenv("SKINNING_PROGRESS_INTERVAL");
  double seconds = 3.0;
  if (text && *text) {
    const io::NumberStatus status = io::parseDouble(text, seconds);
    if (status != io::NumberStatus::Ok || seconds < 0)
      throw Error("SKINNING_PROGRESS_INTERVAL must be a number of seconds >= 0, not '" + std::string(text) + "'");
  }
  return std::chrono::milliseconds(static_cast<long long>(seconds * 1000.0));
}
}  // namespace

ProgressPrinter::ProgressPrinter(std::string step)
    : step_(std::move(step)), interval_(intervalFromEnvironment()), start_(std::chrono::steady_clock::now()) {
  if (interval_.count() > 0) thread_ = std::thread([this] { run(); });
}

ProgressPrinter::~ProgressPrinter() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    done_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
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
    char elapsed[32];
    std::snprintf(elapsed, sizeof elapsed, "%.1f", seconds);
    std::string line = step_ + ": still working after " + elapsed + " s";
    if (!stage_.empty()) line += " (" + stage_;
    if (!stage_.empty() && fraction_ >= 0) line += ", " + std::to_string(static_cast<int>(100 * fraction_)) + "%";
    if (!stage_.empty()) line += ")";
    std::fprintf(stderr, "%s\n", line.c_str());
    std::fflush(stderr);
  }
}

}  // namespace skinning::cli
