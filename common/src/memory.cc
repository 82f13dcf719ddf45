#include "common/memory.h"

#include <sys/resource.h>

#include <fstream>
#include <sstream>

#include "common/fields.h"

namespace common {
namespace {

// "Key:   1234 kB" lines of /proc files, in bytes
std::optional<std::uint64_t> ProcKiloBytes(const char* file, const std::string& key) {
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(key + ":", 0) != 0) continue;
    std::istringstream s(line.substr(key.size() + 1));
    std::uint64_t kb = 0;
    if (s >> kb) return kb * 1024;
  }
  return std::nullopt;
}

// a cgroup v2 file holding one number ("max" = unlimited)
std::optional<std::uint64_t> CgroupValue(const std::string& name) {
  std::ifstream in("/sys/fs/cgroup/" + name);
  std::string text;
  if (!(in >> text) || text == "max") return std::nullopt;
  try {
    return std::stoull(text);
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

void Tighten(std::optional<MemoryLimit>& best, std::uint64_t bytes, const std::string& source) {
  if (!best || bytes < best->bytes) best = MemoryLimit{bytes, source};
}

void RlimitLeft(std::optional<MemoryLimit>& best, int resource, const char* name,
                const char* used_key) {
  rlimit l{};
  if (getrlimit(resource, &l) != 0 || l.rlim_cur == RLIM_INFINITY) return;
  const std::uint64_t used = ProcKiloBytes("/proc/self/status", used_key).value_or(0);
  const std::uint64_t limit = l.rlim_cur;
  Tighten(best, limit > used ? limit - used : 0,
          std::string(name) + " (ulimit) less the process's " + used_key);
}

}  // namespace

std::optional<MemoryLimit> AvailableMemory() {
  std::optional<MemoryLimit> best;
  if (const auto avail = ProcKiloBytes("/proc/meminfo", "MemAvailable"))
    Tighten(best, *avail, "MemAvailable in /proc/meminfo");
  if (const auto max = CgroupValue("memory.max")) {
    const std::uint64_t current = CgroupValue("memory.current").value_or(0);
    Tighten(best, *max > current ? *max - current : 0, "the cgroup's memory.max less memory.current");
  }
  RlimitLeft(best, RLIMIT_AS, "RLIMIT_AS", "VmSize");
  RlimitLeft(best, RLIMIT_DATA, "RLIMIT_DATA", "VmData");
  return best;
}

std::string FormatBytes(std::uint64_t bytes) {
  std::ostringstream s;
  const double mb = static_cast<double>(bytes) / (1024.0 * 1024.0);
  if (mb >= 10240.0) {
    s.precision(1);
    s << std::fixed << mb / 1024.0 << " GB";
  } else {
    s << static_cast<std::uint64_t>(mb + 0.5) << " MB";
  }
  return s.str();
}

void CheckMemoryFits(std::uint64_t count, std::uint64_t bytes_each, const std::string& what,
                     const std::function<std::string(std::uint64_t fit)>& fix) {
  const auto available = AvailableMemory();
  const std::uint64_t needed = count * bytes_each;
  if (!available || needed <= available->bytes) return;
  throw ConfigError(what + " needs about " + FormatBytes(needed) + ", but " + available->source +
                    " leaves " + FormatBytes(available->bytes) + ": " +
                    fix(available->bytes / bytes_each));
}

}  // namespace common
