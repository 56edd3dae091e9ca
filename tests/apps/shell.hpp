#pragma once
// shell(command): runs a command line through /bin/sh, for the tests that drive programs (ours, a
// browser) as a user would. Its exit status and what it printed on standard output; redirect
// standard error in the command ("2>&1", "2>file") to keep it too. start(words, log): starts a
// program without a shell and without waiting for it, for the tests that signal it.
//
//   const ShellResult r = shell("motion-wae sample --count 3 --out dir 2>&1");
//   ASSERT_EQ(r.status, 0) << r.output;
//   const pid_t pid = start("motion-wae train --out dir", "train.txt");   // then kill(pid, SIGINT)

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
// output and error going to the file `log`; returns its pid.
inline pid_t start(const std::string& command, const std::string& log) {
  std::vector<std::string> words;
  std::istringstream in(command);
  for (std::string w; in >> w;) words.push_back(w);
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> argv;
    for (std::string& w : words) argv.push_back(w.data());
    argv.push_back(nullptr);
    // stderr shares stdout's open file (and so its offset): neither overwrites the other's lines
    if (!std::freopen(log.c_str(), "w", stdout) || dup2(fileno(stdout), fileno(stderr)) < 0) _exit(126);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}
