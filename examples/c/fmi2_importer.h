/*
 * What the two FMI 2.0 importers (fmi_importer.c: Co-Simulation, me_importer.c: Model
 * Exchange) share: the platform's shared-library loader and absolute paths (dlopen/realpath, or
 * LoadLibrary/_fullpath for the MinGW-w64 build), the file URI of a folder, a variadic logger
 * that formats the FMU's message with vsnprintf as FMPy's does, a minimal modelDescription.xml
 * reader, and loading the FMU's functions by name with their official types.
 *
 * Include it first: the including file defines _XOPEN_SOURCE 700 (realpath, dlopen) before it.
 * Every function here is static and used by both importers.
 */
#ifndef SSTRUCT_FMI2_IMPORTER_H
#define SSTRUCT_FMI2_IMPORTER_H

#include "fmi2FunctionTypes.h"

#include <limits.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- the portability layer: shared libraries and absolute paths ---- */
#ifdef _WIN32
#include <windows.h>
#define PLATFORM_DIR "win64"
#define LIBRARY_SUFFIX ".dll"
#define PATH_LEN MAX_PATH
typedef HMODULE Library;
static Library library_open(const char *path) { return LoadLibraryA(path); }
/* GetProcAddress returns FARPROC; the caller stores it through a void* as with dlsym */
static void *library_symbol(Library lib, const char *name)
{
    FARPROC f = GetProcAddress(lib, name);
    void *p;
    memcpy(&p, &f, sizeof p);
    return p;
}
static void library_close(Library lib) { FreeLibrary(lib); }
static const char *library_error(void)
{
    static char text[64];
    snprintf(text, sizeof text, "Windows error %lu", (unsigned long)GetLastError());
    return text;
}
static int absolute_path(const char *path, char *out) { return _fullpath(out, path, PATH_LEN) != NULL; }
#else
#include <dlfcn.h>
#define PLATFORM_DIR "linux64"
#define LIBRARY_SUFFIX ".so"
#define PATH_LEN PATH_MAX
typedef void *Library;
static Library library_open(const char *path) { return dlopen(path, RTLD_NOW | RTLD_LOCAL); }
static void *library_symbol(Library lib, const char *name) { return dlsym(lib, name); }
static void library_close(Library lib) { dlclose(lib); }
static const char *library_error(void) { return dlerror(); }
static int absolute_path(const char *path, char *out) { return realpath(path, out) != NULL; }
#endif

/* The file URI of the absolute path `path` (RFC 8089): '\\' becomes '/', a drive path gets
 * "file:///C:/...", a POSIX one "file:///...", and every byte outside RFC 3986's unreserved
 * set and '/', ':' is percent-encoded (spaces, non-ASCII UTF-8). */
static void file_uri(const char *path, char *out, size_t len)
{
    static const char hex[] = "0123456789ABCDEF";
    size_t n = (size_t)snprintf(out, len, "%s", path[0] == '/' ? "file://" : "file:///");
    for (const unsigned char *p = (const unsigned char *)path; *p && n + 4 < len; p++) {
        unsigned char c = *p == '\\' ? '/' : *p;
        if ((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
            strchr("-._~/:", c) != NULL) {
            out[n++] = (char)c;
        } else {
            out[n++] = '%';
            out[n++] = hex[c >> 4];
            out[n++] = hex[c & 15];
        }
    }
    out[n] = '\0';
}

/* ---- the FMU's functions, loaded by name with their official types ---- */

/* A struct member `f` of the official type fmi2fTYPE, for an X-macro list of function names. */
#define FMI2_FIELD(f) fmi2##f##TYPE *f;

/* Loads fmi2`f` from `lib` into `fmu->f`, printing and counting (in `missing`) a missing one.
 * dlsym returns void*; POSIX guarantees it converts to a function pointer. */
#define FMI2_LOAD(f)                                                                             \
    *(void **)(&fmu->f) = library_symbol(lib, "fmi2" #f);                                        \
    if (fmu->f == NULL) {                                                                        \
        printf("FAIL missing symbol fmi2" #f "\n");                                             \
        missing++;                                                                               \
    }

/* Defines `Fmu`, a struct of the functions of the X-macro list LIST, and `int load(Library,
 * Fmu *)`, which loads them and returns how many are missing. */
#define FMI2_FUNCTION_TABLE(LIST)                                                                \
    typedef struct {                                                                             \
        LIST(FMI2_FIELD)                                                                         \
    } Fmu;                                                                                       \
    static int load(Library lib, Fmu *fmu)                                                       \
    {                                                                                            \
        int missing = 0;                                                                         \
        LIST(FMI2_LOAD)                                                                          \
        return missing;                                                                          \
    }

/* ---- the logger ---- */
typedef struct {
    int messages;
    int errors; /* messages with status Discard, Error or Fatal */
} LogCounts;

static void logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status,
                   fmi2String category, fmi2String message, ...)
{
    static const char *const names[] = {"OK", "Warning", "Discard", "Error", "Fatal", "Pending"};
    char text[2048];
    va_list args;
    va_start(args, message);
    vsnprintf(text, sizeof text, message ? message : "(null)", args);
    va_end(args);
    LogCounts *counts = env;
    counts->messages++;
    if (status >= fmi2Discard) {
        counts->errors++;
    }
    printf("log [%s] %s %s: %s\n", (unsigned)status <= fmi2Pending ? names[status] : "?",
           instance ? instance : "(null)", category ? category : "(null)", text);
}

/* ---- a minimal modelDescription.xml reader ---- */
static char *read_file(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (f == NULL) {
        return NULL;
    }
    char *text = NULL;
    if (fseek(f, 0, SEEK_END) == 0) {
        long size = ftell(f);
        if (size >= 0 && fseek(f, 0, SEEK_SET) == 0 && (text = malloc((size_t)size + 1))) {
            size_t got = fread(text, 1, (size_t)size, f);
            text[got] = '\0';
        }
    }
    fclose(f);
    return text;
}

/* Copies the value of attribute `attr` of the element starting at or before `at` (searching
 * forward to the element's '>') into `out`; returns 0 if absent. */
static int attribute(const char *at, const char *attr, char *out, size_t len)
{
    char key[64];
    snprintf(key, sizeof key, " %s=\"", attr);
    const char *end = strchr(at, '>');
    const char *p = strstr(at, key);
    if (p == NULL || (end != NULL && p > end)) {
        return 0;
    }
    p += strlen(key);
    const char *q = strchr(p, '"');
    if (q == NULL || (size_t)(q - p) >= len) {
        return 0;
    }
    memcpy(out, p, (size_t)(q - p));
    out[q - p] = '\0';
    return 1;
}

/* The <ScalarVariable> element of the variable `name`, or NULL (searched for in
 * <ModelVariables>: a <Unit name="N"> comes before the variable "N"). */
static const char *scalar_variable(const char *xml, const char *name)
{
    char key[128];
    snprintf(key, sizeof key, " name=\"%s\"", name);
    const char *variables = strstr(xml, "<ModelVariables");
    const char *p = strstr(variables != NULL ? variables : xml, key);
    if (p == NULL) {
        return NULL;
    }
    while (p > xml && *p != '<') {
        p--;
    }
    return p;
}

/* The value reference of the variable `name`, or UINT_MAX. */
static fmi2ValueReference value_reference(const char *xml, const char *name)
{
    char vr[32];
    const char *p = scalar_variable(xml, name);
    return p != NULL && attribute(p, "valueReference", vr, sizeof vr)
               ? (fmi2ValueReference)strtoul(vr, NULL, 10)
               : UINT_MAX;
}

#endif
