/*
 * One-off measurement of what the FMU's own floating-point environment (fmu-core/src/fenv.rs)
 * costs a host that has enabled floating-point traps: thread CPU time of STEPS fmi2DoStep of
 * 1 ms with the host's environment the default one and with feenableexcept(FE_OVERFLOW |
 * FE_INVALID | FE_DIVBYZERO), alternating REPEATS times; prints the best and mean of each.
 * Not run by the tests (timings are not asserted); the README quotes its output.
 *
 *   cc -O2 -I<fmpy>/c-code fenv_cost.c -ldl -lm -o fenv_cost
 *   ./fenv_cost target/release/libdouble_inverted_pendulum.so '<GUID>' 10000 9
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <fenv.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "fmi2FunctionTypes.h"
static void logger(fmi2ComponentEnvironment e, fmi2String n, fmi2Status s, fmi2String c, fmi2String m, ...) {(void)e;(void)n;(void)s;(void)c;(void)m;}
static const fmi2CallbackFunctions cb = {logger, NULL, NULL, NULL, NULL};
static double cpu(void){struct timespec t; clock_gettime(CLOCK_THREAD_CPUTIME_ID,&t); return t.tv_sec+1e-9*t.tv_nsec;}
int main(int argc, char **argv) {
  if (argc != 5) { fprintf(stderr, "usage: fenv_cost LIB GUID STEPS REPEATS\n"); return 2; }
  void *l = dlopen(argv[1], RTLD_NOW); const char *guid = argv[2]; int steps = atoi(argv[3]), reps = atoi(argv[4]);
  fmi2InstantiateTYPE *inst = dlsym(l,"fmi2Instantiate"); fmi2FreeInstanceTYPE *fr = dlsym(l,"fmi2FreeInstance");
  fmi2SetupExperimentTYPE *se = dlsym(l,"fmi2SetupExperiment"); fmi2EnterInitializationModeTYPE *en = dlsym(l,"fmi2EnterInitializationMode");
  fmi2ExitInitializationModeTYPE *ex = dlsym(l,"fmi2ExitInitializationMode"); fmi2DoStepTYPE *ds = dlsym(l,"fmi2DoStep");
  double best[2] = {1e9, 1e9}, sum[2] = {0, 0};
  for (int r = 0; r < reps; r++) for (int mode = 0; mode < 2; mode++) {
    fmi2Component c = inst("x", fmi2CoSimulation, guid, NULL, &cb, 0, 0);
    se(c, 0, 0, 0, 0, 0); en(c); ex(c);
    if (mode) feenableexcept(FE_OVERFLOW | FE_INVALID | FE_DIVBYZERO);
    double t0 = cpu(), t = 0;
    for (int i = 0; i < steps; i++) { if (ds(c, t, 0.001, 1) != fmi2OK) { fprintf(stderr, "fail\n"); return 1; } t += 0.001; }
    double dt = (cpu() - t0) / steps * 1e9;
    if (mode) fedisableexcept(FE_OVERFLOW | FE_INVALID | FE_DIVBYZERO);
    fr(c);
    if (dt < best[mode]) best[mode] = dt;
    sum[mode] += dt;
  }
  printf("cpu ns per step: default best %.0f mean %.0f; traps best %.0f mean %.0f\n", best[0], sum[0]/reps, best[1], sum[1]/reps);
  return 0;
}
