#include "recording/recording_paths.h"

#include <algorithm>

namespace vlp {

std::optional<std::string> recording_path_problem(std::string_view path) {
  if (path.empty()) return "empty path";
  if (path.size() > kMaxImagePathBytes) {
    return "path of " + std::to_string(path.size()) + " bytes, over the limit " + std::to_string(kMaxImagePathBytes);
  }
  for (const char c : path) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7F) return "control character in path";
    // A Windows separator would name a different file here than there.
    if (c == '\\') return "'\\' in path (use '/')";
  }
  if (path.front() == '/') return "absolute path (must be relative to the recording)";
  if (path.size() >= 2 && path[1] == ':') return "drive letter in path (must be relative to the recording)";
  std::size_t begin = 0;
  while (begin <= path.size()) {
    const std::size_t end = std::min(path.find('/', begin), path.size());
    const std::string_view part = path.substr(begin, end - begin);
    if (part.empty()) return "empty path component";
    if (part == "..") return "'..' leaves the recording's folder";
    if (part == ".") return "'.' component in path";
    begin = end + 1;
  }
  return std::nullopt;
}

}  // namespace vlp
