#include "core/io/file.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <filesystem>

namespace scat {
namespace fs = std::filesystem;

StatusOr<std::string> ReadFile(const std::string& path, Env* env) { return env->ReadFile(path); }

Status MakeDirs(const std::string& path, Env* env) { return env->MakeDirs(path); }

bool IsAtomicWriteTemporary(const std::string& file_name) { return file_name.find(".tmp.") != std::string::npos; }

Status WriteFileAtomic(const std::string& path, std::string_view bytes, Env* env) {
  static std::atomic<unsigned> counter{0};
  const fs::path final_path(path);
  const std::string dir = final_path.parent_path().string();
  if (!dir.empty()) RETURN_IF_ERROR(env->MakeDirs(dir));
  const std::string tmp = path + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
  ASSIGN_OR_RETURN(auto file, env->NewWritableFile(tmp));
  auto fail = [&](Status s) {
    (void)file->Close();        // best effort: the error that matters is s
    (void)env->RemoveFile(tmp);
    return s;
  };
  constexpr size_t kChunk = size_t{1} << 20;
  for (size_t done = 0; done < bytes.size(); done += kChunk) {
    Status s = file->Append(bytes.substr(done, std::min(kChunk, bytes.size() - done)));
    if (!s.ok()) return fail(std::move(s));
  }
  if (Status s = file->Sync(); !s.ok()) return fail(std::move(s));
  if (Status s = file->Close(); !s.ok()) return fail(std::move(s));
  if (Status s = env->RenameFile(tmp, path); !s.ok()) {
    (void)env->RemoveFile(tmp);
    return s;
  }
  // Make the rename itself durable; best effort: the new file is in place either way.
  (void)env->SyncDir(dir.empty() ? "." : dir);
  return Status::Ok();
}

}  // namespace scat
