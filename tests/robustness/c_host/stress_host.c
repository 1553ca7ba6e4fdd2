/*
 * A small FMI 2.0 Co-Simulation host in C for the resource and thread tests: it loads an
 * FMU's shared library with dlopen, as a simulator does, and runs one of these modes.
 *
 *   stress_host LIB GUID VRS cycles N STEPS H
 *       N cycles of instantiate / initialize / STEPS steps / FMU state saved, serialized,
 *       deserialized, restored and freed / illegal call / reset / free, plus a refused
 *       instantiation each cycle; prints the resident set size after a
 *       warm-up and at the end ("rss_kib WARM END").
 *   stress_host LIB GUID VRS threads T STEPS H INPUT_VR
 *       T instances, one per thread, stepping at the same time, instance k with the
 *       input INPUT_VR (or none: -) moved by 0.01 k; each thread's trajectory (every value
 *       after every step) is hashed bit for bit and compared with the same instance run
 *       alone on the main thread ("mismatches M").
 *   stress_host LIB GUID VRS handoff STEPS H
 *       one instance instantiated and initialized on one thread, stepped on a second and
 *       read and freed on a third; compared with a run on one thread ("mismatches M").
 *   stress_host LIB GUID VRS noalloc STEPS H
 *       counts calls of malloc, calloc and realloc while STEPS fmi2DoStep run (built with
 *       -DCOUNT_ALLOCATIONS -rdynamic, so that the library's calls reach these wrappers;
 *       "allocations_in_do_step K").
 *   stress_host LIB GUID VRS longrun STEPS H T_VR U_VR E_VR INPUT_VR TOLERANCE
 *       one instance at relative tolerance TOLERANCE (0: the default experiment's) stepped
 *       STEPS times by H with the time accumulated by the host
 *       (t += h), the input INPUT_VR (or -) held at 0; every 100 steps the kinetic, potential
 *       and total energy (value references T_VR, U_VR, E_VR) are read. Prints the host's
 *       time and fmi2LastSuccessfulTime as exact hex floats ("times HOST FMU") and
 *       "energy E0 MAX_DRIFT MAX_T MAX_ABS_U".
 *   stress_host LIB GUID VRS traps H INPUT_VR
 *       with floating-point traps enabled by the host (feenableexcept: overflow, invalid,
 *       division by zero), an input of 1e308 and one fmi2DoStep (it overflows: fmi2Discard,
 *       not SIGFPE); prints "do_step_status S" and whether the host's traps are still
 *       enabled afterwards ("traps_after_call same|changed").
 *   stress_host LIB GUID VRS unfreed N STEPS H
 *       N cycles of instantiate / initialize / steps / three FMU states taken (one
 *       deserialized) and never freed / free instance; prints "rss_kib WARM END".
 *   stress_host LIB GUID VRS trajectory STEPS H [VR VALUE]
 *       one instance, with the Real VR set to VALUE after initialization when given, steps
 *       STEPS times and prints every value after every step as the hex bits of the double
 *       ("STEP BITS..."): equal output means bitwise equal trajectories. A step that does
 *       not return fmi2OK ends the run with "step I status S". Used to compare runs inside
 *       an older Linux distribution (chroot) with runs on the build machine.
 *
 * VRS is a comma-separated list of the Real value references to read after each step (an
 * FMI 3.0 array of N elements as VRxN).
 * With --fmi3 first, every mode but longrun runs through the library's FMI 3.0 functions
 * (Co-Simulation, fmi3DoStep's out-arguments ignored) instead of FMI 2.0's; GUID is then the
 * instantiationToken.
 * The FMI types come from the standard's headers (fmpy ships them; -I that folder).
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <fenv.h>
#include <math.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "fmi2FunctionTypes.h"
#include "fmi3FunctionTypes.h"

#ifdef COUNT_ALLOCATIONS
extern void *__libc_malloc(size_t);
extern void *__libc_calloc(size_t, size_t);
extern void *__libc_realloc(void *, size_t);
static atomic_int counting;
static atomic_long allocations;
void *malloc(size_t n) {
    if (atomic_load(&counting)) atomic_fetch_add(&allocations, 1);
    return __libc_malloc(n);
}
void *calloc(size_t n, size_t size) {
    if (atomic_load(&counting)) atomic_fetch_add(&allocations, 1);
    return __libc_calloc(n, size);
}
void *realloc(void *p, size_t n) {
    if (atomic_load(&counting)) atomic_fetch_add(&allocations, 1);
    return __libc_realloc(p, n);
}
#endif

#define MAX_VRS 256
#define MAX_VALUES 1024
#define MAX_THREADS 64

static struct {
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *free_instance;
    fmi2SetupExperimentTYPE *setup_experiment;
    fmi2EnterInitializationModeTYPE *enter_initialization_mode;
    fmi2ExitInitializationModeTYPE *exit_initialization_mode;
    fmi2TerminateTYPE *terminate;
    fmi2ResetTYPE *reset;
    fmi2GetRealTYPE *get_real;
    fmi2SetRealTYPE *set_real;
    fmi2DoStepTYPE *do_step;
    fmi2GetFMUstateTYPE *get_fmu_state;
    fmi2SetFMUstateTYPE *set_fmu_state;
    fmi2FreeFMUstateTYPE *free_fmu_state;
    fmi2SerializedFMUstateSizeTYPE *serialized_fmu_state_size;
    fmi2SerializeFMUstateTYPE *serialize_fmu_state;
    fmi2DeSerializeFMUstateTYPE *deserialize_fmu_state;
    fmi2GetRealStatusTYPE *get_real_status;
} fmi;

static const char *guid;
static fmi2ValueReference vrs[MAX_VRS];
static size_t nvrs;
static size_t nvalues; /* the values of VRS: an FMI 3.0 array VRxN counts N */
static atomic_long error_lines;
static atomic_long unexpected_lines;

