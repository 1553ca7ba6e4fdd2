/*
 * The floor of a host's overhead, for `cargo xtask bench` only (never shipped): a minimal FMI
 * 2.0 Co-Simulation FMU in C whose fmi2DoStep is one forward-Euler step of a 2-state ODE (a
 * damped oscillator driven by the sum of its inputs):
 *
 *     x' = v,   v' = -k x - d v + u1 + ... + uN        (k = 4, d = 0.5, N = INPUTS)
 *
 * Value references: 0 x (output), 1 v (output), 2 .. N + 1 the inputs u1 .. uN. It has as
 * many inputs as the plant with the most (QuadrotorController, 22), so that a host can set
 * on it as many values per call as on the FMU it is compared with. It exports every function of
 * the FMI 2.0 headers (fmpy binds them all), keeps its FMU states as copies of its struct,
 * and logs its right-hand-side evaluations at fmi2Terminate under logEvents in the words
 * this runtime uses ("N right-hand-side evaluations"), so the native host reads both the
 * same way. build-fmu/src/bench_native.rs compiles it and writes its modelDescription.xml.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#define GUID "{6b1c3b0e-0b6f-4d3c-9d8e-bench0euler}"
/* The number of inputs; build-fmu/src/bench_native.rs declares as many (EULER_INPUTS). */
#define INPUTS 24

typedef struct {
    double x, v, u[INPUTS], time;
    long evaluations;
} State;

typedef struct {
    State s;
    int log_events;
    fmi2CallbackLogger logger;
    fmi2ComponentEnvironment environment;
} Instance;

static Instance *instance_of(fmi2Component c) { return (Instance *)c; }

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String categories[]) {
    Instance *inst = instance_of(c);
    if (!inst) return fmi2Error;
    inst->log_events = on;
    for (size_t i = 0; i < n; i++)
        if (categories[i] && strcmp(categories[i], "logEvents") != 0) inst->log_events = 0;
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String resources,
                              const fmi2CallbackFunctions *functions, fmi2Boolean visible, fmi2Boolean logging) {
    (void)name;
    (void)resources;
    (void)visible;
    if (type != fmi2CoSimulation || !guid || strcmp(guid, GUID) != 0 || !functions || !functions->logger)
        return NULL;
    Instance *inst = calloc(1, sizeof *inst);
    if (!inst) return NULL;
    inst->logger = functions->logger;
    inst->environment = functions->componentEnvironment;
    inst->log_events = logging;
    inst->s.x = 1.0;
    return inst;
}

void fmi2FreeInstance(fmi2Component c) { free(c); }

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolerance_defined, fmi2Real tolerance,
                               fmi2Real start, fmi2Boolean stop_defined, fmi2Real stop) {
    (void)tolerance_defined;
    (void)tolerance;
    (void)stop_defined;
    (void)stop;
    instance_of(c)->s.time = start;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) { return c ? fmi2OK : fmi2Error; }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) { return c ? fmi2OK : fmi2Error; }

fmi2Status fmi2Terminate(fmi2Component c) {
    Instance *inst = instance_of(c);
    if (inst->log_events)
        inst->logger(inst->environment, "euler", fmi2OK, "logEvents", "terminated: %ld right-hand-side evaluations",
                     inst->s.evaluations);
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c) {
    Instance *inst = instance_of(c);
    memset(&inst->s, 0, sizeof inst->s);
    inst->s.x = 1.0;
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real value[]) {
    Instance *inst = instance_of(c);
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case 0: value[i] = inst->s.x; break;
        case 1: value[i] = inst->s.v; break;
        default:
            if (vr[i] - 2 >= INPUTS) return fmi2Error;
            value[i] = inst->s.u[vr[i] - 2];
        }
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real value[]) {
    Instance *inst = instance_of(c);
    for (size_t i = 0; i < n; i++) {
        if (vr[i] - 2 >= INPUTS) return fmi2Error;
        inst->s.u[vr[i] - 2] = value[i];
    }
    return fmi2OK;
}

