#include "io/files.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace wavecat {

std::string toml_where(const std::string& path, const toml::source_region& r) {
  return path + ":" + std::to_string(r.begin.line) + ":" + std::to_string(r.begin.column);
}

namespace {
std::string where(const std::string& path, const std::string& option) {
  return option.empty() ? path : option + " " + path;
}
}  // namespace

void require_regular_file(const std::string& path, const std::string& option) {
  std::error_code ec;
  if (std::filesystem::is_regular_file(path, ec)) return;
  if (std::filesystem::is_directory(path, ec))
    throw std::runtime_error(where(path, option) + ": is a directory, not a file");
  throw std::runtime_error(where(path, option) + ": file not found");
}

toml::table parse_toml_file(const std::string& path) {
  require_regular_file(path);
  try {
    return toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw std::runtime_error(toml_where(path, e.source()) + ": " + std::string(e.description()));
  }
}

void write_file_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary);
    f << text;
    f.flush();
    if (!f) {
      std::remove(tmp.c_str());
      require_output_directory(path);  // names the usual cause
      throw std::runtime_error(path + ": cannot write file");
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": cannot write file (" + ec.message() + ")");
  }
}

void require_output_directory(const std::string& path, const std::string& option) {
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  std::error_code ec;
  if (dir.empty() || std::filesystem::is_directory(dir, ec)) return;
  const bool exists = std::filesystem::exists(dir, ec);
  if (ec) return;  // cannot tell: leave the diagnosis to the write itself
  throw std::runtime_error(where(path, option) + ": cannot write file (" +
                           (exists ? dir.string() + " is not a directory)"
                                   : "directory " + dir.string() + " does not exist)"));
}

}  // namespace wavecat
