/*
 * SupplierMEPlant3: the same model as SupplierMEPlant (supplier_me_model.h) exported as
 * FMI 3.0 Model Exchange only: Float64 variables, Int32 discrete states, the event
 * indicators declared in ModelStructure, fmi3UpdateDiscreteStates for the event update.
 *
 * Every fmi3 function is exported (importers such as fmpy and fmusim look them all up);
 * those of other interfaces return fmi3Error.
 */
#include "fmi3FunctionTypes.h"

#define GLUE_FIELDS fmi3InstanceEnvironment env; fmi3LogMessageCallback log;
#include "supplier_me_model.h"

#define EXPORT __attribute__((visibility("default")))
#define M ((Model *)c)
#define EXPECT(cond, what) \
    if (!(cond)) { say(M, 1, "%s: not allowed in this state", what); return fmi3Error; }

static void say(Model *m, int error, const char *fmt, ...) {
    char text[400];
    va_list ap;
    if (!m->log || (!m->logging && !error)) return;
    va_start(ap, fmt);
    vsnprintf(text, sizeof text, fmt, ap);
    va_end(ap);
    m->log(m->env, error ? fmi3Error : fmi3OK, error ? "logStatusError" : "logAll", text);
}

EXPORT const char *fmi3GetVersion(void) { return "3.0"; }

EXPORT fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean on, size_t n,
                                      const fmi3String cat[]) {
    (void)n; (void)cat; M->logging = on; return fmi3OK;
}

EXPORT fmi3Instance fmi3InstantiateModelExchange(fmi3String name, fmi3String token,
                                                 fmi3String resources, fmi3Boolean visible,
                                                 fmi3Boolean loggingOn,
                                                 fmi3InstanceEnvironment env,
                                                 fmi3LogMessageCallback log) {
    Model *m;
    (void)resources; (void)visible;
    if (!token || strcmp(token, GUID) != 0) {
        if (log) log(env, fmi3Error, "logStatusError", "wrong instantiation token");
        return NULL;
    }
    m = (Model *)calloc(1, sizeof(Model));
    if (!m) return NULL;
    m->env = env;
    m->log = log;
    snprintf(m->name, sizeof m->name, "%s", name ? name : "SupplierMEPlant3");
    m->logging = loggingOn;
    start_values(m);
    m->mode = INSTANTIATED;
    return m;
}

EXPORT void fmi3FreeInstance(fmi3Instance c) { free(c); }

EXPORT fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean tolDefined,
                                              fmi3Float64 tol, fmi3Float64 t0,
                                              fmi3Boolean stopDefined, fmi3Float64 t1) {
    (void)tolDefined; (void)tol; (void)stopDefined; (void)t1;
    EXPECT(M->mode == INSTANTIATED, "fmi3EnterInitializationMode");
    M->time = t0;
    M->mode = INIT;
    return fmi3OK;
}

EXPORT fmi3Status fmi3ExitInitializationMode(fmi3Instance c) {
    EXPECT(M->mode == INIT, "fmi3ExitInitializationMode");
    if (parameters_bad(M)) { M->mode = FAILED; return fmi3Error; }
    M->next_beacon = M->time + M->real[BEACON_PERIOD];
    M->dirty = 1;
    M->mode = EVENT;
    return fmi3OK;
}

EXPORT fmi3Status fmi3Terminate(fmi3Instance c) { M->mode = TERMINATED; return fmi3OK; }

EXPORT fmi3Status fmi3Reset(fmi3Instance c) {
    start_values(M);
    M->mode = INSTANTIATED;
    return fmi3OK;
}

EXPORT fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                                 fmi3Float64 v[], size_t nv) {
    size_t k;
    (void)nv;
    evaluate(M);
    for (k = 0; k < n; k++) {
        if (vr[k] < N_REAL) v[k] = M->real[vr[k]];
        else if (vr[k] == 999) v[k] = M->time;
        else if (vr[k] == N_REAL || vr[k] == N_REAL + 1) {  /* the event indicators */
            double z[NZ];
            model_indicators(M, z);
            v[k] = z[vr[k] - N_REAL];
        } else { say(M, 1, "no Float64 %u", vr[k]); return fmi3Error; }
    }
    return fmi3OK;
}

EXPORT fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                                 const fmi3Float64 v[], size_t nv) {
    size_t k;
    (void)nv;
    for (k = 0; k < n; k++) {
        if (vr[k] >= N_REAL || !real_settable(M, vr[k])) {
            say(M, 1, "Float64 %u cannot be set now", vr[k]);
            return fmi3Error;
        }
        if (vr[k] == BANK_CMD && !isfinite(v[k])) {
            say(M, 1, "bankCmd = %g: not a finite number", v[k]);
            return fmi3Error;
        }
        M->real[vr[k]] = v[k];
    }
    M->dirty = 1;
    return fmi3OK;
}

/* Int32 value references: 100 + the model's Integer index */
EXPORT fmi3Status fmi3GetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                               fmi3Int32 v[], size_t nv) {
    size_t k;
    (void)nv;
    for (k = 0; k < n; k++) {
        if (vr[k] < 100 || vr[k] >= 100 + N_INT) { say(M, 1, "no Int32 %u", vr[k]); return fmi3Error; }
        v[k] = M->integer[vr[k] - 100];
    }
    return fmi3OK;
}

EXPORT fmi3Status fmi3EnterEventMode(fmi3Instance c) {
    EXPECT(M->mode == CONTINUOUS || M->mode == EVENT, "fmi3EnterEventMode");
    M->mode = EVENT;
    return fmi3OK;
}

