#pragma once
// A whole text file as a string, for tests that check what a command wrote.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace densa::test {

inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace densa::test
