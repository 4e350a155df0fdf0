#pragma once
// Binary archives for checkpoints: exact (doubles as their bits), versioned, checksummed.
//
// One visitor per stateful type serves both directions: a member
//   template <class Ar> void serialize(Ar& ar) { ar(a, b, c); }
// (or a free `serialize(Ar&, T&)` found by ADL) lists the fields once; OutArchive appends
// them, InArchive reads them back in the same order. Arithmetic types, enums, std::string,
// std::vector, std::array, std::pair and std::map are built in. Native byte order (the
// checkpoint is for resuming on the same kind of machine, not an exchange format).
//
// Files (write_archive_file / read_archive_file): magic "HSARCHV1", a tag naming what the
// payload is, the payload size, the payload, and an FNV-1a 64 checksum of all that precedes
// it; written atomically (io/atomic_file). A truncated, corrupt or foreign file is an
// ArchiveError naming the path.
#include <array>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace hardshock::io {

struct ArchiveError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

namespace archive_detail {
template <class T>
struct is_vector : std::false_type {};
template <class T, class A>
struct is_vector<std::vector<T, A>> : std::true_type {};
template <class T>
struct is_array : std::false_type {};
template <class T, std::size_t N>
struct is_array<std::array<T, N>> : std::true_type {};
template <class T>
struct is_map : std::false_type {};
template <class K, class V, class C, class A>
struct is_map<std::map<K, V, C, A>> : std::true_type {};
template <class T>
struct is_pair : std::false_type {};
template <class A, class B>
struct is_pair<std::pair<A, B>> : std::true_type {};
template <class T>
inline constexpr bool is_raw = (std::is_arithmetic_v<T> ||
                                std::is_enum_v<T>)&&!std::is_same_v<T, bool>;
}  // namespace archive_detail

class OutArchive {
 public:
  static constexpr bool loading = false;
  template <class... T>
  void operator()(const T&... v) {
    (put(v), ...);
  }
  const std::string& bytes() const { return buf_; }

 private:
  void raw(const void* p, std::size_t n) {
    if (n > 0)
      buf_.append(static_cast<const char*>(p), n);  // (an empty vector's data() may be null)
  }
  template <class T>
  void put(const T& v) {
    namespace d = archive_detail;
    if constexpr (std::is_same_v<T, bool>) {
      const std::uint8_t b = v ? 1 : 0;
      raw(&b, 1);
    } else if constexpr (d::is_raw<T>) {
      raw(&v, sizeof v);
    } else if constexpr (std::is_same_v<T, std::string>) {
      put(static_cast<std::uint64_t>(v.size()));
      raw(v.data(), v.size());
    } else if constexpr (d::is_vector<T>::value) {
      put(static_cast<std::uint64_t>(v.size()));
      if constexpr (d::is_raw<typename T::value_type>)
        raw(v.data(), v.size() * sizeof(typename T::value_type));
      else
        for (const auto& e : v) put(e);
    } else if constexpr (d::is_array<T>::value) {
      for (const auto& e : v) put(e);
    } else if constexpr (d::is_pair<T>::value) {
      put(v.first);
      put(v.second);
    } else if constexpr (d::is_map<T>::value) {
      put(static_cast<std::uint64_t>(v.size()));
      for (const auto& [key, value] : v) {
        put(key);
        put(value);
      }
    } else if constexpr (requires(T & t, OutArchive & a) { t.serialize(a); }) {
      const_cast<T&>(v).serialize(*this);  // the visitor only reads when saving
    } else {
      serialize(*this, const_cast<T&>(v));
    }
  }
  std::string buf_;
};

class InArchive {
 public:
  static constexpr bool loading = true;
  explicit InArchive(std::string bytes, std::string what = "archive")
      : buf_(std::move(bytes)), what_(std::move(what)) {}
  template <class... T>
  void operator()(T&... v) {
    (get(v), ...);
  }
  bool at_end() const { return pos_ == buf_.size(); }
  /// Throws unless every byte was read (a payload of another layout).
  void expect_end() const {
    if (!at_end())
      throw ArchiveError(what_ + ": " + std::to_string(buf_.size() - pos_) +
                         " bytes left over (another layout)");
  }

 private:
  void raw(void* p, std::size_t n) {
    if (n > buf_.size() - pos_)
      throw ArchiveError(what_ + ": truncated (another layout, or a damaged file)");
    if (n == 0) return;  // (an empty vector's data() may be null)
    std::memcpy(p, buf_.data() + pos_, n);
    pos_ += n;
  }
  // A count of elements of `size` bytes each, checked against what is left (no huge allocation
  // from a damaged file).
  std::size_t count(std::size_t size) {
    std::uint64_t n = 0;
    get(n);
    if (size > 0 && n > (buf_.size() - pos_) / size)
      throw ArchiveError(what_ + ": a length runs past the end");
    return static_cast<std::size_t>(n);
  }
  template <class T>
  void get(T& v) {
    namespace d = archive_detail;
    if constexpr (std::is_same_v<T, bool>) {
      std::uint8_t b = 0;
      raw(&b, 1);
      if (b > 1) throw ArchiveError(what_ + ": a flag is neither 0 nor 1");
      v = b != 0;
    } else if constexpr (d::is_raw<T>) {
      raw(&v, sizeof v);
    } else if constexpr (std::is_same_v<T, std::string>) {
      v.resize(count(1));
      raw(v.data(), v.size());
    } else if constexpr (d::is_vector<T>::value) {
      using E = typename T::value_type;
      if constexpr (d::is_raw<E>) {
        v.resize(count(sizeof(E)));
        raw(v.data(), v.size() * sizeof(E));
      } else {
        v.clear();
        v.resize(count(1));
        for (auto& e : v) get(e);
      }
    } else if constexpr (d::is_array<T>::value) {
      for (auto& e : v) get(e);
    } else if constexpr (d::is_pair<T>::value) {
      get(v.first);
      get(v.second);
    } else if constexpr (d::is_map<T>::value) {
      v.clear();
      const std::size_t n = count(1);
      for (std::size_t k = 0; k < n; ++k) {
        typename T::key_type key{};
        typename T::mapped_type value{};
        get(key);
        get(value);
        v.emplace(std::move(key), std::move(value));
      }
    } else if constexpr (requires(T & t, InArchive & a) { t.serialize(a); }) {
      v.serialize(*this);
    } else {
      serialize(*this, v);
    }
  }
  std::string buf_;
  std::string what_;
  std::size_t pos_ = 0;
};

/// FNV-1a 64 of some bytes (checksums, run identities).
std::uint64_t fnv1a64(std::string_view bytes, std::uint64_t h = 0xcbf29ce484222325ULL);

/// Writes `payload` to `path` atomically, framed and checksummed, under `tag`.
void write_archive_file(const std::filesystem::path& path, std::string_view tag,
                        const std::string& payload);
/// The payload of a file written by write_archive_file with the same tag. Throws ArchiveError
/// naming the path if it cannot be read, is truncated, has another tag or a bad checksum.
std::string read_archive_file(const std::filesystem::path& path, std::string_view tag);

}  // namespace hardshock::io