/* Errors are expected only where the host provokes them (the environment is not NULL);
 * fmi2Error and fmi3Error are both 3. */
static void count_line(const void *env, int status, const char *message) {
    if (status < fmi2Error) return;
    if (env) {
        atomic_fetch_add(&error_lines, 1);
    } else {
        atomic_fetch_add(&unexpected_lines, 1);
        fprintf(stderr, "unexpected error line: %s\n", message);
    }
}

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    (void)name;
    (void)category;
    count_line(env, status, message);
}

static void log_message3(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category, fmi3String message) {
    (void)category;
    count_line(env, status, message);
}

static int expect_errors = 1;
static const fmi2CallbackFunctions callbacks = {logger, NULL, NULL, NULL, NULL};
static const fmi2CallbackFunctions provoking = {logger, NULL, NULL, NULL, &expect_errors};

static void die(const char *what) {
    fprintf(stderr, "stress_host: %s\n", what);
    exit(2);
}

/* --fmi3: every mode but longrun through the library's FMI 3.0 functions (Co-Simulation)
 * instead of FMI 2.0's; the host_ functions below are the one place that knows which. */
static int use_fmi3;
static struct {
    fmi3InstantiateCoSimulationTYPE *instantiate;
    fmi3FreeInstanceTYPE *free_instance;
    fmi3EnterInitializationModeTYPE *enter_initialization_mode;
    fmi3ExitInitializationModeTYPE *exit_initialization_mode;
    fmi3TerminateTYPE *terminate;
    fmi3ResetTYPE *reset;
    fmi3GetFloat64TYPE *get_float64;
    fmi3SetFloat64TYPE *set_float64;
    fmi3DoStepTYPE *do_step;
    fmi3GetFMUStateTYPE *get_fmu_state;
    fmi3SetFMUStateTYPE *set_fmu_state;
    fmi3FreeFMUStateTYPE *free_fmu_state;
    fmi3SerializedFMUStateSizeTYPE *serialized_fmu_state_size;
    fmi3SerializeFMUStateTYPE *serialize_fmu_state;
    fmi3DeserializeFMUStateTYPE *deserialize_fmu_state;
} fmi3;

typedef void *instance; /* an fmi2Component or an fmi3Instance */
typedef void *fmu_state;

/* A Co-Simulation instance; the error lines it logs count as provoked when `provoked`. */
static instance host_instantiate(const char *name, const char *token, const char *resources, int provoked) {
    if (use_fmi3)
        return fmi3.instantiate(name, token, NULL, fmi3False, fmi3False, fmi3False, fmi3False, NULL, 0,
                                provoked ? &expect_errors : NULL, log_message3, NULL);
    return fmi.instantiate(name, fmi2CoSimulation, token, resources, provoked ? &provoking : &callbacks, fmi2False,
                           fmi2False);
}

