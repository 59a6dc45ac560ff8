/*
 * Minimal FMI 3.0 co-simulation glue for the FMI 3.0 supplier-style model in this folder
 * (its FMI 2.0 sibling is fmi2_glue.h). Include it at the end of a model file that defines:
 *
 *   MODEL_GUID, NVR                   the instantiation token; value references 0..NVR-1
 *   typedef struct {...} State;       the model's own state
 *   static void model_defaults(Instance *m);          start values
 *   static int model_initialize(Instance *m);         0, or the number of invalid parameters
 *   static int model_step(Instance *m, double t, double h, int *terminate);  0 ok
 *   static void model_outputs(Instance *m);           outputs from the state and the inputs
 *   static int vr_kind(unsigned vr);   VR_NONE, VR_TIME, VR_PARAMETER, VR_INPUT, VR_OUTPUT
 *
 * Every variable is a Float64 scalar, v[vr]. No event mode, no early return; everything
 * outside co-simulation returns fmi3Error with a message saying so.
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"

enum { VR_NONE, VR_TIME, VR_PARAMETER, VR_INPUT, VR_OUTPUT };
enum { M_INSTANTIATED, M_INIT, M_STEP, M_TERMINATED, M_ERROR };

struct Instance {
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback log;
    char name[128];
    int logging, mode, quiet;
    double time;
    double v[NVR];
    State s;
};

static void logm(Instance *m, fmi3Status status, const char *fmt, ...) {
    char buf[512];
    va_list ap;
    if (!m || !m->log || m->quiet || (!m->logging && status == fmi3OK)) return;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    m->log(m->env, status, status >= fmi3Error ? "logStatusError" : "logAll", buf);
}

#define INST(c) ((Instance *)(c))

static fmi3Status unsupported(fmi3Instance c, const char *what) {
    if (!c) return fmi3Error;
    logm(INST(c), fmi3Error, "%s is not supported (co-simulation without event mode)", what);
    return fmi3Error;
}

FMI3_Export const char *fmi3GetVersion(void) { return fmi3Version; }

FMI3_Export fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean on, size_t n,
                                           const fmi3String cat[]) {
    (void)n; (void)cat;
    if (!c) return fmi3Error;
    INST(c)->logging = on;
    return fmi3OK;
}

FMI3_Export fmi3Instance fmi3InstantiateModelExchange(fmi3String name, fmi3String token,
                                                      fmi3String res, fmi3Boolean visible,
                                                      fmi3Boolean loggingOn,
                                                      fmi3InstanceEnvironment env,
                                                      fmi3LogMessageCallback log) {
    (void)name; (void)token; (void)res; (void)visible; (void)loggingOn;
    if (log) log(env, fmi3Error, "logStatusError", "co-simulation only");
    return NULL;
}

FMI3_Export fmi3Instance fmi3InstantiateCoSimulation(
    fmi3String name, fmi3String token, fmi3String res, fmi3Boolean visible,
    fmi3Boolean loggingOn, fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
    const fmi3ValueReference required[], size_t nRequired, fmi3InstanceEnvironment env,
    fmi3LogMessageCallback log, fmi3IntermediateUpdateCallback update) {
    Instance *m;
    (void)res; (void)visible; (void)earlyReturnAllowed; (void)required; (void)update;
    if (!log) return NULL;
    if (eventModeUsed || nRequired > 0 || !token || strcmp(token, MODEL_GUID)) {
        log(env, fmi3Error, "logStatusError", "fmi3InstantiateCoSimulation: wrong token, or "
            "event mode / intermediate variables asked for (neither is provided)");
        return NULL;
    }
    m = (Instance *)calloc(1, sizeof(Instance));
    if (!m) return NULL;
    m->env = env;
    m->log = log;
    snprintf(m->name, sizeof m->name, "%s", name ? name : "model");
    m->logging = loggingOn;
    model_defaults(m);
    m->mode = M_INSTANTIATED;
    return m;
}

FMI3_Export fmi3Instance fmi3InstantiateScheduledExecution(
    fmi3String name, fmi3String token, fmi3String res, fmi3Boolean visible,
    fmi3Boolean loggingOn, fmi3InstanceEnvironment env, fmi3LogMessageCallback log,
    fmi3ClockUpdateCallback a, fmi3LockPreemptionCallback b, fmi3UnlockPreemptionCallback d) {
    (void)name; (void)token; (void)res; (void)visible; (void)loggingOn; (void)a; (void)b;
    (void)d;
    if (log) log(env, fmi3Error, "logStatusError", "co-simulation only");
    return NULL;
}

FMI3_Export void fmi3FreeInstance(fmi3Instance c) { free(c); }

FMI3_Export fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean tolDefined,
                                                   fmi3Float64 tol, fmi3Float64 t0,
                                                   fmi3Boolean stopDefined, fmi3Float64 t1) {
    (void)tolDefined; (void)tol; (void)stopDefined; (void)t1;
    if (!c) return fmi3Error;
    INST(c)->time = t0;
    INST(c)->mode = M_INIT;
    return fmi3OK;
}

FMI3_Export fmi3Status fmi3ExitInitializationMode(fmi3Instance c) {
    Instance *m = INST(c);
    if (!m) return fmi3Error;
    if (model_initialize(m)) { m->mode = M_ERROR; return fmi3Error; }
    model_outputs(m);
    m->mode = M_STEP;
    return fmi3OK;
}

FMI3_Export fmi3Status fmi3EnterEventMode(fmi3Instance c) {
    return unsupported(c, "fmi3EnterEventMode");
}

FMI3_Export fmi3Status fmi3Terminate(fmi3Instance c) {
    if (!c) return fmi3Error;
    INST(c)->mode = M_TERMINATED;
    return fmi3OK;
}

FMI3_Export fmi3Status fmi3Reset(fmi3Instance c) {
    if (!c) return fmi3Error;
    model_defaults(INST(c));
    INST(c)->mode = M_INSTANTIATED;
    return fmi3OK;
}

FMI3_Export fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                                      fmi3Float64 value[], size_t nv) {
    Instance *m = INST(c);
    size_t k;
    if (!m) return fmi3Error;
    if (nvr != nv) { logm(m, fmi3Error, "fmi3GetFloat64: every variable is a scalar"); return fmi3Error; }
    if (m->mode == M_INIT) {
        /* calculated initial unknowns follow from the parameters and inputs set so far */
        m->quiet = 1;
        if (model_initialize(m) == 0) model_outputs(m);
        m->quiet = 0;
    } else if (m->mode == M_STEP) {
        model_outputs(m);
    }
    for (k = 0; k < nvr; k++) {
        int kind = vr[k] < NVR ? vr_kind(vr[k]) : VR_NONE;
        if (kind == VR_NONE) {
            logm(m, fmi3Error, "fmi3GetFloat64: no variable with value reference %u", vr[k]);
            return fmi3Error;
        }
        value[k] = kind == VR_TIME ? m->time : m->v[vr[k]];
    }
    return fmi3OK;
}

