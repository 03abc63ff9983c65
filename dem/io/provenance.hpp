#pragma once
// What produced an output file: tool, version, command line, time. Every writer starts here.
#include <string>
#include <utility>
#include <vector>

namespace densa::io {

using Meta = std::vector<std::pair<std::string, std::string>>;

// tool, version (project version + git commit), command (as typed), created (UTC).
Meta provenance(const std::string& tool, const std::string& command_line);
std::string command_line(int argc, char** argv);
std::string version_string();

}  // namespace densa::io
