/*
 * dynlib.h: what fly_loop.c and fly_loop3.c need of the operating system, for POSIX and for
 * Windows, so the same master loads the Linux binaries (dlopen) or, cross-built with
 * `python -m ziglang cc -target x86_64-windows-gnu` and run under wine or on Windows, the
 * win64 DLLs (LoadLibrary): dlopen, dlsym, dlclose, dlerror; a monotonic clock; the FMUs'
 * binaries folders (FMI 2.0 and 3.0 names) and the shared library suffix of this platform.
 */
#ifndef DYNLIB_H
#define DYNLIB_H

#ifdef __GNUC__
#define DYNLIB_UNUSED __attribute__((unused))
#else
#define DYNLIB_UNUSED
#endif

#ifdef _WIN32
#include <windows.h>
#include <stdio.h>

#define RTLD_NOW 0
#define RTLD_LOCAL 0
#define LIB_SUFFIX ".dll"
#define BINARIES_FMI2 "win64"
#define BINARIES_FMI3 "x86_64-windows"

static char dynlib_error_text[64];

static DYNLIB_UNUSED void *dlopen(const char *path, int flags) {
    (void)flags;
    return (void *)LoadLibraryA(path);
}

static DYNLIB_UNUSED void *dlsym(void *lib, const char *name) {
    return (void *)GetProcAddress((HMODULE)lib, name);
}

static DYNLIB_UNUSED int dlclose(void *lib) { return FreeLibrary((HMODULE)lib) ? 0 : 1; }

static DYNLIB_UNUSED const char *dlerror(void) {
    snprintf(dynlib_error_text, sizeof dynlib_error_text, "Windows error %lu",
             (unsigned long)GetLastError());
    return dynlib_error_text;
}

/* seconds of a monotonic clock */
static DYNLIB_UNUSED double monotonic_seconds(void) {
    LARGE_INTEGER f, c;
    QueryPerformanceFrequency(&f);
    QueryPerformanceCounter(&c);
    return (double)c.QuadPart / (double)f.QuadPart;
}

#else
#include <dlfcn.h>
#include <time.h>

#define LIB_SUFFIX ".so"
#define BINARIES_FMI2 "linux64"
#if defined(__aarch64__)
#define BINARIES_FMI3 "aarch64-linux"
#else
#define BINARIES_FMI3 "x86_64-linux"
#endif

static DYNLIB_UNUSED double monotonic_seconds(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}
#endif

#endif
