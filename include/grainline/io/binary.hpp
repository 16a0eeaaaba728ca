#pragma once
// Little binary archive for checkpoints: a header with magic, format version and payload
// length, the payload, and an FNV-1a checksum of the payload. A truncated or corrupt file
// is detected before anything is used, and the error says which.
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <iterator>
#include <fstream>
#include <string>
#include <type_traits>
#include <vector>

#include "grainline/core/error.hpp"
#include "grainline/core/vec.hpp"
#include "grainline/io/replace_file.hpp"

namespace grainline::io {

inline std::uint64_t fnv1a64(const unsigned char* p, std::size_t n) {
  std::uint64_t h = 1469598103934665603ull;
  for (std::size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 1099511628211ull;
  }
  return h;
}

class BinaryWriter {
 public:
  template <class T>
  requires std::is_arithmetic_v<T> || std::is_enum_v<T>
  void put(T v) {
    raw(&v, sizeof v);
  }
  template <int D>
  void put(const Vec<D>& v) {
    for (int k = 0; k < D; ++k) put(v[k]);
  }
  void put(const std::string& s) {
    put<std::uint64_t>(s.size());
    raw(s.data(), s.size());
  }
  template <class T, class F>
  void put_vector(const std::vector<T>& v, F&& each) {
    put<std::uint64_t>(v.size());
    for (const auto& e : v) each(*this, e);
  }
  template <class T>
  void put_vector(const std::vector<T>& v) {
    put_vector(v, [](BinaryWriter& w, const T& e) { w.put(e); });
  }
  void raw(const void* p, std::size_t n) {
    if (n == 0) return;  // (memcpy from a null pointer is undefined even for 0 bytes)
    // resize + memcpy: GCC 12 warns falsely (-Wstringop-overflow) on insert() here.
    const std::size_t at = buf_.size();
    buf_.resize(at + n);
    std::memcpy(buf_.data() + at, p, n);
  }
  const std::vector<unsigned char>& bytes() const { return buf_; }

  /// Writes header + payload + checksum, whole or not at all (replace_file: a crash or kill
  /// during a save leaves the previous file whole).
  void save(const std::string& path, const std::string& magic, std::uint32_t version) const {
    const std::uint64_t n = buf_.size();
    const std::uint64_t h = fnv1a64(buf_.data(), buf_.size());
    replace_file(path, [&](std::FILE* f) {
      bool ok = std::fwrite(magic.data(), 1, magic.size(), f) == magic.size();
      ok = ok && std::fwrite(&version, sizeof version, 1, f) == 1;
      ok = ok && std::fwrite(&n, sizeof n, 1, f) == 1;
      ok = ok && (n == 0 || std::fwrite(buf_.data(), 1, n, f) == n);
      return ok && std::fwrite(&h, sizeof h, 1, f) == 1;
    });
  }

 private:
  std::vector<unsigned char> buf_;
};

class BinaryReader {
 public:
  /// Reads and verifies a whole file written by BinaryWriter::save.
  /// `what` names the kind of file in errors ("checkpoint", "ensemble file").
  static BinaryReader load(const std::string& path, const std::string& magic,
                           std::uint32_t version, const std::string& what = "checkpoint") {
    std::ifstream is(path, std::ios::binary);
    require(bool(is), "cannot open ", what, " '", path, "'");
    std::vector<unsigned char> all((std::istreambuf_iterator<char>(is)), std::istreambuf_iterator<char>());
    const std::size_t head = magic.size() + sizeof(std::uint32_t) + sizeof(std::uint64_t);
    require(all.size() >= head && std::memcmp(all.data(), magic.data(), magic.size()) == 0,
            "'", path, "' is not a grainline ", what, " (bad magic)");
    std::uint32_t ver;
    std::uint64_t n;
    std::memcpy(&ver, all.data() + magic.size(), sizeof ver);
    std::memcpy(&n, all.data() + magic.size() + sizeof ver, sizeof n);
    require(ver == version, what, " '", path, "' has format version ", ver,
            "; this build reads version ", version);
    require(all.size() >= head + sizeof(std::uint64_t) && n <= all.size() - head - sizeof(std::uint64_t),
            what, " '", path, "' is truncated: header announces ", n, " payload bytes, file has ",
            all.size() < head ? 0 : all.size() - head);
    require(all.size() == head + n + sizeof(std::uint64_t), what, " '", path,
            "' has ", all.size() - head - n - sizeof(std::uint64_t), " unexpected trailing bytes");
    std::uint64_t h;
    std::memcpy(&h, all.data() + head + n, sizeof h);
    require(h == fnv1a64(all.data() + head, n), what, " '", path,
            "' is corrupt: checksum mismatch");
    BinaryReader r;
    r.buf_.assign(all.begin() + head, all.begin() + head + n);
    r.path_ = path;
    return r;
  }

