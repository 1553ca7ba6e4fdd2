/*
 * A preloaded shim over the libm functions the FMUs import (sin, cos, sincos, pow, atan,
 * atan2), for the old-distribution test: two glibc releases may round a libm result
 * differently in the last bit, and that alone would make two runs of one FMU differ.
 *
 *   LIBM_REPLAY=record:FILE  every call's arguments and results (from the real libm) are
 *                            written to FILE;
 *   LIBM_REPLAY=replay:FILE  every call must have bitwise the arguments recorded for it, and
 *                            returns the recorded results; at exit, one line on stderr:
 *                            "libm_replay: N calls, K results differ from this system's libm
 *                            (sin K1, cos K2, ...)".
 *
 * Replaying inside the old distribution what the build machine's libm returned shows that
 * the FMU's own code computes bitwise the same there; K counts what the distribution's libm
 * changes. A call whose arguments differ from the recording ends the process (exit 5).
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { SIN = 1, COS, SINCOS, POW, ATAN, ATAN2 };
static const char *const NAMES[] = {"", "sin", "cos", "sincos", "pow", "atan", "atan2"};

struct call {
    uint32_t function;
    uint32_t unused;
    double arguments[2];
    double results[2];
};

static FILE *file;
static int replaying;
static long calls, differing, differing_by_function[7];

static void fail(const char *what) {
    fprintf(stderr, "libm_replay: %s\n", what);
    exit(5);
}

__attribute__((constructor)) static void open_file(void) {
    const char *setting = getenv("LIBM_REPLAY");
    if (!setting) return;
    if (!strncmp(setting, "record:", 7)) {
        file = fopen(setting + 7, "wb");
    } else if (!strncmp(setting, "replay:", 7)) {
        replaying = 1;
        file = fopen(setting + 7, "rb");
    } else {
        fail("LIBM_REPLAY must be record:FILE or replay:FILE");
    }
    if (!file) fail("cannot open the file of LIBM_REPLAY");
}

__attribute__((destructor)) static void close_file(void) {
    if (!file) return;
    if (replaying) {
        struct call rest;
        if (fread(&rest, sizeof rest, 1, file) == 1) fail("fewer calls than recorded");
        fprintf(stderr, "libm_replay: %ld calls, %ld results differ from this system's libm (", calls, differing);
        for (int f = SIN; f <= ATAN2; f++) fprintf(stderr, "%s%s %ld", f == SIN ? "" : ", ", NAMES[f], differing_by_function[f]);
        fprintf(stderr, ")\n");
    }
    fclose(file);
}

/* The C library's own function of that name (libm, loaded here by name: the shim's own
   definitions come first in the global scope). */
static void *real(const char *name) {
    static void *libm;
    if (!libm && !(libm = dlopen("libm.so.6", RTLD_NOW | RTLD_LOCAL))) fail(dlerror());
    void *f = dlsym(libm, name);
    if (!f) fail(name);
    return f;
}

/* Runs the real function on the arguments, then records or replays the call. */
static void through(uint32_t function, double a, double b, double results[2]) {
    struct call own = {function, 0, {a, b}, {0.0, 0.0}};
    switch (function) {
    case SIN: own.results[0] = ((double (*)(double))real("sin"))(a); break;
    case COS: own.results[0] = ((double (*)(double))real("cos"))(a); break;
    case SINCOS: ((void (*)(double, double *, double *))real("sincos"))(a, &own.results[0], &own.results[1]); break;
    case POW: own.results[0] = ((double (*)(double, double))real("pow"))(a, b); break;
    case ATAN: own.results[0] = ((double (*)(double))real("atan"))(a); break;
    case ATAN2: own.results[0] = ((double (*)(double, double))real("atan2"))(a, b); break;
    }
    calls++;
    if (!file) {
        memcpy(results, own.results, sizeof own.results);
    } else if (!replaying) {
        if (fwrite(&own, sizeof own, 1, file) != 1) fail("cannot write the recording");
        memcpy(results, own.results, sizeof own.results);
    } else {
        struct call recorded;
        if (fread(&recorded, sizeof recorded, 1, file) != 1) fail("more calls than recorded");
        if (recorded.function != function || memcmp(recorded.arguments, own.arguments, sizeof own.arguments)) {
            fprintf(stderr, "libm_replay: call %ld, %s, has other arguments than recorded\n", calls, NAMES[function]);
            exit(5);
        }
        if (memcmp(recorded.results, own.results, sizeof own.results)) {
            differing++;
            differing_by_function[function]++;
        }
        memcpy(results, recorded.results, sizeof recorded.results);
    }
}

double sin(double x) {
    double r[2];
    through(SIN, x, 0.0, r);
    return r[0];
}

double cos(double x) {
    double r[2];
    through(COS, x, 0.0, r);
    return r[0];
}

void sincos(double x, double *s, double *c) {
    double r[2];
    through(SINCOS, x, 0.0, r);
    *s = r[0];
    *c = r[1];
}

double pow(double x, double y) {
    double r[2];
    through(POW, x, y, r);
    return r[0];
}

double atan(double x) {
    double r[2];
    through(ATAN, x, 0.0, r);
    return r[0];
}

double atan2(double y, double x) {
    double r[2];
    through(ATAN2, y, x, r);
    return r[0];
}
