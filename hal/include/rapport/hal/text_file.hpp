// A whole file read as text, for every configuration, rule base, model and
// scenario rapport reads: one place that says what went wrong, so a
// directory or an unreadable file is a clear error, never an empty text.
// Header-only, so the libraries that need only status.hpp (fuzzy) need no
// link to rapport_hal.
#pragma once

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>

#include "rapport/hal/status.hpp"

namespace rapport::hal {

// The file's bytes, or "PATH: reason" (no such file, a directory, ...).
inline Result<std::string> read_text_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return Result<std::string>::error(path + ": is a directory, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) return Result<std::string>::error(path + ": cannot open: " + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return Result<std::string>::error(path + ": read error: " + std::strerror(errno));
  return text.str();
}

}  // namespace rapport::hal
