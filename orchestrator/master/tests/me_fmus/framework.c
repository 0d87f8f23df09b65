/* A small FMI 2.0 framework for the Model Exchange tests of cosim-master: one model per build,
 * both interfaces (Model Exchange, and Co-Simulation by forward Euler with event handling at the
 * sub-steps) in one library, as the Reference FMUs are packaged. Written for these tests: the
 * project's probe models (MODEL_FILE): a gain and an integrator for a feedthrough loop of two
 * FMUs, and a stair whose time events can be made to stop advancing (the real Reference FMUs of
 * ../shared/fmus/ are the test models of the Reference equations).
 *
 * Build: cc -shared -fPIC -DMODEL_FILE='"integrator.h"' framework.c -lm -o Model.so
 * (add -DMODEL_EXCHANGE_ONLY for a library without the Co-Simulation functions)
 *
 * A model file defines MODEL_NX, MODEL_NZ, MODEL_NR, MODEL_NI, MODEL_GUID, STATE_VR, DER_VR and
 * the hooks model_start, model_derivatives, model_indicators, model_initialize, model_event. All
 * Real variables live in r[] and all Integer variables in i[], indexed by value reference. */
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef char fmi2Char;
typedef const fmi2Char *fmi2String;
typedef char fmi2Byte;
typedef int fmi2Status; /* fmi2OK 0, fmi2Warning 1, fmi2Discard 2, fmi2Error 3, fmi2Fatal 4 */
typedef int fmi2Type;   /* fmi2ModelExchange 0, fmi2CoSimulation 1 */
typedef int fmi2StatusKind;

typedef struct {
    void (*logger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(fmi2ComponentEnvironment, fmi2Status);
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

typedef struct {
    fmi2Boolean newDiscreteStatesNeeded;
    fmi2Boolean terminateSimulation;
    fmi2Boolean nominalsOfContinuousStatesChanged;
    fmi2Boolean valuesOfContinuousStatesChanged;
    fmi2Boolean nextEventTimeDefined;
    fmi2Real nextEventTime;
} fmi2EventInfo;

#define EXPORT __attribute__((visibility("default")))

enum {
    INSTANTIATED = 1,
    INITIALIZATION = 2,
    EVENT_MODE = 4,
    CONTINUOUS_TIME = 8,
    STEP_COMPLETE = 16,
    TERMINATED = 32,
    ERROR_STATE = 64
};

#define ALLOC(n) ((n) > 0 ? (n) : 1)
/* Room for every model's variables (each model file checks its counts against these). */
#define MAX_REALS 16
#define MAX_INTEGERS 4

typedef struct Model {
    fmi2Type type;
    int mode;
    double time;
    double r[MAX_REALS];
    int i[MAX_INTEGERS];
    /* Model-internal data (flags a model keeps between events). */
    double aux[4];
    int next_event_defined;
    double next_event_time;
    int terminate;
    fmi2CallbackFunctions cb;
    char name[64];
} Model;

#include MODEL_FILE

_Static_assert(MODEL_NR <= MAX_REALS && MODEL_NI <= MAX_INTEGERS, "too many variables");

static fmi2Status refuse(Model *m, const char *function) {
    if (m->cb.logger)
        m->cb.logger(m->cb.componentEnvironment, m->name, 3, "logStatusError",
                     "%s is not allowed in this state", function);
    m->mode = ERROR_STATE;
    return 3;
}

#define REQUIRE(states, function)                                                                 \
    do {                                                                                           \
        if (!c) return 3;                                                                          \
        if (!(((Model *)c)->mode & (states))) return refuse((Model *)c, function);                 \
    } while (0)

static void event_update(Model *m, fmi2EventInfo *info) {
    info->newDiscreteStatesNeeded = 0;
    info->terminateSimulation = 0;
    info->nominalsOfContinuousStatesChanged = 0;
    info->valuesOfContinuousStatesChanged = 0;
    model_event(m, info);
    info->nextEventTimeDefined = m->next_event_defined;
    info->nextEventTime = m->next_event_defined ? m->next_event_time : 0.0;
    if (m->terminate) info->terminateSimulation = 1;
}

EXPORT const char *fmi2GetTypesPlatform(void) { return "default"; }
EXPORT const char *fmi2GetVersion(void) { return "2.0"; }

EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n,
                                      const fmi2String categories[]) {
    (void)on; (void)n; (void)categories;
    return c ? 0 : 3;
}

EXPORT fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid,
                                     fmi2String resources, const fmi2CallbackFunctions *cb,
                                     fmi2Boolean visible, fmi2Boolean logging) {
    (void)resources; (void)visible; (void)logging;
    if (!name || !guid || !cb || strcmp(guid, MODEL_GUID) != 0 || (type != 0 && type != 1))
        return NULL;
    Model *m = calloc(1, sizeof(Model));
    if (!m) return NULL;
    m->type = type;
    m->mode = INSTANTIATED;
    m->cb = *cb;
    snprintf(m->name, sizeof m->name, "%s", name);
    model_start(m);
    return m;
}