/* The experiment from 0 (a relative tolerance when > 0, no stop time), into initialization. */
static int host_enter_initialization(instance c, double tolerance) {
    if (use_fmi3) return fmi3.enter_initialization_mode(c, tolerance > 0.0, tolerance, 0.0, fmi3False, 0.0);
    int status = fmi.setup_experiment(c, tolerance > 0.0, tolerance, 0.0, fmi2False, 0.0);
    return status != fmi2OK ? status : (int)fmi.enter_initialization_mode(c);
}

static int host_exit_initialization(instance c) {
    return use_fmi3 ? fmi3.exit_initialization_mode(c) : fmi.exit_initialization_mode(c);
}

/* `n` value references with `n_values` values (FMI 3.0 counts an array's elements). */
static int host_get(instance c, const fmi2ValueReference *vr, size_t n, double *values, size_t n_values) {
    return use_fmi3 ? fmi3.get_float64(c, vr, n, values, n_values) : fmi.get_real(c, vr, n, values);
}

static int host_set(instance c, const fmi2ValueReference *vr, size_t n, const double *values) {
    return use_fmi3 ? fmi3.set_float64(c, vr, n, values, n) : fmi.set_real(c, vr, n, values);
}

static int host_do_step(instance c, double t, double h) {
    if (!use_fmi3) return fmi.do_step(c, t, h, fmi2True);
    fmi3Boolean event, terminate, early;
    fmi3Float64 last;
    return fmi3.do_step(c, t, h, fmi3True, &event, &terminate, &early, &last);
}

static int host_get_fmu_state(instance c, fmu_state *s) {
    return use_fmi3 ? fmi3.get_fmu_state(c, s) : fmi.get_fmu_state(c, s);
}

static int host_set_fmu_state(instance c, fmu_state s) {
    return use_fmi3 ? fmi3.set_fmu_state(c, s) : fmi.set_fmu_state(c, s);
}

static int host_free_fmu_state(instance c, fmu_state *s) {
    return use_fmi3 ? fmi3.free_fmu_state(c, s) : fmi.free_fmu_state(c, s);
}

static int host_serialized_size(instance c, fmu_state s, size_t *size) {
    return use_fmi3 ? fmi3.serialized_fmu_state_size(c, s, size) : fmi.serialized_fmu_state_size(c, s, size);
}

static int host_serialize(instance c, fmu_state s, unsigned char *bytes, size_t size) {
    return use_fmi3 ? fmi3.serialize_fmu_state(c, s, bytes, size)
                    : fmi.serialize_fmu_state(c, s, (fmi2Byte *)bytes, size);
}

static int host_deserialize(instance c, const unsigned char *bytes, size_t size, fmu_state *s) {
    return use_fmi3 ? fmi3.deserialize_fmu_state(c, bytes, size, s)
                    : fmi.deserialize_fmu_state(c, (const fmi2Byte *)bytes, size, s);
}

static int host_terminate(instance c) { return use_fmi3 ? fmi3.terminate(c) : fmi.terminate(c); }
static int host_reset(instance c) { return use_fmi3 ? fmi3.reset(c) : fmi.reset(c); }

static void host_free(instance c) {
    if (use_fmi3)
        fmi3.free_instance(c);
    else
        fmi.free_instance(c);
}

static void *symbol(void *library, const char *name) {
    void *f = dlsym(library, name);
    if (!f) die(name);
    return f;
}

static void check(int status, const char *what) {
    if (status != fmi2OK) {
        fprintf(stderr, "stress_host: %s returned %d\n", what, status);
        exit(3);
    }
}

static long rss_kib(void) {
    long pages_total = 0, pages_resident = 0;
    FILE *f = fopen("/proc/self/statm", "r");
    if (!f || fscanf(f, "%ld %ld", &pages_total, &pages_resident) != 2) die("/proc/self/statm");
    fclose(f);
    return pages_resident * (sysconf(_SC_PAGESIZE) / 1024);
}

/* FNV-1a over the bytes of the values: equal hashes mean bitwise equal trajectories. */
static uint64_t hash_values(uint64_t hash, const fmi2Real *values, size_t n) {
    const unsigned char *bytes = (const unsigned char *)values;
    for (size_t i = 0; i < n * sizeof(fmi2Real); i++) hash = (hash ^ bytes[i]) * 1099511628211ull;
    return hash;
}

