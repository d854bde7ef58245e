#include "core/kitti/split.h"

#include <cstdlib>
#include <sstream>

#include "core/io/file.h"

namespace scat::kitti {

StatusOr<std::vector<SplitEntry>> ParseSplit(std::string_view text) {
  std::vector<SplitEntry> out;
  std::istringstream in{std::string(text)};
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    std::istringstream ls(line);
    std::string folder, frame, side, extra;
    if (!(ls >> folder)) continue;  // blank
    auto bad = [&](const std::string& why) {
      return InvalidArgumentError("split line " + std::to_string(lineno) + " (" + line + "): " + why);
    };
    if (!(ls >> frame >> side) || (ls >> extra)) return bad("expected `<folder> <frame> <l|r>`");
    char* end = nullptr;
    long f = std::strtol(frame.c_str(), &end, 10);
    if (*end != '\0' || f < 0 || f > 2147483647L) return bad("frame is not a non-negative integer");
    if (side != "l" && side != "r") return bad("side must be l or r");
    if (folder.find('/') == std::string::npos) return bad("folder must be <date>/<drive folder>");
    out.push_back({folder, static_cast<int>(f), side[0]});
  }
  return out;
}

std::string FormatSplit(const std::vector<SplitEntry>& entries) {
  std::string s;
  for (const auto& e : entries) s += e.folder + " " + std::to_string(e.frame) + " " + e.side + "\n";
  return s;
}

StatusOr<std::vector<SplitEntry>> ReadSplitFile(const std::string& path) {
  ASSIGN_OR_RETURN(std::string text, ReadFile(path));
  auto r = ParseSplit(text);
  if (!r.ok()) return r.status().WithContext(path);
  return r;
}

Status WriteSplitFile(const std::string& path, const std::vector<SplitEntry>& entries) {
  return WriteFileAtomic(path, FormatSplit(entries));
}

}  // namespace scat::kitti
