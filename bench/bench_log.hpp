#pragma once
// What every benchmark program shares: lines printed and kept for the dated log file.
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fmt/format.h>
#include <fstream>
#include <sched.h>
#include <string>
#include <unistd.h>

#include "dem/io/provenance.hpp"

namespace densa::bench {

class BenchLog {
 public:
  // Prints the header "# <program>, densa <version>, <date>; <scene>".
  BenchLog(std::string program, const std::string& scene) : program_(std::move(program)) {
    char buf[32];
    const std::time_t t = std::time(nullptr);
    std::strftime(buf, sizeof buf, "%Y-%m-%d", std::gmtime(&t));
    date_ = buf;
    out(fmt::format("# {}, densa {}, {}; {}\n", program_, io::version_string(), date_, scene));
    const char* bind = std::getenv("OMP_PROC_BIND");
    const char* places = std::getenv("OMP_PLACES");
    out(fmt::format("# processors its main thread may use: {}; OMP_PROC_BIND={} OMP_PLACES={}\n", allowed_cpus(),
                    bind ? bind : "(unset)", places ? places : "(unset)"));
  }
  void out(const std::string& s) {
    std::fputs(s.c_str(), stdout);
    std::fflush(stdout);
    text_ += s;
  }
  const std::string& date() const { return date_; }
  // Writes <dir>/<stem>-<date>.txt and returns its path.
  std::string write(const std::string& dir, const std::string& stem) const {
    const std::string file = fmt::format("{}/{}-{}.txt", dir, stem, date_);
    std::ofstream(file) << text_;
    std::printf("written %s\n", file.c_str());
    return file;
  }

 private:
  // "0,1 of 2", from the affinity mask: a run pinned with taskset says so in its log.
  static std::string allowed_cpus() {
    cpu_set_t set;
    CPU_ZERO(&set);
    if (sched_getaffinity(0, sizeof set, &set) != 0) return "unknown";
    std::string list;
    for (int c = 0; c < CPU_SETSIZE; ++c)
      if (CPU_ISSET(c, &set)) {
        if (!list.empty()) list += ',';
        list += std::to_string(c);
      }
    return fmt::format("{} of {}", list, sysconf(_SC_NPROCESSORS_ONLN));
  }
  std::string program_, date_, text_;
};

}  // namespace densa::bench
