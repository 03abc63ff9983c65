#include "dem/io/checkpoint.hpp"

#include <filesystem>
#include <fmt/format.h>
#include <map>

#include "dem/io/curve_file.hpp"
#include "dem/io/text_file.hpp"

namespace densa::io {

CheckpointWriter::CheckpointWriter(const std::string& magic, const CheckpointKey& key) {
  buf_ = magic;
  field(key.size());
  for (const auto& [name, value] : key) {
    field(name);
    field(value);
  }
}

void CheckpointWriter::save(const std::string& path) const { write_text_atomic(path, buf_); }

CheckpointReader::CheckpointReader(const std::string& path, const std::string& magic,
                                   const CheckpointKey& key)
    : path_(path) {
  auto text = read_text_file(path);
  if (!text) throw InputError(path + ": cannot read the checkpoint");
  buf_ = std::move(*text);
  if (buf_.compare(0, magic.size(), magic) != 0)
    throw InputError(path + ": not a densa checkpoint of this version (expected " + magic + ")");
  pos_ = magic.size();
  std::size_t n = 0;
  field(n);
  if (n > buf_.size()) throw InputError(path + ": corrupt checkpoint");
  CheckpointKey stored(n);
  for (auto& [name, value] : stored) {
    field(name);
    field(value);
  }
  const auto diff = key_differences(stored, key);
  if (!diff.empty()) {
    std::string all;
    for (const auto& d : diff) all += "\n  " + d;
    throw InputError(fmt::format("{}: checkpoint of a run with other inputs; remove it or use the "
                                 "same inputs. Differences:{}",
                                 path, all));
  }
}

std::vector<std::string> key_differences(const CheckpointKey& stored, const CheckpointKey& now) {
  std::map<std::string, std::string> a(stored.begin(), stored.end()), b(now.begin(), now.end());
  std::vector<std::string> out;
  for (const auto& [name, value] : b) {
    const auto it = a.find(name);
    if (it == a.end())
      out.push_back(fmt::format("{}: not in the checkpoint, this run {}", name, value));
    else if (it->second != value)
      out.push_back(fmt::format("{}: checkpoint {}, this run {}", name, it->second, value));
  }
  for (const auto& [name, value] : a)
    if (!b.count(name)) out.push_back(fmt::format("{}: checkpoint {}, not in this run", name, value));
  return out;
}

}  // namespace densa::io
