#pragma once
// Errors and warnings of the framework.
//
// Every failure the user can cause (a bad file, a bad parameter, an impossible
// configuration) is reported as a skinning::Error whose message names where the
// problem is (file and line when there is one) and what it is. Non-fatal oddities
// (a non-unit quaternion that was normalized, a bone without handle vertices) are
// reported through warn(); the default sink prints to stderr, tests and the GUI
// install their own.
//
// The error types have out-of-line virtual destructors (error.cpp), so their
// vtables and type information live in core: an Error thrown by a plugin stays
// valid whatever happens to the plugin's library.
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace skinning {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
  ~Error() override;
};

// Error located in a file: what() reads "FILE:LINE: MESSAGE" (LINE omitted when 0).
class FileError : public Error {
 public:
  FileError(std::string file, int line, const std::string& message);
  ~FileError() override;
  const std::string& file() const { return file_; }
  int line() const { return line_; }

 private:
  std::string file_;
  int line_;
};

// Thrown by a method whose progress callback asked it to stop.
class Cancelled : public Error {
 public:
  Cancelled() : Error("cancelled") {}
  ~Cancelled() override;
};

// The message of the exception being handled, for hosts that catch anything:
// what() of a std::exception (with "out of memory" for std::bad_alloc), or a
// fixed text for a thrown non-exception. Call only inside a catch block.
std::string currentExceptionMessage();

using WarningSink = std::function<void(const std::string&)>;

// Reports a non-fatal problem to the current sink.
void warn(const std::string& message);
// Replaces the sink; returns the previous one. An empty sink restores stderr.
WarningSink setWarningSink(WarningSink sink);

// Installs a sink for the lifetime of the object and collects the warnings.
class WarningCollector {
 public:
  WarningCollector();
  ~WarningCollector();
  WarningCollector(const WarningCollector&) = delete;
  WarningCollector& operator=(const WarningCollector&) = delete;
  const std::vector<std::string>& warnings() const { return warnings_; }
  bool contains(const std::string& fragment) const;

 private:
  std::vector<std::string> warnings_;
  WarningSink previous_;
};

}  // namespace skinning
