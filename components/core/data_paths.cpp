#include "data_paths.h"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <system_error>

#include "config.h"

namespace foresight {

namespace fs = std::filesystem;

namespace {

// The source tree's folder holding data of `kind` ("" for data made only at build time).
std::string source_subdir(const std::string& kind) {
  if (kind == "scenarios") return "planner/scenarios";
  if (kind == "launch") return "launch";
  if (kind == "idl") return "idl";
  return "";
}

bool is_dir(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}

bool is_file(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

// True when `exe_dir` is the build tree's bin folder this program was built into: only that copy
// may read the source tree (an installed copy never does, even on the machine that built it).
bool in_build_tree(const fs::path& exe_dir) {
#ifdef FORESIGHT_BUILD_BIN_DIR
  std::error_code ec;
  return fs::equivalent(exe_dir, fs::path(FORESIGHT_BUILD_BIN_DIR), ec);
#else
  (void)exe_dir;
  return false;
#endif
}

}  // namespace

std::string self_exe() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) throw std::runtime_error("readlink /proc/self/exe failed: " + std::string(std::strerror(errno)));
  buf[n] = 0;
  return buf;
}

std::vector<std::string> data_dirs(const std::string& kind) {
  std::vector<std::string> dirs;
  const fs::path exe_dir = fs::path(self_exe()).parent_path();
  const fs::path share = exe_dir.parent_path() / "share" / "foresight" / kind;
  if (is_dir(share)) dirs.push_back(share.lexically_normal().string());
#ifdef FORESIGHT_SOURCE_DIR
  const std::string sub = source_subdir(kind);
  if (!sub.empty() && in_build_tree(exe_dir)) {
    const fs::path src = fs::path(FORESIGHT_SOURCE_DIR) / sub;
    if (is_dir(src)) dirs.push_back(src.string());
  }
#endif
  return dirs;
}

std::string find_data_file(const std::string& kind, const std::string& path) {
  if (path.empty()) return "";
  if (is_file(path)) return path;
  if (fs::path(path).is_absolute()) return "";
  for (const auto& d : data_dirs(kind)) {
    for (const fs::path& p : {fs::path(d) / path, fs::path(d) / (path + ".textproto")})
      if (is_file(p)) return p.string();
  }
  return "";
}

std::string require_data_file(const std::string& kind, const std::string& path) {
  const std::string found = find_data_file(kind, path);
  if (!found.empty()) return found;
  std::error_code ec;
  if (!path.empty() && fs::is_directory(path, ec))
    throw ConfigError(path + ": is a directory, not a " + kind.substr(0, kind.size() - (kind.back() == 's' ? 1 : 0)) +
                      " file (name a .textproto file in it)");
  std::string where;
  for (const auto& d : data_dirs(kind)) where += (where.empty() ? "" : ", ") + d;
  throw ConfigError(path + ": no such file, neither from the current folder nor in the " + kind + " folders (" +
                    (where.empty() ? std::string("none found beside ") + self_exe() : where) + ")");
}

}  // namespace foresight
