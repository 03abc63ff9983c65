#include "dem/io/text_file.hpp"

#include <cstdio>
#include <fcntl.h>
#include <filesystem>
#include <fmt/format.h>
#include <memory>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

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

std::optional<TextView> TextView::open(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return std::nullopt;
  struct stat st {};
  TextView v;
  if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0) {
    void* m = ::mmap(nullptr, static_cast<std::size_t>(st.st_size), PROT_READ, MAP_PRIVATE, fd, 0);
    if (m != MAP_FAILED) {
      v.map_ = m;
      v.size_ = static_cast<std::size_t>(st.st_size);
    }
  }
  ::close(fd);
  if (!v.map_) {  // not a regular file with bytes in it, or not mappable: read it
    auto text = read_text_file(path);
    if (!text) return std::nullopt;
    v.copy_ = std::move(*text);
  }
  return v;
}

TextView::TextView(TextView&& o) noexcept : map_(o.map_), size_(o.size_), copy_(std::move(o.copy_)) {
  o.map_ = nullptr;
  o.size_ = 0;
}

TextView::~TextView() {
  if (map_) ::munmap(map_, size_);
}

AtomicTextWriter::AtomicTextWriter(const std::string& path) : path_(path), part_(path + ".part") {
  namespace fs = std::filesystem;
  const fs::path target(path);
  if (target.has_parent_path() && !fs::exists(target.parent_path()))
    throw InputError(fmt::format("{}: folder '{}' does not exist", path, target.parent_path().string()));
  f_ = std::fopen(part_.c_str(), "wb");
  if (!f_) throw InputError(fmt::format("{}: cannot write", path));
  buf_.reserve(kFlushAt);
}

void AtomicTextWriter::write_out(std::string_view s) {
  if (!s.empty() && std::fwrite(s.data(), 1, s.size(), f_) != s.size())
    throw InputError(fmt::format("{}: write failed", path_));
}

void AtomicTextWriter::flush() {
  write_out(buf_);
  buf_.clear();
}

void AtomicTextWriter::append_long(std::string_view s) {
  flush();
  if (s.size() < kFlushAt) {
    buf_.append(s);
  } else {
    write_out(s);
  }
}

void AtomicTextWriter::commit() {
  flush();
  const bool ok = std::fclose(f_) == 0;
  f_ = nullptr;
  std::error_code ec;
  if (ok) std::filesystem::rename(part_, path_, ec);
  if (!ok || ec) {
    std::filesystem::remove(part_, ec);
    throw InputError(fmt::format("{}: write failed", path_));
  }
}

AtomicTextWriter::~AtomicTextWriter() {
  if (!f_) return;  // committed
  std::fclose(f_);
  std::error_code ec;
  std::filesystem::remove(part_, ec);
}

void write_text_atomic(const std::string& path, const std::string& text) {
  AtomicTextWriter w(path);
  w.append(text);
  w.commit();
}

}  // namespace densa::io
