// A file name's extension as the three programs compare it: ASCII-lowercased, with its dot
// (".png", ".yaml", "" for none), so "Frame.PNG" and "scene.YML" are what they look like.
#pragma once

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <string>

namespace diorama {

inline std::string lowercase_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

}  // namespace diorama
