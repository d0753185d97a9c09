// Shared by the libFuzzer harnesses: the readers that take a path get the fuzzer's bytes through
// a per-process scratch file, and only the library's documented errors count as handled.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "tiro/io/error.hpp"

namespace tiro::fuzz {

/// Writes the input to a scratch file (one per process, so parallel jobs do not collide) and
/// returns its path. The extension matters to readers that dispatch on it.
inline std::string scratch_file(const std::uint8_t* data, std::size_t size,
                                const std::string& ext) {
  const auto path =
      (std::filesystem::temp_directory_path() / ("tiro-fuzz-" + std::to_string(::getpid()) + ext))
          .string();
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

/// Runs a reader on one input. InputError and ConfigError are the answers bad input should get;
/// any other exception escapes, and libFuzzer reports it as a crash.
/// TIRO_FUZZ_VERBOSE=1 prints each rejection, to check that a seed is accepted.
template <typename Reader>
int run_reader(Reader&& reader) {
  static const bool verbose = std::getenv("TIRO_FUZZ_VERBOSE") != nullptr;
  try {
    reader();
    if (verbose) std::fprintf(stderr, "accepted\n");
  } catch (const io::InputError& e) {
    if (verbose) std::fprintf(stderr, "rejected: %s\n", e.what());
  } catch (const io::ConfigError& e) {
    if (verbose) std::fprintf(stderr, "rejected: %s\n", e.what());
  }
  return 0;
}

}  // namespace tiro::fuzz
