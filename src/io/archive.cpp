#include "io/archive.hpp"

#include <fstream>
#include <iterator>

#include "io/atomic_file.hpp"

namespace hardshock::io {
namespace {
constexpr char kMagic[8] = {'H', 'S', 'A', 'R', 'C', 'H', 'V', '1'};
}

std::uint64_t fnv1a64(std::string_view bytes, std::uint64_t h) {
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;
  }
  return h;
}

void write_archive_file(const std::filesystem::path& path, std::string_view tag,
                        const std::string& payload) {
  OutArchive frame;
  frame(std::string(tag), payload);
  std::string file(kMagic, sizeof kMagic);
  file += frame.bytes();
  const std::uint64_t sum = fnv1a64(file);
  file.append(reinterpret_cast<const char*>(&sum), sizeof sum);
  write_text_atomic(path, file);
}

std::string read_archive_file(const std::filesystem::path& path, std::string_view tag) {
  const std::string what = "checkpoint file " + path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ArchiveError(what + " cannot be read");
  std::string file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (file.size() < sizeof kMagic + sizeof(std::uint64_t) ||
      file.compare(0, sizeof kMagic, kMagic, sizeof kMagic) != 0)
    throw ArchiveError(what + " is not a hardshock archive (or is truncated)");
  std::uint64_t sum = 0;
  std::memcpy(&sum, file.data() + file.size() - sizeof sum, sizeof sum);
  file.resize(file.size() - sizeof sum);
  if (fnv1a64(file) != sum) throw ArchiveError(what + " is damaged (checksum mismatch)");
  InArchive frame(file.substr(sizeof kMagic), what);
  std::string got_tag, payload;
  frame(got_tag, payload);
  frame.expect_end();
  if (got_tag != tag)
    throw ArchiveError(what + " holds '" + got_tag + "', expected '" + std::string(tag) + "'");
  return payload;
}

}  // namespace hardshock::io
