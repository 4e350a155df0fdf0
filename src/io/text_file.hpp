#pragma once
// Whole files read back: the one reader of a file's text (configs, summaries, reduced results).
// Writing goes through io/atomic_file.hpp.
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>

namespace hardshock::io {

/// The bytes of `path`, or nothing when it cannot be opened.
inline std::optional<std::string> try_read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// The bytes of `path`; std::runtime_error "PATH cannot be read" when it cannot be opened.
inline std::string read_text(const std::filesystem::path& path) {
  auto text = try_read_text(path);
  if (!text) throw std::runtime_error(path.string() + " cannot be read");
  return std::move(*text);
}

/// `path` parsed as JSON; std::runtime_error naming the file when it cannot be read or parsed.
inline nlohmann::json read_json(const std::filesystem::path& path) {
  const std::string text = read_text(path);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(path.string() + " is not JSON: " + e.what());
  }
}

}  // namespace hardshock::io
