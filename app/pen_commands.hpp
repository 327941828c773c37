// tapeline pen describe / replay.
#pragma once
#include <string>
namespace tapeline::app {
int pen_describe(const std::string& path);
int pen_replay(const std::string& path, bool json);
}  // namespace tapeline::app
