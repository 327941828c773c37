// The session file (README "Session file"): the Document as versioned JSON. Doubles are written so that they read
// back bit for bit; saving is atomic (a temporary file beside the target, fsync, rename, fsync of the folder).
//
// Supports: version 1. Does not support: reading later versions (refused with the version named).
#pragma once

#include "tapeline/app/document.hpp"

#include <tl/expected.hpp>

#include <string>

namespace tapeline::app {

inline constexpr int kSessionVersion = 1;

struct SessionLimits {
  std::size_t max_strokes = 100'000;           // refuse sessions with more strokes
  std::size_t max_total_samples = 20'000'000;  // refuse sessions with more samples in all (memory guard)
};

std::string session_to_json(const Document& doc);
// Parses and checks a session (`name`, the file, starts every error): the format and version, an orthonormal
// plane, every stroke valid, choices and typed distances finite, cuts in order over accepted strokes.
tl::expected<Document, std::string> parse_session(const std::string& text, const std::string& name,
                                                  const SessionLimits& limits = {});
tl::expected<Document, std::string> read_session(const std::string& path, const SessionLimits& limits = {});
tl::expected<void, std::string> write_session(const Document& doc, const std::string& path);

// Lower-case hex SHA-256 of a file's bytes. Errors name the file.
tl::expected<std::string, std::string> sha256_file(const std::string& path);
std::string sha256_hex(const std::string& bytes);

}  // namespace tapeline::app
