// What every component process's command line shares: --config, --name, and config loading that
// resolves paths relative to the configuration file.
#pragma once

#include <filesystem>
#include <string>

namespace foresight {

// Folder of a configuration file (for paths inside it that are relative), "." if none.
inline std::string config_dir(const std::string& config_path) {
  if (config_path.empty()) return ".";
  const auto p = std::filesystem::path(config_path).parent_path();
  return p.empty() ? "." : p.string();
}

// `path` if absolute, else `dir/path`.
inline std::string resolve_path(const std::string& dir, const std::string& path) {
  if (path.empty() || std::filesystem::path(path).is_absolute()) return path;
  return (std::filesystem::path(dir) / path).string();
}

}  // namespace foresight
