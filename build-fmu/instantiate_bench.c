/*
 * What an instance costs a native host: `cargo xtask bench` (build-fmu/src/bench.rs) compiles
 * this file and runs it on each model's shared library.
 *
 *   instantiate_bench LIB GUID PAIRS
 *       loads LIB with dlopen, as a simulator does; measures the resident set size just
 *       before and just after the first fmi2Instantiate (Co-Simulation), in all and its
 *       anonymous part (heap; the rest is file pages: the library's code, which the kernel
 *       maps in blocks around each page first executed), frees that instance, then times
 *       PAIRS of fmi2Instantiate + fmi2FreeInstance in 7 batches, by the thread's CPU time
 *       (on a shared machine the wall time also counts the time other processes run), and
 *       prints "INSTANTIATE cpu_ns_per_pair_median wall_ns_per_pair_median
 *       first_instance_rss_kib first_instance_anonymous_kib".
 *
 * The FMI types come from the standard's headers (fmpy ships them; -I that folder).
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "fmi2FunctionTypes.h"

#define BATCHES 7

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    (void)env;
    (void)name;
    (void)category;
    if (status >= fmi2Error) fprintf(stderr, "instantiate_bench: %s\n", message);
}

static const fmi2CallbackFunctions callbacks = {logger, NULL, NULL, NULL, NULL};

static void die(const char *what) {
    fprintf(stderr, "instantiate_bench: %s\n", what);
    exit(2);
}

struct memory {
    long rss_kib;
    long anonymous_kib;
};

/* The process's resident set size and its anonymous part (/proc/self/smaps_rollup). */
static struct memory memory(void) {
    struct memory m = {-1, -1};
    char line[256];
    FILE *f = fopen("/proc/self/smaps_rollup", "r");
    if (!f) die("/proc/self/smaps_rollup");
    while (fgets(line, sizeof line, f)) {
        long kib;
        if (sscanf(line, "Rss: %ld kB", &kib) == 1) m.rss_kib = kib;
        if (sscanf(line, "Anonymous: %ld kB", &kib) == 1) m.anonymous_kib = kib;
    }
    fclose(f);
    if (m.rss_kib < 0 || m.anonymous_kib < 0) die("/proc/self/smaps_rollup: no Rss or Anonymous");
    return m;
}

static double now_ns(clockid_t clock) {
    struct timespec t;
    clock_gettime(clock, &t);
    return (double)t.tv_sec * 1e9 + (double)t.tv_nsec;
}

static int by_value(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int main(int argc, char **argv) {
    if (argc != 4) die("usage: instantiate_bench LIB GUID PAIRS");
    const char *guid = argv[2];
    long pairs = atol(argv[3]);
    if (pairs <= 0) die("PAIRS must be > 0");
    void *library = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!library) die(dlerror());
    fmi2InstantiateTYPE *instantiate = (fmi2InstantiateTYPE *)dlsym(library, "fmi2Instantiate");
    fmi2FreeInstanceTYPE *free_instance = (fmi2FreeInstanceTYPE *)dlsym(library, "fmi2FreeInstance");
    if (!instantiate || !free_instance) die("fmi2Instantiate or fmi2FreeInstance missing");

    struct memory before = memory();
    fmi2Component first = instantiate("bench", fmi2CoSimulation, guid, NULL, &callbacks, fmi2False, fmi2False);
    struct memory after = memory();
    if (!first) die("fmi2Instantiate returned NULL");
    free_instance(first);

    double cpu[BATCHES], wall[BATCHES];
    for (int b = 0; b < BATCHES; b++) {
        double cpu_start = now_ns(CLOCK_THREAD_CPUTIME_ID), wall_start = now_ns(CLOCK_MONOTONIC);
        for (long i = 0; i < pairs; i++) {
            fmi2Component c = instantiate("bench", fmi2CoSimulation, guid, NULL, &callbacks, fmi2False, fmi2False);
            if (!c) die("fmi2Instantiate returned NULL");
            free_instance(c);
        }
        cpu[b] = (now_ns(CLOCK_THREAD_CPUTIME_ID) - cpu_start) / (double)pairs;
        wall[b] = (now_ns(CLOCK_MONOTONIC) - wall_start) / (double)pairs;
    }
    qsort(cpu, BATCHES, sizeof cpu[0], by_value);
    qsort(wall, BATCHES, sizeof wall[0], by_value);
    printf("INSTANTIATE %.0f %.0f %ld %ld\n", cpu[BATCHES / 2], wall[BATCHES / 2], after.rss_kib - before.rss_kib,
           after.anonymous_kib - before.anonymous_kib);
    return 0;
}
