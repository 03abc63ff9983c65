#pragma once
// Runs a program from an argv vector (posix_spawn, no shell: nothing is quoted or expanded),
// optionally in another folder and with extra environment variables, stdin from /dev/null,
// stdout and stderr captured together through a pipe.
#include <functional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace densa::unitcell::fe {

struct ProcessResult {
  int spawn_error = 0;   // errno when the program could not be started (ENOENT: not found)
  int exit_code = -1;    // when it exited
  int signal = 0;        // when a signal ended it
  std::string output;    // stdout and stderr, interleaved as written
};

// argv[0] is searched in PATH when it has no '/'; a relative path with '/' is taken from the
// caller's folder, not `dir`. `on_line` sees each output line (without '\n') as it comes.
ProcessResult run_process(const std::vector<std::string>& argv, const std::string& dir = "",
                          const std::vector<std::pair<std::string, std::string>>& env = {},
                          const std::function<void(std::string_view)>& on_line = {});

}  // namespace densa::unitcell::fe
