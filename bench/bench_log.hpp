#pragma once
// What every benchmark program shares: lines printed and kept for the dated log file.
#include <cstdio>
#include <ctime>
#include <fmt/format.h>
#include <fstream>
#include <string>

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
  std::string program_, date_, text_;
};

}  // namespace densa::bench
