// A child process for end-to-end tests: argv exec'd directly (no shell), stdout to
// /dev/null (or captured), stderr captured line by line on a reader thread so a test can wait for a
// log line. The child gets SIGKILL if the test process dies first (PR_SET_PDEATHSIG).
#ifndef UAVCR_TESTS_SUPPORT_SUBPROCESS_H_
#define UAVCR_TESTS_SUPPORT_SUBPROCESS_H_

#include <sys/types.h>

#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"

namespace uavcr::test_support {

class ChildProcess {
 public:
  // Starts argv[0] (a path) with `extra_env` ("NAME=value") added to the environment.
  // `capture_stdout`: stdout goes into the captured lines too (else to /dev/null).
  static absl::StatusOr<std::unique_ptr<ChildProcess>> Spawn(
      const std::vector<std::string>& argv, const std::vector<std::string>& extra_env = {},
      bool capture_stdout = false);
  ~ChildProcess();  // SIGKILL and reap if still running
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  void Signal(int sig) const;

  // Waits until some stderr line satisfies `match` (true, the line in *line) or the child's
  // stderr closes or `timeout` passes (false).
  bool WaitForLine(const std::function<bool(const std::string&)>& match, absl::Duration timeout,
                   std::string* line = nullptr);
  // Every stderr line so far, joined with '\n'.
  std::string Stderr() const;
  std::vector<std::string> StderrLines() const;

  // The exit status once the child ends (raw wait status), nullopt on timeout.
  std::optional<int> Wait(absl::Duration timeout);

 private:
  ChildProcess() = default;
  void ReadLoop(int fd);

  pid_t pid_ = -1;
  std::optional<int> status_;
  std::thread reader_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::vector<std::string> lines_;
  bool eof_ = false;
};

}  // namespace uavcr::test_support

#endif  // UAVCR_TESTS_SUPPORT_SUBPROCESS_H_
