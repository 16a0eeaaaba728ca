#pragma once
// Named records over the checked binary archive of io/binary.hpp: a payload of
// (name, bytes) records that a reader looks up by name, so records can be added to a
// format without breaking its readers, and a record a file lacks is named in the error.
//
// An object describes itself once for both directions with a member
//   template <class Ar> void archive(Ar& ar) { ar("count", n_); ar.nested("field", f_); }
// ArchiveWriter reads the members (it never changes them), ArchiveReader assigns them;
// `Ar::loading` tells an object which one it is talking to when the two differ (a sparse
// layout built on save, checked and scattered on load).
//
// Payload layout (little-endian, as written by this machine):
//   u64 record count, then per record: u64 name length, name bytes, u64 size, size bytes.
// Values: arithmetic types and enums as their bytes; std::string and std::vector<T> as a
// u64 count then the elements; std::array<T, N> and Eigen fixed vectors as N elements.
#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "grainline/core/error.hpp"
#include "grainline/io/binary.hpp"

namespace grainline::io {

namespace detail {
template <class T>
struct is_std_vector : std::false_type {};
template <class T, class A>
struct is_std_vector<std::vector<T, A>> : std::true_type {};
template <class T>
struct is_std_array : std::false_type {};
template <class T, std::size_t N>
struct is_std_array<std::array<T, N>> : std::true_type {};
template <class T>
concept eigen_fixed_vector = requires { T::RowsAtCompileTime; T::ColsAtCompileTime; } &&
                             (T::ColsAtCompileTime == 1) && (T::RowsAtCompileTime > 0);

template <class T>
void encode(BinaryWriter& w, const T& v) {
  if constexpr (std::is_arithmetic_v<T> || std::is_enum_v<T>) w.put(v);
  else if constexpr (std::is_same_v<T, std::string>) w.put(v);
  else if constexpr (eigen_fixed_vector<T>) {
    for (int k = 0; k < T::RowsAtCompileTime; ++k) encode(w, v[k]);
  } else if constexpr (is_std_array<T>::value) {
    for (const auto& e : v) encode(w, e);
  } else if constexpr (is_std_vector<T>::value) {
    w.put<std::uint64_t>(v.size());
    for (const auto& e : v) encode(w, e);
  } else {
    static_assert(sizeof(T) == 0, "io::archive: no encoding for this type; archive its members instead");
  }
}

template <class T>
void decode(BinaryReader& r, T& v) {
  if constexpr (std::is_arithmetic_v<T> || std::is_enum_v<T>) v = r.get<T>();
  else if constexpr (std::is_same_v<T, std::string>) v = r.get_string();
  else if constexpr (eigen_fixed_vector<T>) {
    for (int k = 0; k < T::RowsAtCompileTime; ++k) decode(r, v[k]);
  } else if constexpr (is_std_array<T>::value) {
    for (auto& e : v) decode(r, e);
  } else if constexpr (is_std_vector<T>::value) {
    // Every element takes at least one byte, so a corrupt count cannot ask for more
    // elements than bytes are left (get_vector bounds it the same way).
    using E = typename T::value_type;
    v = r.get_vector<E>([](BinaryReader& rr) { E e{}; decode(rr, e); return e; }, 1);
  } else {
    static_assert(sizeof(T) == 0, "io::archive: no decoding for this type; archive its members instead");
  }
}
}  // namespace detail

class ArchiveWriter {
 public:
  static constexpr bool loading = false;

  template <class T>
  void operator()(const std::string& name, const T& value) {
    BinaryWriter w;
    detail::encode(w, value);
    const std::string full = prefix_ + name;
    for (const auto& r : records_)
      require(r.first != full, "ArchiveWriter: record '", full, "' written twice");
    records_.emplace_back(full, w.bytes());
  }
  /// The records of an object with its own archive(), under "name.".
  template <class T>
  void nested(const std::string& name, const T& object) {
    const std::string saved = prefix_;
    prefix_ += name + ".";
    // archive() is shared with the reader, hence not const; the writer only reads.
    const_cast<T&>(object).archive(*this);
    prefix_ = saved;
  }

  std::vector<unsigned char> bytes() const {
    BinaryWriter w;
    w.put<std::uint64_t>(records_.size());
    for (const auto& [name, data] : records_) {
      w.put(name);
      w.put<std::uint64_t>(data.size());
      w.raw(data.data(), data.size());
    }
    return w.bytes();
  }
  /// Writes the records atomically (temporary file, fsync, rename: io/binary.hpp).
  void save(const std::string& path, const std::string& magic, std::uint32_t version) const {
    BinaryWriter w;
    const auto b = bytes();
    w.raw(b.data(), b.size());
    w.save(path, magic, version);
  }

 private:
  std::string prefix_;
  std::vector<std::pair<std::string, std::vector<unsigned char>>> records_;
};

class ArchiveReader {
 public:
  static constexpr bool loading = true;

  /// Records from a payload (bytes()); `what` names their origin in errors.
  static ArchiveReader from_bytes(std::vector<unsigned char> payload, std::string what) {
    ArchiveReader a;
    a.what_ = what;
    auto r = BinaryReader::from_bytes(std::move(payload), std::move(what));
    const auto n = r.get<std::uint64_t>();
    for (std::uint64_t i = 0; i < n; ++i) {
      std::string name = r.get_string();
      std::vector<unsigned char> data(static_cast<std::size_t>(r.get<std::uint64_t>()));
      if (!data.empty()) r.raw(data.data(), data.size());
      require(a.records_.emplace(name, std::move(data)).second, a.what_, ": record '", name, "' appears twice");
    }
    require(r.at_end(), a.what_, ": bytes after the last record");
    return a;
  }
  /// Reads and verifies a file written by ArchiveWriter::save (magic, version, checksum).
  static ArchiveReader load(const std::string& path, const std::string& magic, std::uint32_t version,
                            const std::string& what) {
    auto r = BinaryReader::load(path, magic, version, what);
    std::vector<unsigned char> all(r.remaining());
    if (!all.empty()) r.raw(all.data(), all.size());
    return from_bytes(std::move(all), what + " '" + path + "'");
  }

  bool has(const std::string& name) const { return records_.count(prefix_ + name) > 0; }

  template <class T>
  void operator()(const std::string& name, T& value) {
    const std::string full = prefix_ + name;
    auto it = records_.find(full);
    require(it != records_.end(), what_, " has no record '", full, "' (written by another version or for another kind of result?)");
    auto r = BinaryReader::from_bytes(it->second, what_ + ", record '" + full + "'");
    detail::decode(r, value);
    require(r.at_end(), what_, ": record '", full, "' is longer than its type (another kind of result?)");
  }
  template <class T>
  void nested(const std::string& name, T& object) {
    const std::string saved = prefix_;
    prefix_ += name + ".";
    object.archive(*this);
    prefix_ = saved;
  }
  const std::string& what() const { return what_; }

 private:
  std::string what_, prefix_;
  std::map<std::string, std::vector<unsigned char>> records_;
};

/// The payload of an object's records (for a message between ranks, or a file).
template <class T>
std::vector<unsigned char> archive_bytes(const T& object) {
  ArchiveWriter w;
  w.nested("result", object);
  return w.bytes();
}
/// Loads `object` (already constructed, e.g. a copy of an empty ensemble) from a payload
/// of archive_bytes; `what` names the payload in errors.
template <class T>
void load_archive_bytes(T& object, std::vector<unsigned char> payload, std::string what) {
  auto r = ArchiveReader::from_bytes(std::move(payload), std::move(what));
  r.nested("result", object);
}

}  // namespace grainline::io
