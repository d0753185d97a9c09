#include "test_helpers.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>

namespace tiro::test {

CommandResult run_tiro(const std::string& args) {
  const std::string cmd = std::string(TIRO_BINARY) + " " + args + " 2>&1";
  CommandResult r{-1, ""};
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.output.append(buf, n);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace tiro::test