EXPORT fmi3Status fmi3UpdateDiscreteStates(fmi3Instance c, fmi3Boolean *more,
                                           fmi3Boolean *terminate, fmi3Boolean *nominals,
                                           fmi3Boolean *values, fmi3Boolean *nextDefined,
                                           fmi3Float64 *next) {
    EXPECT(M->mode == EVENT, "fmi3UpdateDiscreteStates");
    *more = fmi3False;
    *nominals = fmi3False;
    *values = fmi3False;
    *terminate = model_event(M, next) ? fmi3True : fmi3False;
    *nextDefined = fmi3True;
    return fmi3OK;
}

EXPORT fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance c) {
    EXPECT(M->mode == EVENT, "fmi3EnterContinuousTimeMode");
    M->mode = CONTINUOUS;
    return fmi3OK;
}

EXPORT fmi3Status fmi3CompletedIntegratorStep(fmi3Instance c, fmi3Boolean noPrior,
                                              fmi3Boolean *enterEventMode,
                                              fmi3Boolean *terminate) {
    (void)noPrior;
    EXPECT(M->mode == CONTINUOUS, "fmi3CompletedIntegratorStep");
    *enterEventMode = fmi3False;
    *terminate = fmi3False;
    return fmi3OK;
}

EXPORT fmi3Status fmi3SetTime(fmi3Instance c, fmi3Float64 t) {
    M->time = t; M->dirty = 1; return fmi3OK;
}

EXPORT fmi3Status fmi3SetContinuousStates(fmi3Instance c, const fmi3Float64 x[], size_t nx) {
    EXPECT(nx == NX, "fmi3SetContinuousStates (nx != 6)");
    memcpy(M->real + X0, x, NX * sizeof(double));
    M->dirty = 1;
    return fmi3OK;
}

EXPORT fmi3Status fmi3GetContinuousStates(fmi3Instance c, fmi3Float64 x[], size_t nx) {
    EXPECT(nx == NX, "fmi3GetContinuousStates (nx != 6)");
    memcpy(x, M->real + X0, NX * sizeof(double));
    return fmi3OK;
}

EXPORT fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance c, fmi3Float64 dx[],
                                                    size_t nx) {
    EXPECT(nx == NX, "fmi3GetContinuousStateDerivatives (nx != 6)");
    evaluate(M);
    memcpy(dx, M->real + DX0, NX * sizeof(double));
    return fmi3OK;
}

EXPORT fmi3Status fmi3GetEventIndicators(fmi3Instance c, fmi3Float64 z[], size_t nz) {
    EXPECT(nz == NZ, "fmi3GetEventIndicators (nz != 2)");
    model_indicators(M, z);
    return fmi3OK;
}

EXPORT fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance c, fmi3Float64 x[],
                                                    size_t nx) {
    EXPECT(nx == NX, "fmi3GetNominalsOfContinuousStates (nx != 6)");
    memcpy(x, NOMINAL, sizeof NOMINAL);
    return fmi3OK;
}

EXPORT fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance c, size_t *n) {
    (void)c; *n = NZ; return fmi3OK;
}

EXPORT fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance c, size_t *n) {
    (void)c; *n = NX; return fmi3OK;
}

/* the other interfaces' functions: exported, refused */
#define STUB(name) EXPORT int name(void) { return fmi3Error; }
STUB(fmi3ActivateModelPartition)
STUB(fmi3DeserializeFMUState)
STUB(fmi3DoStep)
STUB(fmi3EnterConfigurationMode)
STUB(fmi3EnterStepMode)
STUB(fmi3EvaluateDiscreteStates)
STUB(fmi3ExitConfigurationMode)
STUB(fmi3FreeFMUState)
STUB(fmi3GetAdjointDerivative)
STUB(fmi3GetBinary)
STUB(fmi3GetBoolean)
STUB(fmi3GetClock)
STUB(fmi3GetDirectionalDerivative)
STUB(fmi3GetFMUState)
STUB(fmi3GetFloat32)
STUB(fmi3GetInt16)
STUB(fmi3GetInt64)
STUB(fmi3GetInt8)
STUB(fmi3GetIntervalDecimal)
STUB(fmi3GetIntervalFraction)
STUB(fmi3GetNumberOfVariableDependencies)
STUB(fmi3GetOutputDerivatives)
STUB(fmi3GetShiftDecimal)
STUB(fmi3GetShiftFraction)
STUB(fmi3GetString)
STUB(fmi3GetUInt16)
STUB(fmi3GetUInt32)
STUB(fmi3GetUInt64)
STUB(fmi3GetUInt8)
STUB(fmi3GetVariableDependencies)
STUB(fmi3InstantiateCoSimulation)
STUB(fmi3InstantiateScheduledExecution)
STUB(fmi3SerializeFMUState)
STUB(fmi3SerializedFMUStateSize)
STUB(fmi3SetBinary)
STUB(fmi3SetBoolean)
STUB(fmi3SetClock)
STUB(fmi3SetFMUState)
STUB(fmi3SetFloat32)
STUB(fmi3SetInt16)
STUB(fmi3SetInt32)
STUB(fmi3SetInt64)
STUB(fmi3SetInt8)
STUB(fmi3SetIntervalDecimal)
STUB(fmi3SetIntervalFraction)
STUB(fmi3SetShiftDecimal)
STUB(fmi3SetShiftFraction)
STUB(fmi3SetString)
STUB(fmi3SetUInt16)
STUB(fmi3SetUInt32)
STUB(fmi3SetUInt64)
STUB(fmi3SetUInt8)
