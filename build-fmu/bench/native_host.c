/*
 * What an FMU costs a native host, call by call: `cargo xtask bench` (build-fmu/src/bench_native.rs)
 * compiles this file and runs it on each model's shared library and on the C fixture
 * build-fmu/bench/euler_fmu.c.
 *
 *   native_host LIB GUID OUTPUTS INPUTS [FLOOR_LIB FLOOR_GUID FLOOR_OUTPUTS FLOOR_INPUTS]
 *
 * OUTPUTS and INPUTS are comma-separated value references ("-" for none): the Real outputs
 * fmi2GetReal reads and the inputs fmi2SetReal writes. It loads LIB (and FLOOR_LIB, the C
 * fixture that a lifecycle call is compared with, with its own value references) with
 * dlopen, as a simulator does, and prints one line "NATIVE key=value ..." with, in this order:
 *
 *   first_rss_kib, first_anonymous_kib  resident set size (and its anonymous part, the heap)
 *                   just after the first fmi2Instantiate minus just before (/proc/self/smaps_rollup;
 *                   file pages are the library's code, which the kernel maps in blocks around
 *                   each page first executed)
 *   instantiate_ns  fmi2Instantiate + fmi2FreeInstance (Co-Simulation), CPU time, median of 7 batches
 *   instantiate_wall_ns  the same in wall time (on a shared machine it counts other processes too)
 *   instance_bytes, instance_anonymous_bytes  resident memory per further live instance (1000
 *                   instances instantiated, initialized and stepped once, RSS difference / 1000)
 *   do_step_ns      one fmi2DoStep(1 ms) from the start values, 10 000 steps in 5 batches, median
 *   evaluations_per_step  right-hand-side evaluations per fmi2DoStep (the count the FMU logs at
 *                   fmi2Terminate under logEvents, "N right-hand-side evaluations")
 *   do_step_set_ns, evaluations_per_step_set  the same with fmi2SetReal of every input before
 *                   each step (values alternating between the start and 1e-3 more)
 *   state_ns        fmi2GetFMUstate + fmi2SetFMUstate on one reused FMU state
 *   get_real_ns     fmi2GetReal of all OUTPUTS, per value (none without outputs)
 *   set_real_ns     fmi2SetReal of all INPUTS, per value, alternating values (none without inputs)
 *   floor_state_ns, floor_get_real_ns, floor_set_real_ns  the same of FLOOR_LIB (with its
 *                   value references), when given
 *
 * The last three (six) are lists, one value a round of ROUNDS, comma-separated: in each
 * round one batch of each call on LIB's instance and then one on FLOOR_LIB's (FLOOR_LIB's
 * first in every other round), so that a ratio of the two can be taken within a round (the
 * machine's speed changes between processes and drifts within one).
 *
 * All times are the thread's CPU time (CLOCK_THREAD_CPUTIME_ID) unless named wall. The FMI
 * types come from the standard's headers (fmpy ships them; -I that folder). A benchmark: it
 * checks the statuses and asserts nothing about times.
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fmi2FunctionTypes.h"

#define BATCHES 7
#define MAX_VRS 64
#define LIVE_INSTANCES 1000

static long logged_evaluations = -1;

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    (void)env;
    (void)name;
    (void)category;
    char text[2048];
    va_list args;
    va_start(args, message);
    vsnprintf(text, sizeof text, message, args);
    va_end(args);
    if (status >= fmi2Error) fprintf(stderr, "native_host: %s\n", text);
    const char *found = strstr(text, " right-hand-side evaluations");
    if (found) {
        const char *start = found;
        while (start > text && start[-1] >= '0' && start[-1] <= '9') start--;
        if (start < found) logged_evaluations = atol(start);
    }
}

static const fmi2CallbackFunctions callbacks = {logger, NULL, NULL, NULL, NULL};

static void die(const char *what) {
    fprintf(stderr, "native_host: %s\n", what);
    exit(2);
}

static void ok(fmi2Status status, const char *what) {
    if (status != fmi2OK) {
        fprintf(stderr, "native_host: %s returned %d\n", what, (int)status);
        exit(2);
    }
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

static double median(double *values, int n) {
    qsort(values, (size_t)n, sizeof values[0], by_value);
    return values[n / 2];
}

static size_t parse_vrs(const char *text, fmi2ValueReference *vrs) {
    size_t n = 0;
    if (strcmp(text, "-") == 0) return 0;
    for (const char *p = text; *p && n < MAX_VRS;) {
        char *end;
        vrs[n++] = (fmi2ValueReference)strtoul(p, &end, 10);
        if (end == p) die("value references: expected numbers separated by commas");
        p = *end == ',' ? end + 1 : end;
    }
    return n;
}

/* One loaded library: its entry points, GUID and the value references a host reads and writes. */
struct fmu {
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *free_instance;
    fmi2SetupExperimentTYPE *setup_experiment;
    fmi2EnterInitializationModeTYPE *enter_initialization_mode;
    fmi2ExitInitializationModeTYPE *exit_initialization_mode;
    fmi2SetDebugLoggingTYPE *set_debug_logging;
    fmi2TerminateTYPE *terminate;
    fmi2DoStepTYPE *do_step;
    fmi2GetRealTYPE *get_real;
    fmi2SetRealTYPE *set_real;
    fmi2GetFMUstateTYPE *get_fmu_state;
    fmi2SetFMUstateTYPE *set_fmu_state;
    fmi2FreeFMUstateTYPE *free_fmu_state;
    const char *guid;
    fmi2ValueReference output_vrs[MAX_VRS], input_vrs[MAX_VRS];
    size_t outputs, inputs;
};

