#pragma once
// A child process for the CLI tests that stays up while the test talks to it.
#include <signal.h>
#include <sys/select.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace tipgrasp::test {

/// A long-running executable (an emulator, `tipgrasp serve`), its stdout (with `merge_stderr`, and its
/// stderr) read line by line; killed (SIGTERM) when destroyed.
class Daemon {
 public:
  explicit Daemon(std::vector<std::string> args, bool merge_stderr = false) {
    int fds[2];
    if (::pipe(fds) != 0) throw std::runtime_error("pipe");
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(fds[1], 1);
      if (merge_stderr) ::dup2(fds[1], 2);
      ::close(fds[0]);
      ::close(fds[1]);
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
    ::close(fds[1]);
    out_ = fds[0];
  }
  ~Daemon() { stop(); }
  /// The next line it printed, waiting at most `timeout_s`.
  std::string line(double timeout_s = 10.0) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (buffer_.find('\n') == std::string::npos && std::chrono::steady_clock::now() < deadline) {
      fd_set set;
      FD_ZERO(&set);
      FD_SET(out_, &set);
      timeval tv{0, 20000};
      if (::select(out_ + 1, &set, nullptr, nullptr, &tv) > 0) {
        char buf[512];
        const ssize_t n = ::read(out_, buf, sizeof buf);
        if (n <= 0) break;
        buffer_.append(buf, static_cast<std::size_t>(n));
      }
    }
    const auto nl = buffer_.find('\n');
    std::string l = buffer_.substr(0, nl);
    buffer_.erase(0, nl == std::string::npos ? buffer_.size() : nl + 1);
    return l;
  }
  /// SIGTERM, then what it printed until it exited.
  std::string stop() { return signal(SIGTERM).second; }
  /// Sends `sig`, then its exit code (-1 if a signal ended it) and what it printed until it exited.
  std::pair<int, std::string> signal(int sig) {
    if (pid_ <= 0) return {-1, ""};
    ::kill(pid_, sig);
    std::string rest = buffer_;
    char buf[512];
    ssize_t n = 0;
    while ((n = ::read(out_, buf, sizeof buf)) > 0) rest.append(buf, static_cast<std::size_t>(n));
    int status = 0;
    ::waitpid(pid_, &status, 0);
    ::close(out_);
    pid_ = -1;
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, rest};
  }

 private:
  pid_t pid_ = -1;
  int out_ = -1;
  std::string buffer_;
};

}  // namespace tipgrasp::test
