#include "unitcell/fe/process.hpp"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fmt/format.h>
#include <map>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include "dem/common/error.hpp"

extern char** environ;

namespace densa::unitcell::fe {
namespace {

// Closes a pipe end once, on every path out.
struct Fd {
  int fd = -1;
  ~Fd() { reset(); }
  void reset() {
    if (fd >= 0) ::close(fd);
    fd = -1;
  }
};

}  // namespace

ProcessResult run_process(const std::vector<std::string>& argv, const std::string& dir,
                          const std::vector<std::pair<std::string, std::string>>& env,
                          const std::function<void(std::string_view)>& on_line) {
  if (argv.empty()) throw std::logic_error("run_process: empty argv");
  ProcessResult r;
  // With a chdir in the child, a relative program path would be looked up in `dir`.
  std::string program = argv[0];
  if (program.find('/') != std::string::npos) program = std::filesystem::absolute(program).string();

  std::map<std::string, std::string> vars;
  for (char** e = environ; e && *e; ++e) {
    const std::string_view kv(*e);
    const auto eq = kv.find('=');
    if (eq != std::string_view::npos) vars[std::string(kv.substr(0, eq))] = std::string(kv.substr(eq + 1));
  }
  for (const auto& [k, v] : env) vars[k] = v;
  std::vector<std::string> env_text;
  for (const auto& [k, v] : vars) env_text.push_back(k + "=" + v);
  std::vector<char*> envp, args;
  for (auto& s : env_text) envp.push_back(s.data());
  envp.push_back(nullptr);
  std::vector<std::string> argv_copy = argv;
  argv_copy[0] = program;
  for (auto& s : argv_copy) args.push_back(s.data());
  args.push_back(nullptr);

  int p[2];
  if (::pipe2(p, O_CLOEXEC) != 0)
    throw SimulationError(fmt::format("cannot create a pipe for {}: {}", argv[0], std::strerror(errno)));
  Fd read_end{p[0]}, write_end{p[1]};

  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&fa, write_end.fd, 1);
  posix_spawn_file_actions_adddup2(&fa, write_end.fd, 2);
  if (!dir.empty()) posix_spawn_file_actions_addchdir_np(&fa, dir.c_str());
  pid_t pid = 0;
  const int err = program.find('/') != std::string::npos
                      ? posix_spawn(&pid, program.c_str(), &fa, nullptr, args.data(), envp.data())
                      : posix_spawnp(&pid, program.c_str(), &fa, nullptr, args.data(), envp.data());
  posix_spawn_file_actions_destroy(&fa);
  write_end.reset();  // the child holds its own copy: EOF when it exits
  if (err != 0) {
    r.spawn_error = err;
    return r;
  }

  std::string pending;
  char buf[4096];
  for (;;) {
    const ssize_t n = ::read(read_end.fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    r.output.append(buf, static_cast<std::size_t>(n));
    if (!on_line) continue;
    pending.append(buf, static_cast<std::size_t>(n));
    std::size_t start = 0, nl;
    while ((nl = pending.find('\n', start)) != std::string::npos) {
      on_line(std::string_view(pending).substr(start, nl - start));
      start = nl + 1;
    }
    pending.erase(0, start);
  }
  if (on_line && !pending.empty()) on_line(pending);

  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR)
      throw SimulationError(fmt::format("cannot wait for {}: {}", argv[0], std::strerror(errno)));
  if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
  return r;
}

}  // namespace densa::unitcell::fe
