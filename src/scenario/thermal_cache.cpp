#include "scenario/thermal_cache.hpp"

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <iterator>
#include <stdexcept>
#include <string>

#include "io/archive.hpp"

namespace hardshock {
namespace {

constexpr std::string_view kTag = "hardshock thermalized state";

std::string hex16(std::uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

// The bytes of the file this code was loaded from, hashed once per process: the engine that made
// an entry is part of its identity (a rebuilt binary never reads the entries of another). That
// file is the executable for the CLI and the tests, the extension module under Python (whose
// /proc/self/exe is the interpreter): the mapping of this very function says which.
std::uint64_t binary_hash() {
  static const std::uint64_t h = [] {
    const auto here = reinterpret_cast<std::uintptr_t>(&binary_hash);
    std::ifstream maps("/proc/self/maps");
    std::string line, file = "/proc/self/exe";
    while (std::getline(maps, line)) {
      unsigned long long lo = 0, hi = 0;
      int path_at = 0;
      if (std::sscanf(line.c_str(), "%llx-%llx %*s %*s %*s %*s %n", &lo, &hi, &path_at) < 2)
        continue;
      if (here >= lo && here < hi && path_at > 0 && line[path_at] == '/') {
        file = line.substr(static_cast<std::size_t>(path_at));
        break;
      }
    }
    std::ifstream in(file, std::ios::binary);
    if (!in) throw std::runtime_error("thermal cache: cannot read this binary (" + file + ")");
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    return io::fnv1a64(bytes);
  }();
  return h;
}

// Both ways: Ar an InArchive with U, E non-const, or an OutArchive with them const.
template <class Ar, class U, class E>
void serialize_entry(Ar& ar, U& cls, U& seed, E& e) {
  auto& m = e.thermalized.moments;
  ar(cls, seed, e.engine, e.thermalized.kinetic_energy, m.temperature, m.kurtosis,
     m.kurtosis_stderr, e.thermalized.collisions);
}

}  // namespace

ThermalCache::ThermalCache(std::filesystem::path dir) : dir_(std::move(dir)) {}

std::uint64_t ThermalCache::thermal_class(const Config& cfg) {
  std::string material = "hardshock thermal class 1\nbinary " + hex16(binary_hash()) + "\n";
  for (const auto& [key, value] : cfg.flat())
    if (!post_thermal_key(key)) material += key + " = " + value + "\n";
  return io::fnv1a64(material);
}

std::filesystem::path ThermalCache::path(std::uint64_t thermal_class, std::uint64_t seed) const {
  return dir_ / hex16(thermal_class) / (hex16(seed) + ".bin");
}

std::optional<ThermalEntry> ThermalCache::load(std::uint64_t thermal_class,
                                               std::uint64_t seed) const {
  const auto p = path(thermal_class, seed);
  std::error_code ec;
  if (!std::filesystem::exists(p, ec)) return std::nullopt;
  try {
    io::InArchive ar(io::read_archive_file(p, kTag), "thermal cache entry " + p.string());
    ThermalEntry e;
    std::uint64_t cls = 0, s = 0;
    serialize_entry(ar, cls, s, e);
    ar.expect_end();
    if (cls != thermal_class || s != seed) throw io::ArchiveError("another class or seed");
    return e;
  } catch (const std::exception& x) {
    // A damaged entry is recomputed (and replaced), never fatal: the cache only saves time.
    std::cerr << "hardshock: thermal cache entry " << p.string() << " not used (" << x.what()
              << "); thermalizing\n";
    return std::nullopt;
  }
}

void ThermalCache::save(std::uint64_t thermal_class, std::uint64_t seed,
                        const ThermalEntry& e) const {
  const auto p = path(thermal_class, seed);
  std::filesystem::create_directories(p.parent_path());
  io::OutArchive ar;
  serialize_entry(ar, thermal_class, seed, e);
  io::write_archive_file(p, kTag, ar.bytes());
}

Thermalized thermalize_cached(Simulation& sim, double t_end, PhaseWatch& watch,
                              const RealizationContext& ctx, const Config& cfg) {
  const ThermalCache* cache = ctx.options.thermal_cache;
  // --check audits the thermalization too: it runs.
  if (!cache || ctx.options.check) return thermalize(sim, t_end, watch);
  const std::uint64_t thermal_class = ThermalCache::thermal_class(cfg);
  if (auto hit = cache->load(thermal_class, ctx.seed)) {
    sim.load_state_for_rebuild(hit->engine);
    return hit->thermalized;
  }
  const Thermalized th = thermalize(sim, t_end, watch);
  cache->save(thermal_class, ctx.seed, ThermalEntry{sim.save_state_for_rebuild(), th});
  return th;
}

}  // namespace hardshock
