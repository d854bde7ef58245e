// A floor under pthread stack sizes, for the metrics endpoint.
//
// Debian's civetweb (under prometheus::Exposer) asks for 100 KiB worker stacks. glibc
// places a thread's static TLS on its stack, and the libraries LibTorch brings in
// (OpenBLAS, glog, ...) hold about that much static TLS, so pthread_create fails with
// EINVAL and the Exposer throws "null context when constructing CivetServer". This
// definition, exported from the executable (server/CMakeLists.txt), raises requests below
// 1 MiB to 1 MiB and forwards to glibc's. Larger requests pass unchanged.
#include <dlfcn.h>
#include <pthread.h>

#include <algorithm>
#include <cstddef>

namespace {
constexpr size_t kMinThreadStack = 1 << 20;
using SetStackSize = int (*)(pthread_attr_t*, size_t);
}  // namespace

extern "C" int pthread_attr_setstacksize(pthread_attr_t* attr, size_t size) {
  static const auto real = reinterpret_cast<SetStackSize>(dlsym(RTLD_NEXT, "pthread_attr_setstacksize"));
  return real(attr, std::max(size, kMinThreadStack));
}