  /// Reads a block that travelled inside another file (a checkpoint's extra block);
  /// `what` names it in errors.
  static BinaryReader from_bytes(std::vector<unsigned char> bytes, std::string what) {
    BinaryReader r;
    r.buf_ = std::move(bytes);
    r.path_ = std::move(what);
    return r;
  }

  template <class T>
  requires std::is_arithmetic_v<T> || std::is_enum_v<T>
  T get() {
    if constexpr (std::is_same_v<T, bool>) {
      // A byte other than 0 or 1 loaded as a bool is undefined behaviour: refuse it.
      unsigned char b = 0;
      raw(&b, 1);
      require(b <= 1, "checkpoint '", path_, "' is corrupt: byte ", static_cast<unsigned>(b), " at offset ",
              pos_ - 1, " is not a bool (0 or 1)");
      return b == 1;
    } else {
      T v;
      raw(&v, sizeof v);
      return v;
    }
  }
  template <int D>
  Vec<D> get_vec() {
    Vec<D> v;
    for (int k = 0; k < D; ++k) v[k] = get<double>();
    return v;
  }
  std::string get_string() {
    const auto n = get_size(1);
    std::string s(n, '\0');
    raw(s.data(), n);
    return s;
  }
  /// Reads a vector written by put_vector; `min_bytes` per element bounds the announced
  /// count by what is left, so a corrupt count cannot ask for terabytes.
  template <class T, class F>
  std::vector<T> get_vector(F&& each, std::size_t min_bytes) {
    const auto n = get_size(min_bytes);
    std::vector<T> v;
    v.reserve(n);
    for (std::size_t i = 0; i < n; ++i) v.push_back(each(*this));
    return v;
  }
  template <class T>
  std::vector<T> get_vector() {
    return get_vector<T>([](BinaryReader& r) { return r.get<T>(); }, sizeof(T));
  }
  void raw(void* p, std::size_t n) {
    require(pos_ + n <= buf_.size(), "checkpoint '", path_, "' ends early (wanted ", n,
            " bytes at offset ", pos_, ")");
    if (n == 0) return;  // an empty block: memcpy of a null pointer would be UB, even for 0 bytes
    std::memcpy(p, buf_.data() + pos_, n);
    pos_ += n;
  }
  bool at_end() const { return pos_ == buf_.size(); }
  std::size_t remaining() const { return buf_.size() - pos_; }
  const std::string& path() const { return path_; }

 private:
  std::size_t get_size(std::size_t min_bytes) {
    const auto n = get<std::uint64_t>();
    require(min_bytes == 0 || n <= (buf_.size() - pos_) / min_bytes, "checkpoint '", path_,
            "' announces ", n, " elements but only ", buf_.size() - pos_, " bytes remain");
    return static_cast<std::size_t>(n);
  }
  std::vector<unsigned char> buf_;
  std::size_t pos_ = 0;
  std::string path_;
};

}  // namespace grainline::io
