#include "dem/io/provenance.hpp"

#include <ctime>

#include "densa/version.hpp"

namespace densa::io {

std::string version_string() { return std::string(kVersion) + " (" + kGitHash + ")"; }

std::string command_line(int argc, char** argv) {
  std::string s;
  for (int i = 0; i < argc; ++i) {
    std::string a = argv[i];
    if (a.find_first_of(" \t\"'") != std::string::npos) a = "'" + a + "'";
    s += (i ? " " : "") + a;
  }
  return s;
}

Meta provenance(const std::string& tool, const std::string& cmd) {
  char buf[64];
  const std::time_t now = std::time(nullptr);
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  return {{"tool", tool}, {"version", version_string()}, {"command", cmd}, {"created", buf}};
}

}  // namespace densa::io
