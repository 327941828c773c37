#include "tapeline/engine/renderer.hpp"

#include <stb_image.h>
#include <stb_image_write.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

namespace tapeline::engine {

tl::expected<void, std::string> write_png(const Image& image, const std::string& path) {
  if (image.width == 0 || image.height == 0 || image.rgba.size() != size_t(image.width) * image.height * 4)
    return tl::unexpected(path + ": refusing to write an empty or inconsistent image");
  // Atomic: write beside the target, then rename over it.
  const std::string tmp = path + ".tmp.png";
  if (!stbi_write_png(tmp.c_str(), int(image.width), int(image.height), 4, image.rgba.data(), int(image.width * 4))) {
    std::remove(tmp.c_str());
    return tl::unexpected(path + ": cannot write PNG (" + std::strerror(errno) + ")");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    return tl::unexpected(path + ": cannot move PNG into place (" + ec.message() + ")");
  }
  return {};
}

tl::expected<Image, std::string> read_png(const std::string& path) {
  int w = 0, h = 0, n = 0;
  unsigned char* data = stbi_load(path.c_str(), &w, &h, &n, 4);
  if (!data)
    return tl::unexpected(path + ": cannot read PNG (" + (stbi_failure_reason() ? stbi_failure_reason() : "unknown") +
                          ")");
  Image img;
  img.width = uint32_t(w);
  img.height = uint32_t(h);
  img.rgba.assign(data, data + size_t(w) * size_t(h) * 4);
  stbi_image_free(data);
  return img;
}

}  // namespace tapeline::engine
