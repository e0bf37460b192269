// A full disk for the fault tests, without privileges: loaded with LD_PRELOAD, it lets the
// process write RODPULL_TEST_WRITE_BUDGET bytes to files (descriptors >= 3; the terminal and
// pipes on 0-2 are spared), then fails every further write with ENOSPC, as a full file system
// does. Writes that straddle the budget are cut short, as the kernel cuts them.
#define _GNU_SOURCE
#include <dlfcn.h>
#include <errno.h>
#include <stdlib.h>
#include <sys/types.h>
#include <sys/uio.h>
#include <unistd.h>

static long long budget = -2;  // -2: not read yet, -1: no limit

static long long left(void) {
  if (budget == -2) {
    const char* s = getenv("RODPULL_TEST_WRITE_BUDGET");
    budget = s != NULL ? atoll(s) : -1;
  }
  return budget;
}

static ssize_t allowed(int fd, size_t n) {
  if (fd < 3 || left() < 0) return (ssize_t)n;
  if (budget == 0) {
    errno = ENOSPC;
    return -1;
  }
  return (ssize_t)((long long)n < budget ? (long long)n : budget);
}

static void spend(int fd, ssize_t done) {
  if (fd >= 3 && budget > 0 && done > 0) budget -= done;
}

ssize_t write(int fd, const void* buf, size_t n) {
  static ssize_t (*real)(int, const void*, size_t) = NULL;
  if (real == NULL) real = (ssize_t(*)(int, const void*, size_t))dlsym(RTLD_NEXT, "write");
  const ssize_t k = allowed(fd, n);
  if (k < 0) return -1;
  const ssize_t done = real(fd, buf, (size_t)k);
  spend(fd, done);
  return done;
}

ssize_t pwrite(int fd, const void* buf, size_t n, off_t off) {
  static ssize_t (*real)(int, const void*, size_t, off_t) = NULL;
  if (real == NULL) real = (ssize_t(*)(int, const void*, size_t, off_t))dlsym(RTLD_NEXT, "pwrite");
  const ssize_t k = allowed(fd, n);
  if (k < 0) return -1;
  const ssize_t done = real(fd, buf, (size_t)k, off);
  spend(fd, done);
  return done;
}

ssize_t pwrite64(int fd, const void* buf, size_t n, off_t off) { return pwrite(fd, buf, n, off); }

ssize_t writev(int fd, const struct iovec* iov, int cnt) {
  static ssize_t (*real)(int, const struct iovec*, int) = NULL;
  if (real == NULL) real = (ssize_t(*)(int, const struct iovec*, int))dlsym(RTLD_NEXT, "writev");
  size_t n = 0;
  for (int i = 0; i < cnt; ++i) n += iov[i].iov_len;
  if (fd >= 3 && left() >= 0 && (long long)n > budget) {
    // Straddling writes go one buffer at a time through write(), which cuts them.
    ssize_t total = 0;
    for (int i = 0; i < cnt; ++i) {
      const ssize_t d = write(fd, iov[i].iov_base, iov[i].iov_len);
      if (d < 0) return total > 0 ? total : -1;
      total += d;
      if ((size_t)d < iov[i].iov_len) break;
    }
    return total;
  }
  const ssize_t done = real(fd, iov, cnt);
  spend(fd, done);
  return done;
}
