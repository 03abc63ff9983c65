#pragma once
// Checkpoint files: a binary archive of a run's state behind a key that lists every input which
// changes the result (name = value lines). A resume reads the key first and refuses a run with
// other inputs, naming each input that differs. Written atomically (.part, then rename).
//
// The state is one list of fields that serves both directions: `ar.field(x)` writes x with a
// CheckpointWriter and reads it back with a CheckpointReader. Trivially copyable values go as
// bytes; std::vector and std::string with their size; Eigen::Vector3d as three doubles; a type
// with a free `serialize(Archive&, T&)` found by argument-dependent lookup field by field.
#include <Eigen/Core>
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "dem/common/error.hpp"

namespace densa::io {

using CheckpointKey = std::vector<std::pair<std::string, std::string>>;

class CheckpointWriter {
 public:
  CheckpointWriter(const std::string& magic, const CheckpointKey& key);
  // Writers only read the value; the const_cast lets one serialize() serve both directions.
  template <class T>
  void field(const T& v) {
    if constexpr (requires(CheckpointWriter& w, T& x) { serialize(w, x); }) {
      serialize(*this, const_cast<T&>(v));
    } else if constexpr (std::is_same_v<T, Eigen::Vector3d>) {
      for (int a = 0; a < 3; ++a) bytes(v[a]);
    } else if constexpr (std::is_same_v<T, std::string>) {
      bytes(v.size());
      buf_ += v;
    } else {
      bytes(v);
    }
  }
  template <class T>
  void field(const std::vector<T>& v) {
    bytes(v.size());
    for (const auto& e : v) field(e);
  }
  void save(const std::string& path) const;  // atomically

 private:
  template <class T>
  void bytes(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    buf_.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  std::string buf_;
};

class CheckpointReader {
 public:
  // Reads `path`, checks its magic and its key against `key`: InputError naming the file and
  // every input that differs (or a key line missing on either side).
  CheckpointReader(const std::string& path, const std::string& magic, const CheckpointKey& key);
  template <class T>
  void field(T& v) {
    if constexpr (requires(CheckpointReader& r, T& x) { serialize(r, x); }) {
      serialize(*this, v);
    } else if constexpr (std::is_same_v<T, Eigen::Vector3d>) {
      for (int a = 0; a < 3; ++a) bytes(v[a]);
    } else if constexpr (std::is_same_v<T, std::string>) {
      std::size_t n = 0;
      bytes(n);
      if (n > buf_.size() - pos_) throw InputError(path_ + ": corrupt checkpoint");
      v = buf_.substr(pos_, n);
      pos_ += n;
    } else {
      bytes(v);
    }
  }
  template <class T>
  void field(std::vector<T>& v) {
    std::size_t n = 0;
    bytes(n);
    if (n > buf_.size()) throw InputError(path_ + ": corrupt checkpoint");
    v.resize(n);
    for (auto& e : v) field(e);
  }

 private:
  template <class T>
  void bytes(T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    if (pos_ + sizeof v > buf_.size()) throw InputError(path_ + ": truncated checkpoint");
    std::memcpy(static_cast<void*>(&v), buf_.data() + pos_, sizeof v);
    pos_ += sizeof v;
  }
  std::string path_, buf_;
  std::size_t pos_ = 0;
};

// The lines in which two keys differ, as "name: checkpoint X, this run Y" (empty: same inputs).
std::vector<std::string> key_differences(const CheckpointKey& stored, const CheckpointKey& now);

}  // namespace densa::io
