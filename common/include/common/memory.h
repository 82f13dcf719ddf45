// How much memory this process may still take, so that a job too large for the machine is
// refused with the figure and the fix before it allocates (an allocation failure deep in
// ODE is a crash, not an error).
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>

namespace common {

struct MemoryLimit {
  std::uint64_t bytes = 0;  ///< what is left under the tightest limit
  std::string source;       ///< which limit, e.g. "MemAvailable in /proc/meminfo"
};

/// The tightest of: MemAvailable (/proc/meminfo); the cgroup's memory.max less its
/// memory.current (cgroup v2); RLIMIT_AS less VmSize and RLIMIT_DATA less VmData
/// (/proc/self/status). Nothing when none of them can be read or all are unlimited.
std::optional<MemoryLimit> AvailableMemory();

/// Throws ConfigError "<what> needs about N MB, but <source> leaves M MB: <fix(fit)>" when
/// `count` items of `bytes_each` exceed AvailableMemory(); `fit` is how many would fit.
void CheckMemoryFits(std::uint64_t count, std::uint64_t bytes_each, const std::string& what,
                     const std::function<std::string(std::uint64_t fit)>& fix);

/// Bytes as "N MB" (or "N.N GB" from 10 GB).
std::string FormatBytes(std::uint64_t bytes);

}  // namespace common