static fmi2Status none(size_t n) { return n == 0 ? fmi2OK : fmi2Error; }

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer value[]) {
    (void)c, (void)vr, (void)value;
    return none(n);
}
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean value[]) {
    (void)c, (void)vr, (void)value;
    return none(n);
}
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String value[]) {
    (void)c, (void)vr, (void)value;
    return none(n);
}
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer value[]) {
    (void)c, (void)vr, (void)value;
    return none(n);
}
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean value[]) {
    (void)c, (void)vr, (void)value;
    return none(n);
}
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String value[]) {
    (void)c, (void)vr, (void)value;
    return none(n);
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state) {
    Instance *inst = instance_of(c);
    if (!*state && !(*state = malloc(sizeof(State)))) return fmi2Error;
    memcpy(*state, &inst->s, sizeof(State));
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) {
    Instance *inst = instance_of(c);
    if (!state) return fmi2Error;
    memcpy(&inst->s, state, sizeof(State));
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state) {
    (void)c;
    free(*state);
    *state = NULL;
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size) {
    (void)c, (void)state;
    *size = sizeof(State);
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte bytes[], size_t size) {
    (void)c;
    if (size < sizeof(State)) return fmi2Error;
    memcpy(bytes, state, sizeof(State));
    return fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size, fmi2FMUstate *state) {
    (void)c;
    if (size != sizeof(State)) return fmi2Error;
    if (!*state && !(*state = malloc(sizeof(State)))) return fmi2Error;
    memcpy(*state, bytes, sizeof(State));
    return fmi2OK;
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference unknown[], size_t n_unknown,
                                        const fmi2ValueReference known[], size_t n_known, const fmi2Real dv_known[],
                                        fmi2Real dv_unknown[]) {
    (void)c, (void)unknown, (void)n_unknown, (void)known, (void)n_known, (void)dv_known, (void)dv_unknown;
    return fmi2Error;
}

/* Model Exchange: not implemented (the description declares Co-Simulation only). */
fmi2Status fmi2EnterEventMode(fmi2Component c) { (void)c; return fmi2Error; }
fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *info) { (void)c, (void)info; return fmi2Error; }
fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) { (void)c; return fmi2Error; }
fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean no_set_prior, fmi2Boolean *enter_event,
                                       fmi2Boolean *terminate) {
    (void)c, (void)no_set_prior, (void)enter_event, (void)terminate;
    return fmi2Error;
}
fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time) { (void)c, (void)time; return fmi2Error; }
fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t n) {
    (void)c, (void)x, (void)n;
    return fmi2Error;
}
fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real dx[], size_t n) { (void)c, (void)dx, (void)n; return fmi2Error; }
fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real z[], size_t n) { (void)c, (void)z, (void)n; return fmi2Error; }
fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t n) { (void)c, (void)x, (void)n; return fmi2Error; }
fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real nominal[], size_t n) {
    (void)c, (void)nominal, (void)n;
    return fmi2Error;
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    (void)c, (void)vr, (void)n, (void)order, (void)value;
    return fmi2Error;
}
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                        const fmi2Integer order[], fmi2Real value[]) {
    (void)c, (void)vr, (void)n, (void)order, (void)value;
    return fmi2Error;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real point, fmi2Real h, fmi2Boolean no_set_prior) {
    (void)no_set_prior;
    State *s = &instance_of(c)->s;
    const double k = 4.0, d = 0.5;
    double u = 0.0;
    for (int i = 0; i < INPUTS; i++) u += s->u[i];
    double dx = s->v, dv = -k * s->x - d * s->v + u;
    s->x += h * dx;
    s->v += h * dv;
    s->time = point + h;
    s->evaluations++;
    return fmi2OK;
}

fmi2Status fmi2CancelStep(fmi2Component c) { (void)c; return fmi2Error; }
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    (void)c, (void)s, (void)value;
    return fmi2Discard;
}
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    (void)s;
    *value = instance_of(c)->s.time;
    return fmi2OK;
}
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    (void)c, (void)s, (void)value;
    return fmi2Discard;
}
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    (void)c, (void)s, (void)value;
    return fmi2Discard;
}
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    (void)c, (void)s, (void)value;
    return fmi2Discard;
}