struct run {
    int index;
    int steps;
    double h;
    long input_vr; /* -1: none */
    instance c;
    double time;
    uint64_t hash;
};

static void run_instantiate(struct run *r) {
    char name[32];
    snprintf(name, sizeof name, "stress%d", r->index);
    r->c = host_instantiate(name, guid, "file:///tmp/stress/resources", 0);
    if (!r->c) die("instantiate returned NULL");
    check(host_enter_initialization(r->c, 0.0), "enter initialization");
    if (r->input_vr >= 0) {
        fmi2ValueReference vr = (fmi2ValueReference)r->input_vr;
        fmi2Real value;
        check(host_get(r->c, &vr, 1, &value, 1), "get the input");
        value += 0.01 * r->index;
        check(host_set(r->c, &vr, 1, &value), "set the input");
    }
    check(host_exit_initialization(r->c), "exit initialization");
    r->time = 0.0;
    r->hash = 14695981039346656037ull;
}

static void run_steps(struct run *r) {
    fmi2Real values[MAX_VALUES];
    for (int i = 0; i < r->steps; i++) {
        check(host_do_step(r->c, r->time, r->h), "do step");
        r->time += r->h;
        check(host_get(r->c, vrs, nvrs, values, nvalues), "get the values");
        r->hash = hash_values(r->hash, values, nvalues);
    }
}

static void run_free(struct run *r) {
    check(host_terminate(r->c), "terminate");
    host_free(r->c);
    r->c = NULL;
}

static void *thread_whole_run(void *arg);
static pthread_barrier_t start_together;

static void *thread_whole_run(void *arg) {
    struct run *r = arg;
    run_instantiate(r);
    pthread_barrier_wait(&start_together);
    run_steps(r);
    run_free(r);
    return NULL;
}

static void *thread_instantiate(void *arg) { run_instantiate(arg); return NULL; }
static void *thread_steps(void *arg) { run_steps(arg); return NULL; }
static void *thread_free(void *arg) { run_free(arg); return NULL; }

static void on_new_thread(void *(*body)(void *), struct run *r) {
    pthread_t thread;
    if (pthread_create(&thread, NULL, body, r) != 0) die("pthread_create");
    pthread_join(thread, NULL);
}

static uint64_t alone(int index, int steps, double h, long input_vr) {
    struct run r = {index, steps, h, input_vr, NULL, 0.0, 0};
    run_instantiate(&r);
    run_steps(&r);
    run_free(&r);
    return r.hash;
}

/* Save, serialize, deserialize, restore and free FMU states: every path that allocates one. */
static void fmu_state_round_trip(instance c) {
    fmu_state saved = NULL, copy = NULL;
    size_t size = 0;
    check(host_get_fmu_state(c, &saved), "get FMU state");
    check(host_serialized_size(c, saved, &size), "serialized FMU state size");
    unsigned char *bytes = malloc(size);
    if (!bytes) die("malloc");
    check(host_serialize(c, saved, bytes, size), "serialize FMU state");
    check(host_deserialize(c, bytes, size, &copy), "deserialize FMU state");
    check(host_set_fmu_state(c, copy), "set FMU state");
    free(bytes);
    check(host_free_fmu_state(c, &saved), "free FMU state");
    check(host_free_fmu_state(c, &copy), "free FMU state");
}

static int cycles(long n, int steps, double h) {
    long warm = n / 10 > 100 ? n / 10 : (n > 1 ? n / 2 : 1);
    long rss_warm = 0;
    for (long i = 0; i < n; i++) {
        struct run r = {0, steps, h, -1, NULL, 0.0, 0};
        run_instantiate(&r);
        run_steps(&r);
        fmu_state_round_trip(r.c);
        /* An illegal call (fmi2Error, one log line), then reset from the error state. */
        instance c = r.c;
        instance refused = host_instantiate("refused", "{not-this-guid}", NULL, 1);
        if (refused) die("a wrong GUID was accepted");
        host_free(c);
        c = host_instantiate("again", guid, NULL, 1);
        if (host_exit_initialization(c) != fmi2Error) die("an illegal call was accepted");
        check(host_reset(c), "reset");
        host_free(c);
        if (i + 1 == warm) rss_warm = rss_kib();
    }
    printf("rss_kib %ld %ld\n", rss_warm, rss_kib());
    printf("error_lines %ld\n", atomic_load(&error_lines));
    return 0;
}

