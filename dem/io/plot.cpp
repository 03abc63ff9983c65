#include "dem/io/plot.hpp"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>

namespace densa::io {
namespace {

std::string quote(const std::string& s) {
  std::string q = "\"";
  for (char c : s) q += (c == '"' || c == '\\') ? std::string("\\") + c : std::string(1, c);
  return q + "\"";
}

}  // namespace

bool gnuplot_available() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

bool plot(const std::string& png, const PlotSpec& spec) {
  if (!gnuplot_available()) {
    std::fprintf(stderr, "densa: gnuplot not found (apt-get install gnuplot-nox): no plot %s; "
                         "the CSV files are written\n", png.c_str());
    return false;
  }
  const std::string part = png + ".part";
  std::string script = "set terminal pngcairo size 1000,700 enhanced font ',11'\n";
  script += "set output " + quote(part) + "\n";
  script += "set title " + quote(spec.title) + " noenhanced\n";
  script += "set xlabel " + quote(spec.xlabel) + "\nset ylabel " + quote(spec.ylabel) + "\n";
  script += "set grid\nset key top left noenhanced\n";
  if (spec.log_y) script += "set logscale y\n";
  for (std::size_t s = 0; s < spec.series.size(); ++s) {
    script += fmt::format("$d{} << EOD\n", s);
    const auto& ser = spec.series[s];
    for (std::size_t i = 0; i < ser.x.size() && i < ser.y.size(); ++i)
      script += fmt::format("{:.10g} {:.10g}\n", ser.x[i], ser.y[i]);
    script += "EOD\n";
  }
  script += "plot ";
  for (std::size_t s = 0; s < spec.series.size(); ++s)
    script += fmt::format("{}$d{} using 1:2 with {} title {}", s ? ", " : "", s,
                          spec.series[s].style, quote(spec.series[s].title));
  script += "\n";
  FILE* gp = popen("gnuplot 2>&1", "w");
  if (!gp) return false;
  std::fwrite(script.data(), 1, script.size(), gp);
  const int rc = pclose(gp);
  if (rc != 0 || !std::filesystem::exists(part)) {
    std::fprintf(stderr, "densa: gnuplot failed on %s (exit %d)\n", png.c_str(), rc);
    std::filesystem::remove(part);
    return false;
  }
  std::filesystem::rename(part, png);
  return true;
}

}  // namespace densa::io
