// A kill at a chosen rename, for the fault tests: loaded with LD_PRELOAD, it counts the
// process's rename() calls (every atomic write ends in one) and sends itself SIGKILL at the
// RODPULL_TEST_KILL_AT_RENAME-th, before the rename is made or, with RODPULL_TEST_KILL_AFTER=1,
// just after it. With RODPULL_TEST_COUNT_RENAMES=FILE it only counts, and writes the count to
// FILE at exit.
#define _GNU_SOURCE
#include <dlfcn.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

static long calls = 0;

static void write_count(void) {
  const char* path = getenv("RODPULL_TEST_COUNT_RENAMES");
  if (path == NULL) return;
  FILE* f = fopen(path, "w");
  if (f != NULL) {
    fprintf(f, "%ld\n", calls);
    fclose(f);
  }
}

__attribute__((constructor)) static void init(void) { atexit(write_count); }

int rename(const char* from, const char* to) {
  static int (*real)(const char*, const char*) = NULL;
  if (real == NULL) real = (int (*)(const char*, const char*))dlsym(RTLD_NEXT, "rename");
  const char* at = getenv("RODPULL_TEST_KILL_AT_RENAME");
  const long target = at != NULL ? atol(at) : -1;
  const int after = getenv("RODPULL_TEST_KILL_AFTER") != NULL;
  ++calls;
  if (calls == target && !after) kill(getpid(), SIGKILL);
  const int rc = real(from, to);
  if (calls == target && after) kill(getpid(), SIGKILL);
  return rc;
}
