// tapeline pen describe / replay.
#pragma once
#include <string>
namespace tapeline::app {
int pen_describe(const std::string& path);
int pen_replay(const std::string& path, bool json, bool real_time, double speed);
int pen_list();
int pen_record(const std::string& out, double seconds);
}  // namespace tapeline::app
