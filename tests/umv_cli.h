// Runs the umv binary for CLI tests: CTest sets UMV_BINARY to its path.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace umv_test {

struct UmvRun {
  int code = -1;    ///< exit code, -1 when it did not exit normally or UMV_BINARY is unset
  std::string out;  ///< standard output
  std::string err;  ///< standard error
};

/// Runs `umv ARGS` through the shell (ARGS may hold shell syntax) and captures its output;
/// `prefix` goes before the command (e.g. "ulimit -v 1000000; ").
inline UmvRun RunUmv(const std::string& args, const std::string& prefix = "") {
  namespace fs = std::filesystem;
  const char* bin = std::getenv("UMV_BINARY");
  if (bin == nullptr) return {-1, "", "UMV_BINARY not set: run through ctest"};
  const std::string tag = std::to_string(getpid());
  const fs::path out = fs::temp_directory_path() / ("umv_cli_out_" + tag);
  const fs::path err = fs::temp_directory_path() / ("umv_cli_err_" + tag);
  const std::string cmd = prefix + std::string(bin) + " " + args + " >" + out.string() + " 2>" + err.string();
  const int status = std::system(cmd.c_str());
  auto slurp = [](const fs::path& p) {
    std::ifstream in(p);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  };
  UmvRun r{WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out), slurp(err)};
  fs::remove(out);
  fs::remove(err);
  return r;
}

}  // namespace umv_test
