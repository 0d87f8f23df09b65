/* A small FMI 2.0 Co-Simulation FMU for the orchestrator's tests, compiled by the tests with cc.
 *
 * It exports the required FMI 2.0 CS functions only: no FMU-state functions, no derivative
 * functions (its model description says canGetAndSetFMUstate="false").
 *
 * Variables (value references):
 *   0 tol      output: the relative tolerance given to fmi2SetupExperiment, -1 if not defined
 *   1 x[1]     output: time
 *   2 x[2]     output: 2 * time
 *   3 x[10]    output: 10
 *   4 y        output: u + 1
 *   5 u        input, start 0
 *   6 stop_at  parameter, start 9: a step that would pass it returns fmi2Discard and
 *              fmi2GetBooleanStatus(fmi2Terminated) returns true (like the Reference FMU Stair)
 *   7 warn_at  parameter, start -1: from this time on (if >= 0), each step logs a warning
 *
 * An instance named "no-tool" is refused (fmi2Instantiate returns NULL), as an FMU whose
 * execution tool is missing refuses.
 */
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef const char *fmi2String;
typedef int fmi2Status; /* OK 0, Warning 1, Discard 2, Error 3, Fatal 4, Pending 5 */
typedef int fmi2Type;
typedef int fmi2StatusKind; /* DoStepStatus 0, PendingStatus 1, LastSuccessfulTime 2, Terminated 3 */

typedef struct {
    void (*logger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(fmi2ComponentEnvironment, fmi2Status);
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

#define EXPORT __attribute__((visibility("default")))
#define NVARS 8

typedef struct {
    fmi2CallbackFunctions callbacks;
    char name[64];
    double values[NVARS];
    double time;
    int terminated;
} Probe;

static void outputs(Probe *p) {
    p->values[1] = p->time;
    p->values[2] = 2.0 * p->time;
    p->values[3] = 10.0;
    p->values[4] = p->values[5] + 1.0;
}

EXPORT const char *fmi2GetTypesPlatform(void) { return "default"; }
EXPORT const char *fmi2GetVersion(void) { return "2.0"; }

EXPORT fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid,
                                     fmi2String resources, const fmi2CallbackFunctions *callbacks,
                                     fmi2Boolean visible, fmi2Boolean logging) {
    (void)guid; (void)resources; (void)visible; (void)logging;
    if (type != 1 || callbacks == NULL) return NULL;
    if (name != NULL && strcmp(name, "no-tool") == 0) {
        callbacks->logger(callbacks->componentEnvironment, name, 3, "logStatusError",
                          "cannot reach the execution tool");
        return NULL;
    }
    Probe *p = calloc(1, sizeof(Probe));
    if (p == NULL) return NULL;
    p->callbacks = *callbacks;
    strncpy(p->name, name ? name : "", sizeof(p->name) - 1);
    p->values[0] = -1.0;
    p->values[6] = 9.0;
    p->values[7] = -1.0;
    outputs(p);
    return p;
}

EXPORT void fmi2FreeInstance(fmi2Component c) { free(c); }
EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String *k) {
    (void)c; (void)on; (void)n; (void)k; return 0;
}
EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                                      fmi2Real start, fmi2Boolean stopDefined, fmi2Real stop) {
    Probe *p = c; (void)stopDefined; (void)stop;
    p->values[0] = toleranceDefined ? tolerance : -1.0;
    p->time = start;
    return 0;
}
EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c) { (void)c; return 0; }
EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c) { outputs(c); return 0; }
EXPORT fmi2Status fmi2Terminate(fmi2Component c) { (void)c; return 0; }
EXPORT fmi2Status fmi2Reset(fmi2Component c) { (void)c; return 3; }

EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
    Probe *p = c;
    outputs(p);
    for (size_t i = 0; i < n; i++) {
        if (vr[i] >= NVARS) return 3;
        v[i] = p->values[vr[i]];
    }
    return 0;
}
EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
    Probe *p = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] != 5 && vr[i] != 6 && vr[i] != 7) return 3;
        p->values[vr[i]] = v[i];
    }
    return 0;
}
EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
    (void)c; (void)vr; (void)v; return n == 0 ? 0 : 3;
}
EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) {
    (void)c; (void)vr; (void)v; return n == 0 ? 0 : 3;
}
EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) {
    (void)c; (void)vr; (void)v; return n == 0 ? 0 : 3;
}
EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) {
    (void)c; (void)vr; (void)v; return n == 0 ? 0 : 3;
}
EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) {
    (void)c; (void)vr; (void)v; return n == 0 ? 0 : 3;
}
EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) {
    (void)c; (void)vr; (void)v; return n == 0 ? 0 : 3;
}

EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noSetPrior) {
    Probe *p = c; (void)noSetPrior;
    if (t + h > p->values[6] + 1e-9 * h) {
        p->terminated = 1;
        p->callbacks.logger(p->callbacks.componentEnvironment, p->name, 2, "logStatusDiscard",
                            "stop_at %g reached: the simulation ends here", p->values[6]);
        return 2;
    }
    if (p->values[7] >= 0.0 && t >= p->values[7]) {
        p->callbacks.logger(p->callbacks.componentEnvironment, p->name, 1, "logStatusWarning",
                            "probe warning at t = %g", t);
        p->time = t + h;
        return 1;
    }
    p->time = t + h;
    return 0;
}
EXPORT fmi2Status fmi2CancelStep(fmi2Component c) { (void)c; return 3; }
EXPORT fmi2Status fmi2GetStatus(fmi2Component c, fmi2StatusKind k, fmi2Status *v) {
    (void)c; (void)k; (void)v; return 2;
}
EXPORT fmi2Status fmi2GetRealStatus(fmi2Component c, fmi2StatusKind k, fmi2Real *v) {
    Probe *p = c;
    if (k != 2) return 2;
    *v = p->time;
    return 0;
}
EXPORT fmi2Status fmi2GetIntegerStatus(fmi2Component c, fmi2StatusKind k, fmi2Integer *v) {
    (void)c; (void)k; (void)v; return 2;
}
EXPORT fmi2Status fmi2GetBooleanStatus(fmi2Component c, fmi2StatusKind k, fmi2Boolean *v) {
    Probe *p = c;
    if (k != 3) return 2;
    *v = p->terminated;
    return 0;
}
EXPORT fmi2Status fmi2GetStringStatus(fmi2Component c, fmi2StatusKind k, fmi2String *v) {
    (void)c; (void)k; (void)v; return 2;
}