FMI3_Export fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                                      const fmi3Float64 value[], size_t nv) {
    Instance *m = INST(c);
    size_t k;
    if (!m) return fmi3Error;
    if (nvr != nv) { logm(m, fmi3Error, "fmi3SetFloat64: every variable is a scalar"); return fmi3Error; }
    for (k = 0; k < nvr; k++) {
        int kind = vr[k] < NVR ? vr_kind(vr[k]) : VR_NONE;
        if (!(kind == VR_INPUT || (kind == VR_PARAMETER &&
                                   (m->mode == M_INSTANTIATED || m->mode == M_INIT)))) {
            logm(m, fmi3Error, "fmi3SetFloat64: value reference %u cannot be set now", vr[k]);
            return fmi3Error;
        }
        m->v[vr[k]] = value[k];
    }
    return fmi3OK;
}

#define NO_SUCH_TYPE(NAME, CTYPE, CONST)                                                   \
    FMI3_Export fmi3Status NAME(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, \
                                CONST CTYPE value[], size_t nv) {                          \
        (void)vr; (void)value; (void)nv;                                                   \
        if (!c) return fmi3Error;                                                          \
        if (nvr == 0) return fmi3OK;                                                       \
        logm(INST(c), fmi3Error, #NAME ": the model has only Float64 variables");          \
        return fmi3Error;                                                                  \
    }
NO_SUCH_TYPE(fmi3GetFloat32, fmi3Float32, )
NO_SUCH_TYPE(fmi3GetInt8, fmi3Int8, )
NO_SUCH_TYPE(fmi3GetUInt8, fmi3UInt8, )
NO_SUCH_TYPE(fmi3GetInt16, fmi3Int16, )
NO_SUCH_TYPE(fmi3GetUInt16, fmi3UInt16, )
NO_SUCH_TYPE(fmi3GetInt32, fmi3Int32, )
NO_SUCH_TYPE(fmi3GetUInt32, fmi3UInt32, )
NO_SUCH_TYPE(fmi3GetInt64, fmi3Int64, )
NO_SUCH_TYPE(fmi3GetUInt64, fmi3UInt64, )
NO_SUCH_TYPE(fmi3GetBoolean, fmi3Boolean, )
NO_SUCH_TYPE(fmi3GetString, fmi3String, )
NO_SUCH_TYPE(fmi3SetFloat32, fmi3Float32, const)
NO_SUCH_TYPE(fmi3SetInt8, fmi3Int8, const)
NO_SUCH_TYPE(fmi3SetUInt8, fmi3UInt8, const)
NO_SUCH_TYPE(fmi3SetInt16, fmi3Int16, const)
NO_SUCH_TYPE(fmi3SetUInt16, fmi3UInt16, const)
NO_SUCH_TYPE(fmi3SetInt32, fmi3Int32, const)
NO_SUCH_TYPE(fmi3SetUInt32, fmi3UInt32, const)
NO_SUCH_TYPE(fmi3SetInt64, fmi3Int64, const)
NO_SUCH_TYPE(fmi3SetUInt64, fmi3UInt64, const)
NO_SUCH_TYPE(fmi3SetBoolean, fmi3Boolean, const)
NO_SUCH_TYPE(fmi3SetString, fmi3String, const)

FMI3_Export fmi3Status fmi3GetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                                     size_t sizes[], fmi3Binary value[], size_t nv) {
    (void)vr; (void)sizes; (void)value; (void)nv;
    return nvr ? unsupported(c, "fmi3GetBinary") : fmi3OK;
}
FMI3_Export fmi3Status fmi3SetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                                     const size_t sizes[], const fmi3Binary value[], size_t nv) {
    (void)vr; (void)sizes; (void)value; (void)nv;
    return nvr ? unsupported(c, "fmi3SetBinary") : fmi3OK;
}
FMI3_Export fmi3Status fmi3GetClock(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                                    fmi3Clock value[]) {
    (void)vr; (void)nvr; (void)value; return unsupported(c, "fmi3GetClock");
}
FMI3_Export fmi3Status fmi3SetClock(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                                    const fmi3Clock value[]) {
    (void)vr; (void)nvr; (void)value; return unsupported(c, "fmi3SetClock");
}
FMI3_Export fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance c, fmi3ValueReference vr,
                                                           size_t *n) {
    (void)vr; (void)n; return unsupported(c, "fmi3GetNumberOfVariableDependencies");
}
FMI3_Export fmi3Status fmi3GetVariableDependencies(fmi3Instance c, fmi3ValueReference d,
                                                   size_t e[], fmi3ValueReference i[],
                                                   size_t ei[], fmi3DependencyKind k[],
                                                   size_t n) {
    (void)d; (void)e; (void)i; (void)ei; (void)k; (void)n;
    return unsupported(c, "fmi3GetVariableDependencies");
}
FMI3_Export fmi3Status fmi3GetFMUState(fmi3Instance c, fmi3FMUState *s) {
    (void)s; return unsupported(c, "fmi3GetFMUState");
}
FMI3_Export fmi3Status fmi3SetFMUState(fmi3Instance c, fmi3FMUState s) {
    (void)s; return unsupported(c, "fmi3SetFMUState");
}
FMI3_Export fmi3Status fmi3FreeFMUState(fmi3Instance c, fmi3FMUState *s) {
    (void)s; return unsupported(c, "fmi3FreeFMUState");
}
FMI3_Export fmi3Status fmi3SerializedFMUStateSize(fmi3Instance c, fmi3FMUState s, size_t *n) {
    (void)s; (void)n; return unsupported(c, "fmi3SerializedFMUStateSize");
}
FMI3_Export fmi3Status fmi3SerializeFMUState(fmi3Instance c, fmi3FMUState s, fmi3Byte b[],
                                             size_t n) {
    (void)s; (void)b; (void)n; return unsupported(c, "fmi3SerializeFMUState");
}
FMI3_Export fmi3Status fmi3DeserializeFMUState(fmi3Instance c, const fmi3Byte b[], size_t n,
                                               fmi3FMUState *s) {
    (void)b; (void)n; (void)s; return unsupported(c, "fmi3DeserializeFMUState");
}
FMI3_Export fmi3Status fmi3GetDirectionalDerivative(fmi3Instance c, const fmi3ValueReference u[],
                                                    size_t nu, const fmi3ValueReference k[],
                                                    size_t nk, const fmi3Float64 seed[],
                                                    size_t ns, fmi3Float64 sens[], size_t nsens) {
    (void)u; (void)nu; (void)k; (void)nk; (void)seed; (void)ns; (void)sens; (void)nsens;
    return unsupported(c, "fmi3GetDirectionalDerivative");
}
FMI3_Export fmi3Status fmi3GetAdjointDerivative(fmi3Instance c, const fmi3ValueReference u[],
                                                size_t nu, const fmi3ValueReference k[],
                                                size_t nk, const fmi3Float64 seed[],
                                                size_t ns, fmi3Float64 sens[], size_t nsens) {
    (void)u; (void)nu; (void)k; (void)nk; (void)seed; (void)ns; (void)sens; (void)nsens;
    return unsupported(c, "fmi3GetAdjointDerivative");
}
FMI3_Export fmi3Status fmi3EnterConfigurationMode(fmi3Instance c) {
    return unsupported(c, "fmi3EnterConfigurationMode");
}
FMI3_Export fmi3Status fmi3ExitConfigurationMode(fmi3Instance c) {
    return unsupported(c, "fmi3ExitConfigurationMode");
}
FMI3_Export fmi3Status fmi3GetIntervalDecimal(fmi3Instance c, const fmi3ValueReference vr[],
                                              size_t n, fmi3Float64 iv[],
                                              fmi3IntervalQualifier q[]) {
    (void)vr; (void)n; (void)iv; (void)q; return unsupported(c, "fmi3GetIntervalDecimal");
}
FMI3_Export fmi3Status fmi3GetIntervalFraction(fmi3Instance c, const fmi3ValueReference vr[],
                                               size_t n, fmi3UInt64 cnt[], fmi3UInt64 res[],
                                               fmi3IntervalQualifier q[]) {
    (void)vr; (void)n; (void)cnt; (void)res; (void)q;
    return unsupported(c, "fmi3GetIntervalFraction");
}
FMI3_Export fmi3Status fmi3GetShiftDecimal(fmi3Instance c, const fmi3ValueReference vr[],
                                           size_t n, fmi3Float64 shifts[]) {
    (void)vr; (void)n; (void)shifts; return unsupported(c, "fmi3GetShiftDecimal");
}
FMI3_Export fmi3Status fmi3GetShiftFraction(fmi3Instance c, const fmi3ValueReference vr[],
                                            size_t n, fmi3UInt64 cnt[], fmi3UInt64 res[]) {
    (void)vr; (void)n; (void)cnt; (void)res; return unsupported(c, "fmi3GetShiftFraction");
}
FMI3_Export fmi3Status fmi3SetIntervalDecimal(fmi3Instance c, const fmi3ValueReference vr[],
                                              size_t n, const fmi3Float64 iv[]) {
    (void)vr; (void)n; (void)iv; return unsupported(c, "fmi3SetIntervalDecimal");
}
FMI3_Export fmi3Status fmi3SetIntervalFraction(fmi3Instance c, const fmi3ValueReference vr[],
                                               size_t n, const fmi3UInt64 cnt[],
                                               const fmi3UInt64 res[]) {
    (void)vr; (void)n; (void)cnt; (void)res; return unsupported(c, "fmi3SetIntervalFraction");
}
FMI3_Export fmi3Status fmi3SetShiftDecimal(fmi3Instance c, const fmi3ValueReference vr[],
                                           size_t n, const fmi3Float64 shifts[]) {
    (void)vr; (void)n; (void)shifts; return unsupported(c, "fmi3SetShiftDecimal");
}
FMI3_Export fmi3Status fmi3SetShiftFraction(fmi3Instance c, const fmi3ValueReference vr[],
                                            size_t n, const fmi3UInt64 cnt[],
                                            const fmi3UInt64 res[]) {
    (void)vr; (void)n; (void)cnt; (void)res; return unsupported(c, "fmi3SetShiftFraction");
}
FMI3_Export fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance c) {
    return unsupported(c, "fmi3EvaluateDiscreteStates");
}
FMI3_Export fmi3Status fmi3UpdateDiscreteStates(fmi3Instance c, fmi3Boolean *a, fmi3Boolean *b,
                                                fmi3Boolean *d, fmi3Boolean *e, fmi3Boolean *f,
                                                fmi3Float64 *g) {
    (void)a; (void)b; (void)d; (void)e; (void)f; (void)g;
    return unsupported(c, "fmi3UpdateDiscreteStates");
}
FMI3_Export fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance c) {
    return unsupported(c, "fmi3EnterContinuousTimeMode");
}
FMI3_Export fmi3Status fmi3CompletedIntegratorStep(fmi3Instance c, fmi3Boolean noSet,
                                                   fmi3Boolean *enter, fmi3Boolean *term) {
    (void)noSet; (void)enter; (void)term; return unsupported(c, "fmi3CompletedIntegratorStep");
}
FMI3_Export fmi3Status fmi3SetTime(fmi3Instance c, fmi3Float64 t) {
    (void)t; return unsupported(c, "fmi3SetTime");
}
FMI3_Export fmi3Status fmi3SetContinuousStates(fmi3Instance c, const fmi3Float64 x[], size_t n) {
    (void)x; (void)n; return unsupported(c, "fmi3SetContinuousStates");
}
FMI3_Export fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance c, fmi3Float64 d[],
                                                         size_t n) {
    (void)d; (void)n; return unsupported(c, "fmi3GetContinuousStateDerivatives");
}
FMI3_Export fmi3Status fmi3GetEventIndicators(fmi3Instance c, fmi3Float64 z[], size_t n) {
    (void)z; (void)n; return unsupported(c, "fmi3GetEventIndicators");
}
FMI3_Export fmi3Status fmi3GetContinuousStates(fmi3Instance c, fmi3Float64 x[], size_t n) {
    (void)x; (void)n; return unsupported(c, "fmi3GetContinuousStates");
}
FMI3_Export fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance c, fmi3Float64 x[],
                                                         size_t n) {
    (void)x; (void)n; return unsupported(c, "fmi3GetNominalsOfContinuousStates");
}
FMI3_Export fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance c, size_t *n) {
    if (!c) return fmi3Error;
    if (n) *n = 0;
    return fmi3OK;
}
FMI3_Export fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance c, size_t *n) {
    if (!c) return fmi3Error;
    if (n) *n = 0;
    return fmi3OK;
}
FMI3_Export fmi3Status fmi3EnterStepMode(fmi3Instance c) {
    return unsupported(c, "fmi3EnterStepMode (no event mode)");
}
FMI3_Export fmi3Status fmi3GetOutputDerivatives(fmi3Instance c, const fmi3ValueReference vr[],
                                                size_t nvr, const fmi3Int32 orders[],
                                                fmi3Float64 values[], size_t nv) {
    (void)vr; (void)nvr; (void)orders; (void)values; (void)nv;
    return unsupported(c, "fmi3GetOutputDerivatives");
}

