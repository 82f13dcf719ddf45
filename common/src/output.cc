#include "common/output.h"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "common/fields.h"

namespace common {

namespace fs = std::filesystem;

namespace {

// `shown` is the path the user gave, `folder` where it is to be written
void CheckWritable(const std::string& shown, const std::string& folder, const std::string& option) {
  const std::string fix = "choose a folder you can write to";
  std::error_code ec;
  fs::path at = fs::absolute(folder.empty() ? "." : folder, ec);
  while (!fs::exists(at, ec) && at.has_parent_path() && at != at.parent_path())
    at = at.parent_path();
  if (!fs::is_directory(at, ec))
    throw ConfigError(option + " " + shown + ": cannot write there (" + at.string() +
                      " is not a folder); " + fix);
  // permissions say too little (root passes them; /proc refuses anyway): try it
  const fs::path probe = at / (".umv_write_probe_" + std::to_string(getpid()));
  errno = 0;
  std::ofstream out(probe);
  const int err = errno;
  if (!out)
    throw ConfigError(option + " " + shown + ": cannot write in " + at.string() + " (" +
                      (err != 0 ? std::strerror(err) : "cannot create a file") + "); " + fix);
  out.close();
  fs::remove(probe, ec);
}

}  // namespace

void CheckWritableFolder(const std::string& folder, const std::string& option) {
  CheckWritable(folder, folder, option);
}

void CheckWritableFile(const std::string& path, const std::string& option) {
  const fs::path parent = fs::path(path).parent_path().empty() ? fs::path(".")
                                                               : fs::path(path).parent_path();
  std::error_code ec;
  if (!fs::is_directory(parent, ec))
    throw ConfigError(option + " " + path + ": cannot write there (the folder " +
                      parent.string() + " does not exist); create it or choose another path");
  CheckWritable(path, parent.string(), option);
}

}  // namespace common
