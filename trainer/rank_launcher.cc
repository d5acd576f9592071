#include "trainer/rank_launcher.h"

#include <spawn.h>
#include <sys/wait.h>

#include <cerrno>
#include <csignal>
#include <cstring>

#include "absl/strings/str_cat.h"

extern char** environ;

namespace uavcr::trainer {

LocalRanks::~LocalRanks() { Stop(); }

absl::Status LocalRanks::Start(int ranks, int port) {
  for (int r = 1; r < ranks; ++r) {
    std::vector<std::string> args = argv_;
    // Later flags win (cli/flag_table.h), so these override anything the user gave.
    for (std::string a : {absl::StrCat("--rank=", r), absl::StrCat("--store=127.0.0.1:", port),
                          std::string("--progress=false")}) {
      args.push_back(std::move(a));
    }
    std::vector<char*> cargs;
    for (std::string& a : args) cargs.push_back(a.data());
    cargs.push_back(nullptr);
    pid_t pid = -1;
    // /proc/self/exe: the very binary running, whatever argv[0] or PATH say.
    const int err = posix_spawn(&pid, "/proc/self/exe", nullptr, nullptr, cargs.data(), environ);
    if (err != 0) {
      Stop();
      return absl::InternalError(
          absl::StrCat("starting rank ", r, " of ", ranks, ": ", std::strerror(err)));
    }
    children_.push_back(pid);
  }
  return absl::OkStatus();
}

absl::Status LocalRanks::Wait() {
  absl::Status first;
  for (size_t i = 0; i < children_.size(); ++i) {
    if (children_[i] <= 0) continue;
    int status = 0;
    while (waitpid(children_[i], &status, 0) < 0 && errno == EINTR) {
    }
    children_[i] = -1;
    const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
    if (!ok && first.ok()) {
      first = absl::InternalError(
          absl::StrCat("rank ", i + 1, " ",
                       WIFEXITED(status) ? absl::StrCat("exited with status ", WEXITSTATUS(status))
                                         : absl::StrCat("was killed by signal ", WTERMSIG(status)),
                       " (its error is above)"));
    }
  }
  return first;
}

void LocalRanks::Stop() {
  for (pid_t& pid : children_) {
    if (pid <= 0) continue;
    kill(pid, SIGTERM);
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    pid = -1;
  }
}

}  // namespace uavcr::trainer