EXPORT void fmi2FreeInstance(fmi2Component c) { free(c); }

EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolDefined, fmi2Real tol,
                                      fmi2Real start, fmi2Boolean stopDefined, fmi2Real stop) {
    (void)tolDefined; (void)tol; (void)stopDefined; (void)stop;
    REQUIRE(INSTANTIATED, "fmi2SetupExperiment");
    ((Model *)c)->time = start;
    return 0;
}

EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    REQUIRE(INSTANTIATED, "fmi2EnterInitializationMode");
    ((Model *)c)->mode = INITIALIZATION;
    return 0;
}

EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    REQUIRE(INITIALIZATION, "fmi2ExitInitializationMode");
    Model *m = c;
    model_initialize(m);
    m->mode = m->type == 0 ? EVENT_MODE : STEP_COMPLETE;
    return 0;
}

EXPORT fmi2Status fmi2Terminate(fmi2Component c) {
    REQUIRE(EVENT_MODE | CONTINUOUS_TIME | STEP_COMPLETE, "fmi2Terminate");
    ((Model *)c)->mode = TERMINATED;
    return 0;
}

EXPORT fmi2Status fmi2Reset(fmi2Component c) {
    if (!c) return 3;
    Model *m = c;
    fmi2Type type = m->type;
    fmi2CallbackFunctions cb = m->cb;
    char name[64];
    memcpy(name, m->name, sizeof name);
    memset(m, 0, sizeof *m);
    m->type = type; m->cb = cb; memcpy(m->name, name, sizeof name);
    m->mode = INSTANTIATED;
    model_start(m);
    return 0;
}

#define ANY_BUT_INSTANTIATED (INITIALIZATION | EVENT_MODE | CONTINUOUS_TIME | STEP_COMPLETE | TERMINATED | ERROR_STATE)

EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                              fmi2Real value[]) {
    REQUIRE(ANY_BUT_INSTANTIATED, "fmi2GetReal");
    Model *m = c;
    model_derivatives(m);
    for (size_t k = 0; k < n; k++) {
        if (vr[k] >= MODEL_NR) return refuse(m, "fmi2GetReal (unknown value reference)");
        value[k] = m->r[vr[k]];
    }
    return 0;
}

EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                              const fmi2Real value[]) {
    REQUIRE(INSTANTIATED | INITIALIZATION | EVENT_MODE | CONTINUOUS_TIME | STEP_COMPLETE,
            "fmi2SetReal");
    Model *m = c;
    for (size_t k = 0; k < n; k++) {
        if (vr[k] >= MODEL_NR) return refuse(m, "fmi2SetReal (unknown value reference)");
        m->r[vr[k]] = value[k];
    }
    return 0;
}

EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                 fmi2Integer value[]) {
    REQUIRE(ANY_BUT_INSTANTIATED, "fmi2GetInteger");
    Model *m = c;
    for (size_t k = 0; k < n; k++) {
        if (vr[k] >= MODEL_NI) return refuse(m, "fmi2GetInteger (unknown value reference)");
        value[k] = m->i[vr[k]];
    }
    return 0;
}

EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                 const fmi2Integer value[]) {
    REQUIRE(INSTANTIATED | INITIALIZATION | EVENT_MODE | STEP_COMPLETE, "fmi2SetInteger");
    Model *m = c;
    for (size_t k = 0; k < n; k++) {
        if (vr[k] >= MODEL_NI) return refuse(m, "fmi2SetInteger (unknown value reference)");
        m->i[vr[k]] = value[k];
    }
    return 0;
}

EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                 fmi2Boolean value[]) {
    (void)vr; (void)value;
    return c && n == 0 ? 0 : 3;
}
EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                 const fmi2Boolean value[]) {
    (void)vr; (void)value;
    return c && n == 0 ? 0 : 3;
}
EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                fmi2String value[]) {
    (void)vr; (void)value;
    return c && n == 0 ? 0 : 3;
}
EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                const fmi2String value[]) {
    (void)vr; (void)value;
    return c && n == 0 ? 0 : 3;
}

/* No FMU state, no directional derivatives, no input derivatives: the model descriptions do
 * not declare them, and each call says so. */
EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)s; return c ? refuse(c, "fmi2GetFMUstate") : 3; }
EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) { (void)s; return c ? refuse(c, "fmi2SetFMUstate") : 3; }
EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)s; return c ? refuse(c, "fmi2FreeFMUstate") : 3; }
EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n) { (void)s; (void)n; return c ? refuse(c, "fmi2SerializedFMUstateSize") : 3; }
EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) { (void)s; (void)b; (void)n; return c ? refuse(c, "fmi2SerializeFMUstate") : 3; }
EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s) { (void)s; (void)b; (void)n; return c ? refuse(c, "fmi2DeSerializeFMUstate") : 3; }
EXPORT fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu, const fmi2ValueReference k[], size_t nk, const fmi2Real dk[], fmi2Real du[]) { (void)u; (void)nu; (void)k; (void)nk; (void)dk; (void)du; return c ? refuse(c, "fmi2GetDirectionalDerivative") : 3; }
#ifndef MODEL_EXCHANGE_ONLY
EXPORT fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer o[], const fmi2Real v[]) { (void)vr; (void)n; (void)o; (void)v; return c ? refuse(c, "fmi2SetRealInputDerivatives") : 3; }
EXPORT fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer o[], fmi2Real v[]) { (void)vr; (void)n; (void)o; (void)v; return c ? refuse(c, "fmi2GetRealOutputDerivatives") : 3; }
#endif

/* ---- Model Exchange ---- */

EXPORT fmi2Status fmi2EnterEventMode(fmi2Component c) {
    REQUIRE(EVENT_MODE | CONTINUOUS_TIME, "fmi2EnterEventMode");
    ((Model *)c)->mode = EVENT_MODE;
    return 0;
}

EXPORT fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *info) {
    REQUIRE(EVENT_MODE, "fmi2NewDiscreteStates");
    if (!info) return refuse(c, "fmi2NewDiscreteStates (NULL eventInfo)");
    event_update(c, info);
    return 0;
}

EXPORT fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) {
    REQUIRE(EVENT_MODE, "fmi2EnterContinuousTimeMode");
    ((Model *)c)->mode = CONTINUOUS_TIME;
    return 0;
}

EXPORT fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean noSet,
                                              fmi2Boolean *enterEventMode,
                                              fmi2Boolean *terminateSimulation) {
    (void)noSet;
    REQUIRE(CONTINUOUS_TIME, "fmi2CompletedIntegratorStep");
    if (!enterEventMode || !terminateSimulation) return refuse(c, "fmi2CompletedIntegratorStep");
    *enterEventMode = 0;
    *terminateSimulation = 0;
    return 0;
}

EXPORT fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time) {
    REQUIRE(EVENT_MODE | CONTINUOUS_TIME, "fmi2SetTime");
    ((Model *)c)->time = time;
    return 0;
}

EXPORT fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx) {
    REQUIRE(CONTINUOUS_TIME, "fmi2SetContinuousStates");
    Model *m = c;
    if (nx != MODEL_NX || (nx > 0 && !x)) return refuse(m, "fmi2SetContinuousStates (nx)");
    for (size_t k = 0; k < nx; k++) m->r[STATE_VR[k]] = x[k];
    return 0;
}

EXPORT fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real dx[], size_t nx) {
    REQUIRE(EVENT_MODE | CONTINUOUS_TIME | TERMINATED | ERROR_STATE, "fmi2GetDerivatives");
    Model *m = c;
    if (nx != MODEL_NX || (nx > 0 && !dx)) return refuse(m, "fmi2GetDerivatives (nx)");
    model_derivatives(m);
    for (size_t k = 0; k < nx; k++) dx[k] = m->r[DER_VR[k]];
    return 0;
}

EXPORT fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real z[], size_t nz) {
    REQUIRE(EVENT_MODE | CONTINUOUS_TIME | TERMINATED | ERROR_STATE, "fmi2GetEventIndicators");
    Model *m = c;
    if (nz != MODEL_NZ || (nz > 0 && !z)) return refuse(m, "fmi2GetEventIndicators (ni)");
    if (nz > 0) model_indicators(m, z);
    return 0;
}