static int threads(int t, int steps, double h, long input_vr) {
    struct run runs[MAX_THREADS];
    pthread_t handles[MAX_THREADS];
    uint64_t expected[MAX_THREADS];
    if (t > MAX_THREADS) die("too many threads");
    for (int k = 0; k < t; k++) expected[k] = alone(k, steps, h, input_vr);
    pthread_barrier_init(&start_together, NULL, (unsigned)t);
    for (int k = 0; k < t; k++) {
        runs[k] = (struct run){k, steps, h, input_vr, NULL, 0.0, 0};
        if (pthread_create(&handles[k], NULL, thread_whole_run, &runs[k]) != 0) die("pthread_create");
    }
    int mismatches = 0, distinct = 0;
    for (int k = 0; k < t; k++) {
        pthread_join(handles[k], NULL);
        mismatches += runs[k].hash != expected[k];
        distinct += k == 0 || expected[k] != expected[0];
        printf("thread %d hash %016llx alone %016llx\n", k, (unsigned long long)runs[k].hash,
               (unsigned long long)expected[k]);
    }
    pthread_barrier_destroy(&start_together);
    printf("mismatches %d\ndistinct_trajectories %d\n", mismatches, distinct);
    return 0;
}

static int handoff(int steps, double h) {
    uint64_t expected = alone(0, steps, h, -1);
    struct run r = {0, steps, h, -1, NULL, 0.0, 0};
    on_new_thread(thread_instantiate, &r);
    on_new_thread(thread_steps, &r);
    on_new_thread(thread_free, &r);
    printf("mismatches %d\n", r.hash != expected);
    return 0;
}

static int noalloc(int steps, double h) {
#ifdef COUNT_ALLOCATIONS
    struct run r = {0, 1, h, -1, NULL, 0.0, 0};
    /* Instantiation allocates: counting it proves that the library's calls reach the wrappers. */
    atomic_store(&counting, 1);
    run_instantiate(&r);
    atomic_store(&counting, 0);
    printf("allocations_in_instantiate %ld\n", atomic_exchange(&allocations, 0));
    run_steps(&r); /* the first step may touch lazily initialised state of the C library */
    atomic_store(&counting, 1);
    for (int i = 0; i < steps; i++) {
        check(host_do_step(r.c, r.time, h), "do step");
        r.time += h;
    }
    atomic_store(&counting, 0);
    run_free(&r);
    printf("allocations_in_do_step %ld\n", atomic_load(&allocations));
    return 0;
#else
    (void)steps;
    (void)h;
    die("built without -DCOUNT_ALLOCATIONS");
    return 1;
#endif
}

/* The tolerance given to fmi2SetupExperiment by initialized_with_input; none when 0. */
static double experiment_tolerance = 0.0;

/* An initialized instance with its input (if any) at `input`. */
static instance initialized_with_input(long input_vr, double input) {
    instance c = host_instantiate("long", guid, NULL, 0);
    if (!c) die("instantiate returned NULL");
    check(host_enter_initialization(c, experiment_tolerance), "enter initialization");
    check(host_exit_initialization(c), "exit initialization");
    if (input_vr >= 0) {
        fmi2ValueReference vr = (fmi2ValueReference)input_vr;
        check(host_set(c, &vr, 1, &input), "set the input");
    }
    return c;
}

static int longrun(long steps, double h, fmi2ValueReference energy_vrs[3], long input_vr) {
    fmi2Component c = initialized_with_input(input_vr, 0.0);
    fmi2Real e[3];
    check(fmi.get_real(c, energy_vrs, 3, e), "fmi2GetReal");
    double e0 = e[2], drift = 0.0, max_t = e[0], max_u = fabs(e[1]);
    double t = 0.0;
    for (long i = 1; i <= steps; i++) {
        check(fmi.do_step(c, t, h, fmi2True), "fmi2DoStep");
        t += h;
        if (i % 100 == 0 || i == steps) {
            check(fmi.get_real(c, energy_vrs, 3, e), "fmi2GetReal");
            if (fabs(e[2] - e0) > drift) drift = fabs(e[2] - e0);
            if (e[0] > max_t) max_t = e[0];
            if (fabs(e[1]) > max_u) max_u = fabs(e[1]);
        }
    }
    fmi2Real last = NAN;
    check(fmi.get_real_status(c, fmi2LastSuccessfulTime, &last), "fmi2GetRealStatus");
    printf("times %a %a\n", t, last);
    printf("energy %.17g %.17g %.17g %.17g\n", e0, drift, max_t, max_u);
    check(fmi.terminate(c), "fmi2Terminate");
    fmi.free_instance(c);
    return 0;
}