static void *symbol(void *library, const char *name) {
    void *f = dlsym(library, name);
    if (!f) die(name);
    return f;
}

/* Loads LIB GUID OUTPUTS INPUTS (four arguments from `args`). */
static void load(struct fmu *f, char **args) {
    void *library = dlopen(args[0], RTLD_NOW | RTLD_LOCAL);
    if (!library) die(dlerror());
    f->guid = args[1];
    f->outputs = parse_vrs(args[2], f->output_vrs);
    f->inputs = parse_vrs(args[3], f->input_vrs);
    f->instantiate = (fmi2InstantiateTYPE *)symbol(library, "fmi2Instantiate");
    f->free_instance = (fmi2FreeInstanceTYPE *)symbol(library, "fmi2FreeInstance");
    f->setup_experiment = (fmi2SetupExperimentTYPE *)symbol(library, "fmi2SetupExperiment");
    f->enter_initialization_mode =
        (fmi2EnterInitializationModeTYPE *)symbol(library, "fmi2EnterInitializationMode");
    f->exit_initialization_mode = (fmi2ExitInitializationModeTYPE *)symbol(library, "fmi2ExitInitializationMode");
    f->set_debug_logging = (fmi2SetDebugLoggingTYPE *)symbol(library, "fmi2SetDebugLogging");
    f->terminate = (fmi2TerminateTYPE *)symbol(library, "fmi2Terminate");
    f->do_step = (fmi2DoStepTYPE *)symbol(library, "fmi2DoStep");
    f->get_real = (fmi2GetRealTYPE *)symbol(library, "fmi2GetReal");
    f->set_real = (fmi2SetRealTYPE *)symbol(library, "fmi2SetReal");
    f->get_fmu_state = (fmi2GetFMUstateTYPE *)symbol(library, "fmi2GetFMUstate");
    f->set_fmu_state = (fmi2SetFMUstateTYPE *)symbol(library, "fmi2SetFMUstate");
    f->free_fmu_state = (fmi2FreeFMUstateTYPE *)symbol(library, "fmi2FreeFMUstate");
}

static fmi2Component instantiated(const struct fmu *f) {
    fmi2Component c = f->instantiate("bench", fmi2CoSimulation, f->guid, NULL, &callbacks, fmi2False, fmi2False);
    if (!c) die("fmi2Instantiate returned NULL");
    return c;
}

static fmi2Component initialized(const struct fmu *f) {
    fmi2Component c = instantiated(f);
    ok(f->setup_experiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0), "fmi2SetupExperiment");
    ok(f->enter_initialization_mode(c), "fmi2EnterInitializationMode");
    ok(f->exit_initialization_mode(c), "fmi2ExitInitializationMode");
    return c;
}

#define STEPS 10000
#define STEP_BATCHES 5
#define H 1e-3

/* ns per fmi2DoStep over STEPS steps from the start values (with the inputs set before each
 * step when `set_inputs` is non-zero), and the evaluations per step the FMU logs. */
