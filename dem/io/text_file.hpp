#pragma once
// Whole text files in and out: the one home for both, shared by every reader and writer of the
// io layer and the FE runs.
#include <cstddef>
#include <cstdio>
#include <optional>
#include <string>
#include <string_view>

namespace densa::io {

// The file's bytes, read in one pass into a string sized from the file (a stream copy through
// a stringbuf grew and copied it several times); nullopt when it cannot be opened. Throws
// InputError naming the file when a read fails part-way.
std::optional<std::string> read_text_file(const std::string& path);

// A file's bytes as a read-only view of its pages (mmap): no copy, and the pages come from the
// page cache several at a fault (reading into a string faulted in every 4 kB page of it, at
// 10 us each on this VM: 87 of the 600 faults of `densa voronoi` on 4000 spheres). A file that
// cannot be mapped (a pipe, procfs, an empty file) is read into memory instead. nullopt when it
// cannot be opened; InputError naming the file when a read fails part-way.
class TextView {
 public:
  static std::optional<TextView> open(const std::string& path);
  TextView(TextView&& o) noexcept;
  TextView& operator=(TextView&&) = delete;
  TextView(const TextView&) = delete;
  ~TextView();
  std::string_view text() const { return map_ ? std::string_view(static_cast<const char*>(map_), size_) : copy_; }

 private:
  TextView() = default;
  void* map_ = nullptr;
  std::size_t size_ = 0;
  std::string copy_;
};

// A text file written through `path.part`, renamed into place by commit(): no half-written
// file is left behind as if complete (destroyed uncommitted, the .part file is removed). Text
// is appended in pieces and written as a 64 kB buffer fills, so a large table is never whole
// in memory. Throws InputError naming the file when the folder is missing or a write fails.
class AtomicTextWriter {
 public:
  explicit AtomicTextWriter(const std::string& path);
  AtomicTextWriter(const AtomicTextWriter&) = delete;
  AtomicTextWriter& operator=(const AtomicTextWriter&) = delete;
  ~AtomicTextWriter();
  void append(std::string_view s) {
    if (buf_.size() + s.size() > kFlushAt) return append_long(s);
    buf_.append(s);
  }
  void append(const char* b, const char* e) { append(std::string_view(b, static_cast<std::size_t>(e - b))); }
  void operator+=(std::string_view s) { append(s); }
  void operator+=(char c) { append(std::string_view(&c, 1)); }
  void commit();

 private:
  static constexpr std::size_t kFlushAt = std::size_t{1} << 16;
  void write_out(std::string_view s);  // to the .part file, or InputError
  void flush();
  void append_long(std::string_view s);  // the buffer written first; a long piece directly
  std::string path_, part_, buf_;
  std::FILE* f_ = nullptr;
};

// Writes text atomically (AtomicTextWriter in one piece).
void write_text_atomic(const std::string& path, const std::string& text);

}  // namespace densa::io
