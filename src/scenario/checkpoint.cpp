#include "scenario/checkpoint.hpp"

#include <csignal>

namespace hardshock {
namespace {
std::atomic<int> g_stop{0};
static_assert(std::atomic<int>::is_always_lock_free, "the stop flag is set from a signal handler");

extern "C" void on_stop_signal(int sig) {
  g_stop.store(sig);
}

// The payload of every checkpoint file starts with the run identity and the realization index.
std::string tag_of(const std::string& scenario, const char* kind) {
  return "hardshock " + scenario + " " + kind;
}
}  // namespace

void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART | SA_RESETHAND;  // a second signal of the kind takes its default action
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

int stop_signal() {
  return g_stop.load(std::memory_order_relaxed);
}
void request_stop(int sig) {
  g_stop.store(sig);
}

Checkpoint::Checkpoint(std::filesystem::path dir, double interval, std::string scenario,
                       std::uint64_t run_id)
    : dir_(std::move(dir)), interval_(interval), scenario_(std::move(scenario)), run_id_(run_id) {}

std::filesystem::path Checkpoint::path(const char* kind, std::int64_t k) const {
  return dir_ / (std::string(kind) + "_" + std::to_string(k) + ".bin");
}

std::optional<io::InArchive> Checkpoint::open(const char* kind, std::int64_t k) const {
  const auto p = path(kind, k);
  if (!std::filesystem::exists(p)) return std::nullopt;
  io::InArchive ar(io::read_archive_file(p, tag_of(scenario_, kind)),
                   "checkpoint file " + p.string());
  std::uint64_t id = 0;
  std::int64_t index = -1;
  ar(id, index);
  if (id != run_id_ || index != k)
    throw io::ArchiveError("checkpoint file " + p.string() +
                           " belongs to another run (its config differs)");
  return ar;
}

void Checkpoint::save_collapse(std::int64_t k, const std::string& message) const {
  io::OutArchive ar;
  ar(message);
  write("collapsed", k, ar);
  std::error_code ec;
  std::filesystem::remove(path("partial", k), ec);
}

std::optional<std::string> Checkpoint::load_collapse(std::int64_t k) const {
  auto ar = open("collapsed", k);
  if (!ar) return std::nullopt;
  std::string message;
  (*ar)(message);
  ar->expect_end();
  return message;
}

void Checkpoint::write(const char* kind, std::int64_t k, const io::OutArchive& ar) const {
  io::OutArchive head;
  head(run_id_, k);
  io::write_archive_file(path(kind, k), tag_of(scenario_, kind), head.bytes() + ar.bytes());
}

}  // namespace hardshock