static void stepping(const struct fmu *f, int set_inputs, double *ns, double *evaluations) {
    double start_values[MAX_VRS], changed[MAX_VRS], batch[STEP_BATCHES];
    size_t inputs = set_inputs ? f->inputs : 0;
    fmi2Component c = initialized(f);
    if (inputs) ok(f->get_real(c, f->input_vrs, inputs, start_values), "fmi2GetReal(inputs)");
    for (size_t i = 0; i < inputs; i++) changed[i] = start_values[i] + 1e-3;
    long k = 0;
    for (int b = 0; b < STEP_BATCHES; b++) {
        double start = now_ns(CLOCK_THREAD_CPUTIME_ID);
        for (long i = 0; i < STEPS / STEP_BATCHES; i++, k++) {
            if (inputs) ok(f->set_real(c, f->input_vrs, inputs, (k & 1) ? changed : start_values), "fmi2SetReal");
            ok(f->do_step(c, (double)k * H, H, fmi2True), "fmi2DoStep");
        }
        batch[b] = (now_ns(CLOCK_THREAD_CPUTIME_ID) - start) / (STEPS / STEP_BATCHES);
    }
    *ns = median(batch, STEP_BATCHES);
    fmi2String events = "logEvents";
    logged_evaluations = -1;
    ok(f->set_debug_logging(c, fmi2True, 1, &events), "fmi2SetDebugLogging");
    ok(f->terminate(c), "fmi2Terminate");
    *evaluations = logged_evaluations < 0 ? -1.0 : (double)logged_evaluations / STEPS;
    f->free_instance(c);
}

#define CALLS 20000
#define ROUNDS 9

/* The lifecycle calls on one instance, stepped once, with one reused FMU state: a batch of
 * each per round. */
struct lifecycle {
    const struct fmu *f;
    fmi2Component c;
    fmi2FMUstate state;
    double start_values[MAX_VRS], changed[MAX_VRS];
    double state_ns[ROUNDS], get_ns[ROUNDS], set_ns[ROUNDS];
};

static void lifecycle_begin(struct lifecycle *l, const struct fmu *f) {
    l->f = f;
    l->c = initialized(f);
    ok(f->do_step(l->c, 0.0, H, fmi2True), "fmi2DoStep");
    l->state = NULL;
    ok(f->get_fmu_state(l->c, &l->state), "fmi2GetFMUstate");
    if (f->inputs) ok(f->get_real(l->c, f->input_vrs, f->inputs, l->start_values), "fmi2GetReal(inputs)");
    for (size_t i = 0; i < f->inputs; i++) l->changed[i] = l->start_values[i] + 1e-3;
}

enum call { STATE, GET_REAL, SET_REAL, CALL_KINDS };

/* Round `r` of one call: fmi2GetFMUstate + fmi2SetFMUstate per pair, fmi2GetReal and
 * fmi2SetReal per value (nothing without outputs or inputs). */
static void lifecycle_batch(struct lifecycle *l, enum call call, int r) {
    const struct fmu *f = l->f;
    double values[MAX_VRS];
    double start = now_ns(CLOCK_THREAD_CPUTIME_ID);
    switch (call) {
    case STATE:
        for (long i = 0; i < CALLS; i++) {
            ok(f->get_fmu_state(l->c, &l->state), "fmi2GetFMUstate");
            ok(f->set_fmu_state(l->c, l->state), "fmi2SetFMUstate");
        }
        l->state_ns[r] = (now_ns(CLOCK_THREAD_CPUTIME_ID) - start) / CALLS;
        break;
    case GET_REAL:
        if (!f->outputs) break;
        for (long i = 0; i < CALLS; i++) ok(f->get_real(l->c, f->output_vrs, f->outputs, values), "fmi2GetReal");
        l->get_ns[r] = (now_ns(CLOCK_THREAD_CPUTIME_ID) - start) / CALLS / (double)f->outputs;
        break;
    case SET_REAL:
        if (!f->inputs) break;
        for (long i = 0; i < CALLS; i++)
            ok(f->set_real(l->c, f->input_vrs, f->inputs, (i & 1) ? l->changed : l->start_values), "fmi2SetReal");
        l->set_ns[r] = (now_ns(CLOCK_THREAD_CPUTIME_ID) - start) / CALLS / (double)f->inputs;
        break;
    default:
        break;
    }
}

static void print_rounds(const char *key, const double *values) {
    printf(" %s=", key);
    for (int r = 0; r < ROUNDS; r++) printf(r ? ",%.2f" : "%.2f", values[r]);
}

