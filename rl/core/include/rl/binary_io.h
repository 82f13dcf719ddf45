// Little binary writer and reader for checkpoints: trivially copyable values, vectors and
// strings in native byte order (x86-64: little-endian), with bounds checks on reading.
#pragma once

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace rl {

/// FNV-1a 64-bit hash: the checksum of checkpoint and policy payloads. `h` continues the
/// hash of the bytes before `data` (their Fnv1a64), for data read in chunks.
inline std::uint64_t Fnv1a64(std::string_view data, std::uint64_t h = 0xcbf29ce484222325ull) {
  for (unsigned char c : data) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return h;
}

class BinaryWriter {
 public:
  template <class T>
  void Put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto* p = reinterpret_cast<const char*>(&v);
    data_.append(p, sizeof(T));
  }
  template <class T>
  void PutVector(const std::vector<T>& v) {
    Put<std::uint64_t>(v.size());
    PutArray(v.data(), v.size());
  }
  template <class T>
  void PutArray(const T* p, std::size_t n) {
    static_assert(std::is_trivially_copyable_v<T>);
    data_.append(reinterpret_cast<const char*>(p), n * sizeof(T));
  }
  void PutString(const std::string& s) {
    Put<std::uint64_t>(s.size());
    data_.append(s);
  }
  const std::string& data() const { return data_; }

 private:
  std::string data_;
};

/// Thrown when a reader runs past its data.
class TruncatedError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class BinaryReader {
 public:
  explicit BinaryReader(const std::string& data) : data_(data) {}
  template <class T>
  T Get() {
    static_assert(std::is_trivially_copyable_v<T>);
    T v;
    Need(sizeof(T));
    std::memcpy(&v, data_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  template <class T>
  std::vector<T> GetVector() {
    const auto n = Get<std::uint64_t>();
    if (n > (data_.size() - pos_) / sizeof(T)) throw TruncatedError("the data ends early");
    std::vector<T> v(n);  // (a corrupted length does not allocate beyond the data)
    GetArray(v.data(), n);
    return v;
  }
  template <class T>
  void GetArray(T* p, std::size_t n) {
    Need(n * sizeof(T));
    std::memcpy(p, data_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
  }
  std::string GetString() {
    const auto n = Get<std::uint64_t>();
    Need(n);
    std::string s = data_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  bool done() const { return pos_ == data_.size(); }
  std::size_t position() const { return pos_; }

 private:
  void Need(std::size_t n) const {
    if (n > data_.size() - pos_) throw TruncatedError("the data ends early");
  }
  const std::string& data_;
  std::size_t pos_ = 0;
};

}  // namespace rl