EXPORT fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) {
    REQUIRE(INITIALIZATION | EVENT_MODE | CONTINUOUS_TIME | TERMINATED | ERROR_STATE,
            "fmi2GetContinuousStates");
    Model *m = c;
    if (nx != MODEL_NX || (nx > 0 && !x)) return refuse(m, "fmi2GetContinuousStates (nx)");
    for (size_t k = 0; k < nx; k++) x[k] = m->r[STATE_VR[k]];
    return 0;
}

EXPORT fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real n[], size_t nx) {
    REQUIRE(INSTANTIATED | INITIALIZATION | EVENT_MODE | CONTINUOUS_TIME | TERMINATED | ERROR_STATE,
            "fmi2GetNominalsOfContinuousStates");
    if (nx != MODEL_NX || (nx > 0 && !n)) return refuse(c, "fmi2GetNominalsOfContinuousStates");
    for (size_t k = 0; k < nx; k++) n[k] = 1.0;
    return 0;
}

/* With -DMODEL_EXCHANGE_ONLY the library exports no Co-Simulation function (a
 * Model-Exchange-only binary, as OpenModelica builds them). */
#ifndef MODEL_EXCHANGE_ONLY
/* ---- Co-Simulation: forward Euler sub-steps of at most CS_STEP, events at sub-step ends ---- */

#define CS_STEP 1e-3

EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noSet) {
    (void)noSet;
    REQUIRE(STEP_COMPLETE, "fmi2DoStep");
    Model *m = c;
    if (m->type != 1) return refuse(m, "fmi2DoStep");
    double end = t + h;
    while (m->time < end - 1e-12 * fabs(end)) {
        double dt = fmin(CS_STEP, end - m->time);
        if (m->next_event_defined && m->next_event_time < m->time + dt)
            dt = fmax(m->next_event_time - m->time, 0.0);
        double z_before[ALLOC(MODEL_NZ)], z_after[ALLOC(MODEL_NZ)];
        if (MODEL_NZ > 0) model_indicators(m, z_before);
        model_derivatives(m);
        double dx[ALLOC(MODEL_NX)];
        for (int k = 0; k < MODEL_NX; k++) dx[k] = m->r[DER_VR[k]];
        for (int k = 0; k < MODEL_NX; k++) m->r[STATE_VR[k]] += dt * dx[k];
        m->time += dt;
        int event = m->next_event_defined && m->time >= m->next_event_time;
        if (MODEL_NZ > 0) {
            model_indicators(m, z_after);
            for (int k = 0; k < MODEL_NZ; k++)
                if ((z_before[k] > 0) != (z_after[k] > 0)) event = 1;
        }
        if (event) {
            fmi2EventInfo info;
            do {
                event_update(m, &info);
            } while (info.newDiscreteStatesNeeded && !info.terminateSimulation);
            if (info.terminateSimulation) return 2;
        }
        if (dt == 0.0 && !event) break;
    }
    return 0;
}

EXPORT fmi2Status fmi2CancelStep(fmi2Component c) { return c ? refuse(c, "fmi2CancelStep") : 3; }
EXPORT fmi2Status fmi2GetStatus(fmi2Component c, fmi2StatusKind s, fmi2Status *v) { (void)s; (void)v; return c ? refuse(c, "fmi2GetStatus") : 3; }
EXPORT fmi2Status fmi2GetRealStatus(fmi2Component c, fmi2StatusKind s, fmi2Real *v) { (void)s; (void)v; return c ? refuse(c, "fmi2GetRealStatus") : 3; }
EXPORT fmi2Status fmi2GetIntegerStatus(fmi2Component c, fmi2StatusKind s, fmi2Integer *v) { (void)s; (void)v; return c ? refuse(c, "fmi2GetIntegerStatus") : 3; }
EXPORT fmi2Status fmi2GetBooleanStatus(fmi2Component c, fmi2StatusKind s, fmi2Boolean *v) { (void)s; (void)v; return c ? refuse(c, "fmi2GetBooleanStatus") : 3; }
EXPORT fmi2Status fmi2GetStringStatus(fmi2Component c, fmi2StatusKind s, fmi2String *v) { (void)s; (void)v; return c ? refuse(c, "fmi2GetStringStatus") : 3; }
#endif
