// Whole-file reads and atomic writes.
//
// WriteFileAtomic writes to a temporary file in the destination's directory, fsyncs it and
// renames it over the final name, so a reader sees either the old file or the new one and a
// crash never leaves a half-written file under the final name. A failure at any point (create,
// any write, fsync, close, rename) removes the temporary file and leaves the final name as it
// was. Every call goes through an Env (env.h: the real file system unless a test passes one).
//
// Thread-safety: free functions; concurrent writes to one path leave one of the writers' bytes.
#pragma once

#include <string>
#include <string_view>

#include "core/io/env.h"
#include "core/util/status.h"

namespace scat {

// NOT_FOUND when missing, PERMISSION_DENIED / INTERNAL on other failures.
StatusOr<std::string> ReadFile(const std::string& path, Env* env = Env::Default());

// Creates missing parent directories. The temp file is removed on failure.
// The bytes go out in chunks of 1 MiB; a full disk is RESOURCE_EXHAUSTED.
Status WriteFileAtomic(const std::string& path, std::string_view bytes, Env* env = Env::Default());

// Whether `file_name` (no directory) is one of WriteFileAtomic's temporaries
// ("<name>.tmp.<pid>.<n>"), e.g. left behind by a writer that was killed.
bool IsAtomicWriteTemporary(const std::string& file_name);

// Creates a directory and its parents (OK when it exists).
Status MakeDirs(const std::string& path, Env* env = Env::Default());

}  // namespace scat
