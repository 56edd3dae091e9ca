#pragma once
// shell(command): runs a command line through /bin/sh, for the tests that drive programs (ours, a
// browser) as a user would. Its exit status and what it printed on standard output; redirect
// standard error in the command ("2>&1", "2>file") to keep it too.
//
//   const ShellResult r = shell("motion-wae sample --count 3 --out dir 2>&1");
//   ASSERT_EQ(r.status, 0) << r.output;

#include <sys/wait.h>

#include <cstdio>
#include <string>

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
