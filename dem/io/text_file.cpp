#include "dem/io/text_file.hpp"

#include <cstdio>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <memory>

#include "dem/common/error.hpp"

namespace densa::io {

std::optional<std::string> read_text_file(const std::string& path) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!f) return std::nullopt;
  std::string s;
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);  // a pipe has none: read to its end
  s.resize(ec ? std::size_t{1} << 16 : static_cast<std::size_t>(size) + 1);
  std::size_t got = 0;
  for (;;) {
    got += std::fread(s.data() + got, 1, s.size() - got, f.get());
    if (got < s.size()) break;  // end of file (or an error, told below)
    s.resize(2 * s.size());
  }
  if (std::ferror(f.get())) throw InputError(fmt::format("{}: read failed", path));
  s.resize(got);
  return s;
}

void write_text_atomic(const std::string& path, const std::string& text) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  if (target.has_parent_path() && !fs::exists(target.parent_path()))
    throw InputError(fmt::format("{}: folder '{}' does not exist", path,
                                 target.parent_path().string()));
  const fs::path tmp = target.string() + ".part";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(fmt::format("{}: cannot write", path));
    out << text;
    out.flush();
    if (!out) {
      fs::remove(tmp);
      throw InputError(fmt::format("{}: write failed", path));
    }
  }
  fs::rename(tmp, target);
}

}  // namespace densa::io