static int traps(double h, long input_vr) {
    const int enabled = FE_OVERFLOW | FE_INVALID | FE_DIVBYZERO;
    instance c = initialized_with_input(-1, 0.0);
    fmi2ValueReference vr = (fmi2ValueReference)input_vr;
    fmi2Real huge = 1e308;
    if (input_vr >= 0) check(host_set(c, &vr, 1, &huge), "set the input");
    if (feenableexcept(enabled) == -1) die("feenableexcept");
    int status = host_do_step(c, 0.0, h);
    int after = fegetexcept();
    fedisableexcept(enabled);
    printf("do_step_status %d\ntraps_after_call %s\n", status, after == enabled ? "same" : "changed");
    host_free(c);
    return 0;
}

static int unfreed(long n, int steps, double h) {
    long warm = n / 10 > 100 ? n / 10 : (n > 1 ? n / 2 : 1);
    long rss_warm = 0;
    for (long i = 0; i < n; i++) {
        struct run r = {0, steps, h, -1, NULL, 0.0, 0};
        run_instantiate(&r);
        run_steps(&r);
        fmu_state first = NULL, second = NULL, copy = NULL;
        size_t size = 0;
        check(host_get_fmu_state(r.c, &first), "get FMU state");
        check(host_get_fmu_state(r.c, &second), "get FMU state");
        check(host_serialized_size(r.c, second, &size), "serialized FMU state size");
        unsigned char *bytes = malloc(size + 64);
        if (!bytes) die("malloc");
        /* A larger buffer than the state is fine. */
        check(host_serialize(r.c, second, bytes, size + 64), "serialize FMU state");
        check(host_deserialize(r.c, bytes, size, &copy), "deserialize FMU state");
        free(bytes);
        run_free(&r); /* the three FMU states go with the instance */
        if (i + 1 == warm) rss_warm = rss_kib();
    }
    printf("rss_kib %ld %ld\n", rss_warm, rss_kib());
    return 0;
}

static int trajectory(int steps, double h, long set_vr, double set_value) {
    struct run r = {0, steps, h, -1, NULL, 0.0, 0};
    fmi2Real values[MAX_VALUES];
    run_instantiate(&r);
    if (set_vr >= 0) {
        fmi2ValueReference vr = (fmi2ValueReference)set_vr;
        check(host_set(r.c, &vr, 1, &set_value), "set a value");
    }
    for (int i = 0; i < steps; i++) {
        int status = host_do_step(r.c, r.time, h);
        if (status != fmi2OK) {
            printf("step %d status %d\n", i, status);
            host_free(r.c);
            return 0;
        }
        r.time += h;
        check(host_get(r.c, vrs, nvrs, values, nvalues), "get the values");
        printf("%d", i);
        for (size_t k = 0; k < nvalues; k++) {
            uint64_t bits;
            memcpy(&bits, &values[k], sizeof bits);
            printf(" %016llx", (unsigned long long)bits);
        }
        printf("\n");
    }
    run_free(&r);
    return 0;
}

