#pragma once
// shell(command): runs a command line through /bin/sh, for the tests that drive programs (ours, a
// browser) as a user would. Its exit status and what it printed on standard output; redirect
// standard error in the command ("2>&1", "2>file") to keep it too. start(command, log): starts a
// program without a shell and without waiting for it, for the tests that signal it.
//
//   const ShellResult r = shell("motion-wae sample --count 3 --out dir 2>&1");
//   ASSERT_EQ(r.status, 0) << r.output;
//   const pid_t pid = start("motion-wae train --out dir", "train.txt");   // then kill(pid, SIGINT)

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

struct ShellResult {
  int status;          // the exit status, −1 if the command did not exit normally
  std::string output;  // its standard output
};

inline ShellResult shell(const std::string& command) {
  std::FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return {-1, "popen failed"};
  std::string out;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, pipe)) > 0;) out.append(buf, n);
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

// Starts the program and arguments of `command` (split at spaces, no quoting) with its standard
// output and error going to the file `log`; returns its pid (−1 when the log cannot be written).
// Everything is prepared before fork(): the child only redirects and execs, as it must in a
// process that may have other threads.
inline pid_t start(const std::string& command, const std::string& log) {
  std::vector<std::string> words;
  std::istringstream in(command);
  for (std::string w; in >> w;) words.push_back(w);
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return -1;
  const pid_t pid = fork();
  if (pid == 0) {
    // one open file for both (and so one offset): neither overwrites the other's lines
    if (dup2(fd, STDOUT_FILENO) < 0 || dup2(fd, STDERR_FILENO) < 0) _exit(126);
    execv(argv[0], argv.data());
    _exit(127);
  }
  ::close(fd);
  return pid;
}
