// Checkpoint archives (io/archive.hpp): exact round trips of every built-in kind and of
// visitor types, and damaged, truncated or foreign files refused with the path named.
#include "io/archive.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <string>
#include <vector>

namespace hardshock {
namespace {

namespace fs = std::filesystem;

struct Inner {
  std::vector<double> v;
  std::string name;
  template <class Ar>
  void serialize(Ar& ar) {
    ar(v, name);
  }
};

struct Outer {
  std::int64_t k = 0;
  bool flag = false;
  std::array<std::uint64_t, 4> rng{};
  std::map<std::string, double> scalars;
  std::vector<Inner> parts;
  std::pair<int, double> p{};
  template <class Ar>
  void serialize(Ar& ar) {
    ar(k, flag, rng, scalars, parts, p);
  }
};

Outer sample() {
  Outer o;
  o.k = -42;
  o.flag = true;
  o.rng = {1, 2, 0xffffffffffffffffULL, 4};
  o.scalars = {{"a", 0.1}, {"nan", std::numeric_limits<double>::quiet_NaN()}, {"neg0", -0.0}};
  o.parts = {{{1.0, 1e-300, std::numeric_limits<double>::infinity()}, "first"}, {{}, ""}};
  o.p = {7, 1.0 / 3.0};
  return o;
}

fs::path temp(const std::string& name) {
  return fs::temp_directory_path() /
         ("hardshock_archive_" + std::to_string(::getpid()) + "_" + name);
}

TEST(Archive, RoundTripIsExact) {
  const Outer o = sample();
  io::OutArchive out;
  out(o);
  Outer back;
  io::InArchive in(out.bytes());
  in(back);
  in.expect_end();
  EXPECT_EQ(back.k, o.k);
  EXPECT_EQ(back.flag, o.flag);
  EXPECT_EQ(back.rng, o.rng);
  ASSERT_EQ(back.scalars.size(), 3u);
  EXPECT_TRUE(std::isnan(back.scalars["nan"]));
  EXPECT_TRUE(std::signbit(back.scalars["neg0"]));
  EXPECT_EQ(back.scalars["a"], 0.1);
  ASSERT_EQ(back.parts.size(), 2u);
  EXPECT_EQ(back.parts[0].v, o.parts[0].v);
  EXPECT_EQ(back.parts[0].name, "first");
  EXPECT_TRUE(back.parts[1].v.empty());
  EXPECT_EQ(back.p, o.p);
}

TEST(Archive, ShortOrLongPayloadIsRefused) {
  io::OutArchive out;
  out(sample());
  const std::string& b = out.bytes();
  Outer back;
  io::InArchive cut(b.substr(0, b.size() - 3));
  EXPECT_THROW(cut(back), io::ArchiveError);
  io::InArchive longer(b + "xx");
  longer(back);
  EXPECT_THROW(longer.expect_end(), io::ArchiveError);
  // A length field far beyond the data must not allocate it.
  std::string huge(8, '\xff');
  io::InArchive h(huge);
  std::vector<double> v;
  EXPECT_THROW(h(v), io::ArchiveError);
}

TEST(Archive, FileRoundTripAndDamage) {
  const fs::path p = temp("file.bin");
  io::OutArchive out;
  out(sample());
  io::write_archive_file(p, "test thing", out.bytes());
  EXPECT_EQ(io::read_archive_file(p, "test thing"), out.bytes());
  // Another tag.
  try {
    io::read_archive_file(p, "other thing");
    ADD_FAILURE() << "a foreign tag was accepted";
  } catch (const io::ArchiveError& e) {
    EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos);
  }
  // One flipped bit anywhere: checksum.
  std::string bytes;
  {
    std::ifstream in(p, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  for (const std::size_t at : {std::size_t{3}, bytes.size() / 2, bytes.size() - 1}) {
    std::string bad = bytes;
    bad[at] ^= 0x10;
    std::ofstream(p, std::ios::binary | std::ios::trunc)
        .write(bad.data(), static_cast<std::streamsize>(bad.size()));
    EXPECT_THROW(io::read_archive_file(p, "test thing"), io::ArchiveError) << "flip at " << at;
  }
  // Truncated.
  std::ofstream(p, std::ios::binary | std::ios::trunc).write(bytes.data(), 20);
  EXPECT_THROW(io::read_archive_file(p, "test thing"), io::ArchiveError);
  fs::remove(p);
  EXPECT_THROW(io::read_archive_file(p, "test thing"), io::ArchiveError);
}

}  // namespace
}  // namespace hardshock