/* Prints the lifecycle figures (keys prefixed with `prefix`) and frees the instance. */
static void lifecycle_end(struct lifecycle *l, const char *prefix) {
    char key[64];
    snprintf(key, sizeof key, "%sstate_ns", prefix);
    print_rounds(key, l->state_ns);
    if (l->f->outputs) {
        snprintf(key, sizeof key, "%sget_real_ns", prefix);
        print_rounds(key, l->get_ns);
    }
    if (l->f->inputs) {
        snprintf(key, sizeof key, "%sset_real_ns", prefix);
        print_rounds(key, l->set_ns);
    }
    ok(l->f->free_fmu_state(l->c, &l->state), "fmi2FreeFMUstate");
    l->f->free_instance(l->c);
}

int main(int argc, char **argv) {
    if (argc != 5 && argc != 9) die("usage: native_host LIB GUID OUTPUTS INPUTS [FLOOR_LIB FLOOR_GUID FLOOR_OUTPUTS FLOOR_INPUTS]");
    static struct fmu fmu, fixture;
    load(&fmu, argv + 1);
    int with_floor = argc == 9;
    if (with_floor) load(&fixture, argv + 5);

    /* The first instance, before anything else of the library ran. */
    struct memory before = memory();
    fmi2Component first = instantiated(&fmu);
    struct memory after = memory();
    fmu.free_instance(first);

    double cpu[BATCHES], wall[BATCHES];
    for (int b = 0; b < BATCHES; b++) {
        double cpu_start = now_ns(CLOCK_THREAD_CPUTIME_ID), wall_start = now_ns(CLOCK_MONOTONIC);
        for (long i = 0; i < 2000; i++) fmu.free_instance(instantiated(&fmu));
        cpu[b] = (now_ns(CLOCK_THREAD_CPUTIME_ID) - cpu_start) / 2000;
        wall[b] = (now_ns(CLOCK_MONOTONIC) - wall_start) / 2000;
    }

    /* Further live instances: one of them first, so that what every instance shares is in. */
    static fmi2Component live[LIVE_INSTANCES + 1];
    live[0] = initialized(&fmu);
    ok(fmu.do_step(live[0], 0.0, H, fmi2True), "fmi2DoStep");
    struct memory live_before = memory();
    for (int i = 1; i <= LIVE_INSTANCES; i++) {
        live[i] = initialized(&fmu);
        ok(fmu.do_step(live[i], 0.0, H, fmi2True), "fmi2DoStep");
    }
    struct memory live_after = memory();
    for (int i = 0; i <= LIVE_INSTANCES; i++) fmu.free_instance(live[i]);

    double step_ns, step_evaluations, step_set_ns = -1, step_set_evaluations = -1;
    stepping(&fmu, 0, &step_ns, &step_evaluations);
    if (fmu.inputs) stepping(&fmu, 1, &step_set_ns, &step_set_evaluations);

    printf("NATIVE first_rss_kib=%ld first_anonymous_kib=%ld instantiate_ns=%.0f instantiate_wall_ns=%.0f "
           "instance_bytes=%.0f instance_anonymous_bytes=%.0f do_step_ns=%.1f evaluations_per_step=%.3f "
           "do_step_set_ns=%.1f evaluations_per_step_set=%.3f",
           after.rss_kib - before.rss_kib, after.anonymous_kib - before.anonymous_kib, median(cpu, BATCHES),
           median(wall, BATCHES), (double)(live_after.rss_kib - live_before.rss_kib) * 1024.0 / LIVE_INSTANCES,
           (double)(live_after.anonymous_kib - live_before.anonymous_kib) * 1024.0 / LIVE_INSTANCES, step_ns,
           step_evaluations, step_set_ns, step_set_evaluations);

    static struct lifecycle mine, theirs;
    lifecycle_begin(&mine, &fmu);
    if (with_floor) lifecycle_begin(&theirs, &fixture);
    for (int r = 0; r < ROUNDS; r++) {
        for (enum call call = STATE; call < CALL_KINDS; call++) {
            if (with_floor && r % 2 == 1) lifecycle_batch(&theirs, call, r);
            lifecycle_batch(&mine, call, r);
            if (with_floor && r % 2 == 0) lifecycle_batch(&theirs, call, r);
        }
    }
    lifecycle_end(&mine, "");
    if (with_floor) lifecycle_end(&theirs, "floor_");
    printf("\n");
    return 0;
}