FMI3_Export fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 t, fmi3Float64 h,
                                  fmi3Boolean noSetPrior, fmi3Boolean *eventHandlingNeeded,
                                  fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn,
                                  fmi3Float64 *lastSuccessfulTime) {
    Instance *m = INST(c);
    int terminate = 0;
    (void)noSetPrior;
    if (!m) return fmi3Error;
    if (eventHandlingNeeded) *eventHandlingNeeded = fmi3False;
    if (earlyReturn) *earlyReturn = fmi3False;
    if (terminateSimulation) *terminateSimulation = fmi3False;
    if (lastSuccessfulTime) *lastSuccessfulTime = m->time;
    if (m->mode != M_STEP) {
        logm(m, fmi3Error, "fmi3DoStep at t = %g s: %s", t,
             m->mode == M_ERROR ? "invalid parameters" : "not in step mode");
        return fmi3Error;
    }
    if (model_step(m, t, h, &terminate)) return fmi3Error;
    m->time = t + h;
    model_outputs(m);
    if (terminateSimulation) *terminateSimulation = terminate ? fmi3True : fmi3False;
    if (lastSuccessfulTime) *lastSuccessfulTime = m->time;
    return fmi3OK;
}

FMI3_Export fmi3Status fmi3ActivateModelPartition(fmi3Instance c, fmi3ValueReference clock,
                                                  fmi3Float64 t) {
    (void)clock; (void)t; return unsupported(c, "fmi3ActivateModelPartition");
}
