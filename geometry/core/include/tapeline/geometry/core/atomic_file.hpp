// Atomic text files: a temporary file beside the target is written, flushed to disk (fsync), renamed over the
// target, and the folder is flushed, so a crash or a full disk leaves either the old file or the new one, never a
// part of either.
#pragma once

#include <tl/expected.hpp>

#include <string>

namespace tapeline::geometry {

// Writes `text` to `path` atomically: on failure `path` is as before and the error names it and the reason.
tl::expected<void, std::string> write_text_atomic(const std::string& path, const std::string& text);

}  // namespace tapeline::geometry
