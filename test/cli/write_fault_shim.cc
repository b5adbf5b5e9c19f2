// LD_PRELOAD shim for the output fault tests (output_fault_test.sh): makes the
// file system fail under a tool, as a full disk or a broken mount would.
//   STE_FAULT_WRITE_BYTES=N  after N bytes written to regular files (not to
//                            standard output or error), every further write to
//                            a regular file fails with ENOSPC;
//   STE_FAULT_RENAME=1       every rename fails with EIO.
// Reads are untouched, so the inputs load and the fit runs as usual.
#include <dlfcn.h>
#include <errno.h>
#include <sys/stat.h>
#include <sys/uio.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>

namespace {

std::atomic<long long> g_written{0};

long long Limit() {
  static const long long limit = [] {
    const char* v = std::getenv("STE_FAULT_WRITE_BYTES");
    return v ? std::atoll(v) : -1LL;
  }();
  return limit;
}

bool IsRegularOutput(int fd) {
  if (fd <= 2) return false;
  struct stat st;
  return ::fstat(fd, &st) == 0 && S_ISREG(st.st_mode);
}

// True when a write of `n` bytes to fd must fail (and sets errno).
bool Refuse(int fd, size_t n) {
  const long long limit = Limit();
  if (limit < 0 || !IsRegularOutput(fd)) return false;
  if (g_written.fetch_add(static_cast<long long>(n)) + static_cast<long long>(n) <= limit) return false;
  errno = ENOSPC;
  return true;
}

template <typename F>
F Next(const char* name) {
  return reinterpret_cast<F>(::dlsym(RTLD_NEXT, name));
}

}  // namespace

extern "C" {

ssize_t write(int fd, const void* buf, size_t n) {
  static auto real = Next<ssize_t (*)(int, const void*, size_t)>("write");
  if (Refuse(fd, n)) return -1;
  return real(fd, buf, n);
}

ssize_t writev(int fd, const struct iovec* iov, int count) {
  static auto real = Next<ssize_t (*)(int, const struct iovec*, int)>("writev");
  size_t n = 0;
  for (int i = 0; i < count; ++i) n += iov[i].iov_len;
  if (Refuse(fd, n)) return -1;
  return real(fd, iov, count);
}

int rename(const char* from, const char* to) {
  static auto real = Next<int (*)(const char*, const char*)>("rename");
  const char* v = std::getenv("STE_FAULT_RENAME");
  if (v && v[0] == '1') {
    errno = EIO;
    return -1;
  }
  return real(from, to);
}

}  // extern "C"