int main(int argc, char **argv) {
    if (argc > 1 && !strcmp(argv[1], "--fmi3")) {
        use_fmi3 = 1;
        argv++;
        argc--;
    }
    if (argc < 5) die("usage: stress_host [--fmi3] LIB GUID VRS MODE ...");
    void *library = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!library) die(dlerror());
    guid = argv[2];
    for (char *item = strtok(argv[3], ","); item && nvrs < MAX_VRS; item = strtok(NULL, ",")) {
        char *end = NULL;
        vrs[nvrs++] = (fmi2ValueReference)strtoul(item, &end, 10);
        nvalues += *end == 'x' ? strtoul(end + 1, NULL, 10) : 1;
    }
    if (nvalues > MAX_VALUES) die("too many values");
    fmi.instantiate = symbol(library, "fmi2Instantiate");
    fmi.free_instance = symbol(library, "fmi2FreeInstance");
    fmi.setup_experiment = symbol(library, "fmi2SetupExperiment");
    fmi.enter_initialization_mode = symbol(library, "fmi2EnterInitializationMode");
    fmi.exit_initialization_mode = symbol(library, "fmi2ExitInitializationMode");
    fmi.terminate = symbol(library, "fmi2Terminate");
    fmi.reset = symbol(library, "fmi2Reset");
    fmi.get_real = symbol(library, "fmi2GetReal");
    fmi.set_real = symbol(library, "fmi2SetReal");
    fmi.do_step = symbol(library, "fmi2DoStep");
    fmi.get_fmu_state = symbol(library, "fmi2GetFMUstate");
    fmi.set_fmu_state = symbol(library, "fmi2SetFMUstate");
    fmi.free_fmu_state = symbol(library, "fmi2FreeFMUstate");
    fmi.serialized_fmu_state_size = symbol(library, "fmi2SerializedFMUstateSize");
    fmi.serialize_fmu_state = symbol(library, "fmi2SerializeFMUstate");
    fmi.deserialize_fmu_state = symbol(library, "fmi2DeSerializeFMUstate");
    fmi.get_real_status = symbol(library, "fmi2GetRealStatus");
    if (use_fmi3) {
        fmi3.instantiate = symbol(library, "fmi3InstantiateCoSimulation");
        fmi3.free_instance = symbol(library, "fmi3FreeInstance");
        fmi3.enter_initialization_mode = symbol(library, "fmi3EnterInitializationMode");
        fmi3.exit_initialization_mode = symbol(library, "fmi3ExitInitializationMode");
        fmi3.terminate = symbol(library, "fmi3Terminate");
        fmi3.reset = symbol(library, "fmi3Reset");
        fmi3.get_float64 = symbol(library, "fmi3GetFloat64");
        fmi3.set_float64 = symbol(library, "fmi3SetFloat64");
        fmi3.do_step = symbol(library, "fmi3DoStep");
        fmi3.get_fmu_state = symbol(library, "fmi3GetFMUState");
        fmi3.set_fmu_state = symbol(library, "fmi3SetFMUState");
        fmi3.free_fmu_state = symbol(library, "fmi3FreeFMUState");
        fmi3.serialized_fmu_state_size = symbol(library, "fmi3SerializedFMUStateSize");
        fmi3.serialize_fmu_state = symbol(library, "fmi3SerializeFMUState");
        fmi3.deserialize_fmu_state = symbol(library, "fmi3DeserializeFMUState");
    }
    const char *mode = argv[4];
    int status = 2; /* die() exits; clang cannot tell */
    if (!strcmp(mode, "cycles") && argc == 8)
        status = cycles(atol(argv[5]), atoi(argv[6]), atof(argv[7]));
    else if (!strcmp(mode, "threads") && argc == 9)
        status = threads(atoi(argv[5]), atoi(argv[6]), atof(argv[7]), !strcmp(argv[8], "-") ? -1 : atol(argv[8]));
    else if (!strcmp(mode, "handoff") && argc == 7)
        status = handoff(atoi(argv[5]), atof(argv[6]));
    else if (!strcmp(mode, "longrun") && argc == 12 && !use_fmi3) {
        experiment_tolerance = atof(argv[11]);
        fmi2ValueReference energy[3] = {(fmi2ValueReference)atol(argv[7]), (fmi2ValueReference)atol(argv[8]),
                                        (fmi2ValueReference)atol(argv[9])};
        status = longrun(atol(argv[5]), atof(argv[6]), energy, !strcmp(argv[10], "-") ? -1 : atol(argv[10]));
    } else if (!strcmp(mode, "traps") && argc == 7)
        status = traps(atof(argv[5]), !strcmp(argv[6], "-") ? -1 : atol(argv[6]));
    else if (!strcmp(mode, "unfreed") && argc == 8)
        status = unfreed(atol(argv[5]), atoi(argv[6]), atof(argv[7]));
    else if (!strcmp(mode, "noalloc") && argc == 7)
        status = noalloc(atoi(argv[5]), atof(argv[6]));
    else if (!strcmp(mode, "trajectory") && (argc == 7 || argc == 9))
        status = trajectory(atoi(argv[5]), atof(argv[6]), argc == 9 ? atol(argv[7]) : -1,
                            argc == 9 ? atof(argv[8]) : 0.0);
    else
        die("unknown mode or wrong number of arguments");
    printf("unexpected_error_lines %ld\n", atomic_load(&unexpected_lines));
    dlclose(library);
    return status;
}
