// Output paths checked before the work that fills them: a run, an evaluation or a report
// that cannot be written is refused at once with the path and the fix, not after its work
// with a raw filesystem error.
#pragma once

#include <string>

namespace common {

/// Throws ConfigError "<option> <path>: cannot write there (<reason>); <fix>" unless a file
/// can be created in `folder`, or, when `folder` does not exist yet, in the nearest folder
/// above it that does (a probe file is made and removed).
void CheckWritableFolder(const std::string& folder, const std::string& option);

/// The same for the folder that is to hold the file `path`, which must exist.
void CheckWritableFile(const std::string& path, const std::string& option);

}  // namespace common
