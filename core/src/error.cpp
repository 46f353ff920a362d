#include "skinning/error.h"

#include <iostream>
#include <mutex>
#include <new>

namespace skinning {
namespace {
std::mutex& sinkMutex() {
  static std::mutex m;
  return m;
}
WarningSink& currentSink() {
  static WarningSink sink;
  return sink;
}
std::string locate(const std::string& file, int line, const std::string& message) {
  if (line > 0) return file + ":" + std::to_string(line) + ": " + message;
  return file + ": " + message;
}
}  // namespace

Error::~Error() = default;
FileError::~FileError() = default;
Cancelled::~Cancelled() = default;

std::string currentExceptionMessage() {
  try {
    throw;
  } catch (const std::bad_alloc&) {
    return "out of memory";
  } catch (const std::exception& e) {
    return e.what();
  } catch (...) {
    return "an exception that is not a std::exception (no message)";
  }
}

FileError::FileError(std::string file, int line, const std::string& message)
    : Error(locate(file, line, message)), file_(std::move(file)), line_(line) {}

void warn(const std::string& message) {
  std::lock_guard<std::mutex> lock(sinkMutex());
  if (currentSink())
    currentSink()(message);
  else
    std::cerr << "warning: " << message << '\n';
}

WarningSink setWarningSink(WarningSink sink) {
  std::lock_guard<std::mutex> lock(sinkMutex());
  WarningSink previous = std::move(currentSink());
  currentSink() = std::move(sink);
  return previous;
}

WarningCollector::WarningCollector()
    : previous_(setWarningSink([this](const std::string& m) { warnings_.push_back(m); })) {}

WarningCollector::~WarningCollector() { setWarningSink(std::move(previous_)); }

bool WarningCollector::contains(const std::string& fragment) const {
  for (const auto& w : warnings_)
    if (w.find(fragment) != std::string::npos) return true;
  return false;
}

}  // namespace skinning
