/*
 * FMI 3.0 glue, shared by every model of fmu_src/native/csrc/ (the same models and instance logic
 * as fmi2_glue.c): co-simulation, and Model Exchange for a model with continuous states
 * (N_STATES > 0). Real = Float64, Integer = Int32; the independent variable `time` has value
 * reference VR_TIME. Co-simulation has no event mode, no intermediate update, no clocks;
 * every function the FMU does not support returns fmi3Error, in every mode, with a message
 * saying so. Every other function that takes an instance (fmi3FreeInstance aside) is checked
 * against the modes the FMI 3.0 state machine allows it in, the getters of every type
 * included (no get before initialization), then its arguments against the variable table,
 * as in fmi2_glue.c.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"
#include "glue.h"

static const char *const KIND_NAME[] = {"Float64", "Int32", "Boolean", "String"};

typedef struct {
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback log;
} Fmi3Env;

static void sink(Instance *inst, int status, const char *category, const char *message) {
    Fmi3Env *e = (Fmi3Env *)inst->env;
    (void)category;
    if (e->log) e->log(e->env, (fmi3Status)status, category, message);
}

#define INST(c) ((Instance *)(c))
#define CHECK_INSTANCE(c) do { if (!(c)) return fmi3Error; } while (0)
#define ALLOWED(c, FN, MASK) do { CHECK_INSTANCE(c); \
    if (!glue_allowed(INST(c), FN, MASK)) return fmi3Error; } while (0)

static fmi3Status unsupported(fmi3Instance c, const char *what) {
    CHECK_INSTANCE(c);
    log_message(INST(c), ST_ERROR, "%s is not supported by " MODEL_IDENTIFIER
                " (FMI 3.0 %s)", what, N_STATES > 0 ? "co-simulation without event mode, "
                "and Model Exchange" : "co-simulation without event mode");
    return fmi3Error;
}

FMI3_Export const char *fmi3GetVersion(void) { return fmi3Version; }

FMI3_Export fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean on, size_t n,
                                           const fmi3String categories[]) {
    (void)n; (void)categories;
    ALLOWED(c, "fmi3SetDebugLogging", M_ANY);
    INST(c)->logging = on;
    return fmi3OK;
}

FMI3_Export fmi3Instance fmi3InstantiateModelExchange(fmi3String name, fmi3String token,
                                                      fmi3String resourcePath,
                                                      fmi3Boolean visible, fmi3Boolean loggingOn,
                                                      fmi3InstanceEnvironment env,
                                                      fmi3LogMessageCallback log) {
    Fmi3Env *e;
    Instance *inst;
    (void)visible;
    if (!log) return NULL;
    if (N_STATES == 0) {
        log(env, fmi3Error, "logStatusError", "fmi3InstantiateModelExchange: "
            MODEL_IDENTIFIER " supports co-simulation only");
        return NULL;
    }
    if (!token || strcmp(token, MODEL_GUID) != 0) {
        log(env, fmi3Error, "logStatusError", "fmi3InstantiateModelExchange: the "
            "instantiation token does not match this binary's (" MODEL_GUID "): rebuild the FMU");
        return NULL;
    }
    e = (Fmi3Env *)calloc(1, sizeof(Fmi3Env));
    if (!e) return NULL;
    e->env = env;
    e->log = log;
    inst = glue_new(name, resourcePath, loggingOn, sink, e);
    if (!inst) free(e);
    else inst->me = 1;
    return inst;
}

FMI3_Export fmi3Instance fmi3InstantiateCoSimulation(
    fmi3String name, fmi3String token, fmi3String resourcePath, fmi3Boolean visible,
    fmi3Boolean loggingOn, fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
    const fmi3ValueReference requiredIntermediateVariables[],
    size_t nRequiredIntermediateVariables, fmi3InstanceEnvironment env,
    fmi3LogMessageCallback log, fmi3IntermediateUpdateCallback intermediateUpdate) {
    Fmi3Env *e;
    Instance *inst;
    (void)visible; (void)earlyReturnAllowed; (void)requiredIntermediateVariables;
    (void)intermediateUpdate;
    if (!log) return NULL;
    if (eventModeUsed) {
        log(env, fmi3Error, "logStatusError", "fmi3InstantiateCoSimulation: "
            MODEL_IDENTIFIER " has no event mode (hasEventMode is false)");
        return NULL;
    }
    if (nRequiredIntermediateVariables > 0) {
        log(env, fmi3Error, "logStatusError", "fmi3InstantiateCoSimulation: "
            MODEL_IDENTIFIER " provides no intermediate update");
        return NULL;
    }
    if (!token || strcmp(token, MODEL_GUID) != 0) {
        log(env, fmi3Error, "logStatusError", "fmi3InstantiateCoSimulation: the "
            "instantiation token does not match this binary's (" MODEL_GUID "): rebuild the FMU");
        return NULL;
    }
    e = (Fmi3Env *)calloc(1, sizeof(Fmi3Env));
    if (!e) return NULL;
    e->env = env;
    e->log = log;
    inst = glue_new(name, resourcePath, loggingOn, sink, e);
    if (!inst) free(e);
    return inst;
}

FMI3_Export fmi3Instance fmi3InstantiateScheduledExecution(
    fmi3String name, fmi3String token, fmi3String resourcePath, fmi3Boolean visible,
    fmi3Boolean loggingOn, fmi3InstanceEnvironment env, fmi3LogMessageCallback log,
    fmi3ClockUpdateCallback clockUpdate, fmi3LockPreemptionCallback lockPreemption,
    fmi3UnlockPreemptionCallback unlockPreemption) {
    (void)name; (void)token; (void)resourcePath; (void)visible; (void)loggingOn;
    (void)clockUpdate; (void)lockPreemption; (void)unlockPreemption;
    if (log) log(env, fmi3Error, "logStatusError", "fmi3InstantiateScheduledExecution: "
                 MODEL_IDENTIFIER " supports co-simulation only");
    return NULL;
}

FMI3_Export void fmi3FreeInstance(fmi3Instance c) { glue_free(INST(c)); }

FMI3_Export fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean tolDefined,
                                                   fmi3Float64 tol, fmi3Float64 startTime,
                                                   fmi3Boolean stopDefined,
                                                   fmi3Float64 stopTime) {
    Instance *inst = INST(c);
    (void)tolDefined; (void)tol; (void)stopDefined; (void)stopTime;
    ALLOWED(c, "fmi3EnterInitializationMode", M_INST);
    if (!isfinite(startTime)) {
        log_message(inst, ST_ERROR, "fmi3EnterInitializationMode: the start time must be finite");
        return fmi3Error;
    }
    inst->start_time = inst->time = startTime;
    inst->mode = MODE_INIT;
    return fmi3OK;
}

FMI3_Export fmi3Status fmi3ExitInitializationMode(fmi3Instance c) {
    ALLOWED(c, "fmi3ExitInitializationMode", M_INIT);
    return (fmi3Status)glue_exit_initialization(INST(c));
}

FMI3_Export fmi3Status fmi3EnterEventMode(fmi3Instance c) {
    ALLOWED(c, "fmi3EnterEventMode", M_CONT);
    INST(c)->mode = MODE_EVENT;
    return fmi3OK;
}

FMI3_Export fmi3Status fmi3Terminate(fmi3Instance c) {
    ALLOWED(c, "fmi3Terminate", MASK_TERMINATE);
    INST(c)->mode = MODE_TERMINATED;
    return fmi3OK;
}

FMI3_Export fmi3Status fmi3Reset(fmi3Instance c) {
    ALLOWED(c, "fmi3Reset", M_ANY);
    glue_reset(INST(c));
    return fmi3OK;
}

/* ---- get / set --------------------------------------------------------------------- */

static int check_count(Instance *inst, const char *fn, size_t nvr, size_t nv) {
    if (nvr != nv) {
        log_message(inst, ST_ERROR, "%s: %u value references but %u values (all variables "
                    "are scalars)", fn, (unsigned)nvr, (unsigned)nv);
        return 0;
    }
    return 1;
}

#define GET_BODY(FN, KIND, FIELD, CAST)                                                    \
    Instance *inst = INST(c);                                                              \
    size_t i;                                                                              \
    ALLOWED(c, FN, MASK_GET);                                                              \
    if (!glue_check_args(inst, FN, vr, nvr, value) || !check_count(inst, FN, nvr, nv))    \
        return fmi3Error;                                                                  \
    for (i = 0; i < nvr; i++)                                                              \
        if (!(KIND == K_REAL && vr[i] == VR_TIME) &&                                       \
            !glue_check_vr(inst, FN, vr[i], KIND, KIND_NAME[KIND])) return fmi3Error;      \
    glue_before_get(inst);                                                                 \
    if (KIND == K_REAL) {                                                                  \
        for (i = 0; i < nvr; i++)                                                          \
            if (vr[i] != VR_TIME && glue_check_outputs(inst, FN, vr + i, 1) != ST_OK)      \
                return fmi3Discard;                                                        \
    }                                                                                      \
    for (i = 0; i < nvr; i++) value[i] = CAST inst->FIELD[vr[i] == VR_TIME ? 0 : vr[i]];   \
    GET_TIME_FIX                                                                           \
    return fmi3OK;

#define SET_CHECKS(FN, KIND)                                                               \
    Instance *inst = INST(c);                                                              \
    size_t i;                                                                              \
    ALLOWED(c, FN, KIND == K_REAL ? MASK_SET_REAL : MASK_SET_DISCRETE);                    \
    if (!glue_check_args(inst, FN, vr, nvr, value) || !check_count(inst, FN, nvr, nv))    \
        return fmi3Error;                                                                  \
    for (i = 0; i < nvr; i++) {                                                            \
        if (KIND == K_REAL && vr[i] == VR_TIME) {                                          \
            log_message(inst, ST_ERROR, "%s: time is the independent variable, it cannot " \
                        "be set", FN);                                                     \
            return fmi3Error;                                                              \
        }                                                                                  \
        if (!glue_check_vr(inst, FN, vr[i], KIND, KIND_NAME[KIND]) ||                      \
            !glue_settable(inst, FN, vr[i])) return fmi3Error;                             \
    }

#define GET_TIME_FIX for (i = 0; i < nvr; i++) if (vr[i] == VR_TIME) value[i] = inst->time;
FMI3_Export fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                                      fmi3Float64 value[], size_t nv) {
    GET_BODY("fmi3GetFloat64", K_REAL, real, (fmi3Float64))
}
#undef GET_TIME_FIX
#define GET_TIME_FIX
FMI3_Export fmi3Status fmi3GetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                                    fmi3Int32 value[], size_t nv) {
    GET_BODY("fmi3GetInt32", K_INTEGER, integer, (fmi3Int32))
}
FMI3_Export fmi3Status fmi3GetBoolean(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                                      fmi3Boolean value[], size_t nv) {
    GET_BODY("fmi3GetBoolean", K_BOOLEAN, boolean, (fmi3Boolean))
}
FMI3_Export fmi3Status fmi3GetString(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                                     fmi3String value[], size_t nv) {
    GET_BODY("fmi3GetString", K_STRING, string, (fmi3String))
}

FMI3_Export fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                                      const fmi3Float64 value[], size_t nv) {
    SET_CHECKS("fmi3SetFloat64", K_REAL)
    for (i = 0; i < nvr; i++) inst->real[vr[i]] = value[i];
    inst->dirty = 1;
    return fmi3OK;
}
FMI3_Export fmi3Status fmi3SetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                                    const fmi3Int32 value[], size_t nv) {
    SET_CHECKS("fmi3SetInt32", K_INTEGER)
    for (i = 0; i < nvr; i++) inst->integer[vr[i]] = value[i];
    inst->dirty = 1;
    return fmi3OK;
}
FMI3_Export fmi3Status fmi3SetBoolean(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                                      const fmi3Boolean value[], size_t nv) {
    SET_CHECKS("fmi3SetBoolean", K_BOOLEAN)
    for (i = 0; i < nvr; i++) inst->boolean[vr[i]] = value[i] ? 1 : 0;
    inst->dirty = 1;
    return fmi3OK;
}
FMI3_Export fmi3Status fmi3SetString(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                                     const fmi3String value[], size_t nv) {
    SET_CHECKS("fmi3SetString", K_STRING)
    for (i = 0; i < nvr; i++)
        if (!glue_set_string(inst, "fmi3SetString", vr[i], value[i])) return fmi3Error;
    return fmi3OK;
}

/* types this model does not use: every value reference is unknown for them */
#define CONST_MASK(k) (sizeof(k) > 1 ? MASK_SET_DISCRETE : MASK_GET)
#define NO_SUCH_TYPE(NAME, CTYPE, CONST)                                                   \
    FMI3_Export fmi3Status NAME(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, \
                                CONST CTYPE value[], size_t nv) {                          \
        (void)value; (void)nv;                                                             \
        ALLOWED(c, #NAME, CONST_MASK(#CONST));                                             \
        if (nvr == 0) return fmi3OK;                                                       \
        log_message(INST(c), ST_ERROR, #NAME ": no variable of this type with value "      \
                    "reference %u", vr ? (unsigned)vr[0] : 0u);                            \
        return fmi3Error;                                                                  \
    }
NO_SUCH_TYPE(fmi3GetFloat32, fmi3Float32, )
NO_SUCH_TYPE(fmi3GetInt8, fmi3Int8, )
NO_SUCH_TYPE(fmi3GetUInt8, fmi3UInt8, )
NO_SUCH_TYPE(fmi3GetInt16, fmi3Int16, )
NO_SUCH_TYPE(fmi3GetUInt16, fmi3UInt16, )
NO_SUCH_TYPE(fmi3GetUInt32, fmi3UInt32, )
NO_SUCH_TYPE(fmi3GetInt64, fmi3Int64, )
NO_SUCH_TYPE(fmi3GetUInt64, fmi3UInt64, )
NO_SUCH_TYPE(fmi3SetFloat32, fmi3Float32, const)
NO_SUCH_TYPE(fmi3SetInt8, fmi3Int8, const)
NO_SUCH_TYPE(fmi3SetUInt8, fmi3UInt8, const)
NO_SUCH_TYPE(fmi3SetInt16, fmi3Int16, const)
NO_SUCH_TYPE(fmi3SetUInt16, fmi3UInt16, const)
NO_SUCH_TYPE(fmi3SetUInt32, fmi3UInt32, const)
NO_SUCH_TYPE(fmi3SetInt64, fmi3Int64, const)
NO_SUCH_TYPE(fmi3SetUInt64, fmi3UInt64, const)

FMI3_Export fmi3Status fmi3GetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                                     size_t sizes[], fmi3Binary value[], size_t nv) {
    (void)vr; (void)sizes; (void)value; (void)nv;
    ALLOWED(c, "fmi3GetBinary", MASK_GET);
    if (nvr == 0) return fmi3OK;
    return unsupported(c, "fmi3GetBinary (no Binary variables)");
}
FMI3_Export fmi3Status fmi3SetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                                     const size_t sizes[], const fmi3Binary value[], size_t nv) {
    (void)vr; (void)sizes; (void)value; (void)nv;
    ALLOWED(c, "fmi3SetBinary", MASK_SET_DISCRETE);
    if (nvr == 0) return fmi3OK;
    return unsupported(c, "fmi3SetBinary (no Binary variables)");
}
FMI3_Export fmi3Status fmi3GetClock(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                                    fmi3Clock value[]) {
    (void)vr; (void)nvr; (void)value;
    return unsupported(c, "fmi3GetClock");
}
FMI3_Export fmi3Status fmi3SetClock(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                                    const fmi3Clock value[]) {
    (void)vr; (void)nvr; (void)value;
    return unsupported(c, "fmi3SetClock");
}

FMI3_Export fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance c, fmi3ValueReference vr,
                                                           size_t *n) {
    (void)vr; (void)n;
    return unsupported(c, "fmi3GetNumberOfVariableDependencies (see ModelStructure)");
}
FMI3_Export fmi3Status fmi3GetVariableDependencies(fmi3Instance c, fmi3ValueReference dependent,
                                                   size_t elementIndicesOfDependent[],
                                                   fmi3ValueReference independents[],
                                                   size_t elementIndicesOfIndependents[],
                                                   fmi3DependencyKind dependencyKinds[],
                                                   size_t n) {
    (void)dependent; (void)elementIndicesOfDependent; (void)independents;
    (void)elementIndicesOfIndependents; (void)dependencyKinds; (void)n;
    return unsupported(c, "fmi3GetVariableDependencies (see ModelStructure)");
}

/* ---- FMU state --------------------------------------------------------------------- */

FMI3_Export fmi3Status fmi3GetFMUState(fmi3Instance c, fmi3FMUState *out) {
    void *s;
    ALLOWED(c, "fmi3GetFMUState", M_ANY);
    if (!out) {
        log_message(INST(c), ST_ERROR, "fmi3GetFMUState: NULL state pointer");
        return fmi3Error;
    }
    s = glue_get_state(INST(c), "fmi3GetFMUState", *out);
    if (!s) return fmi3Error;
    *out = s;
    return fmi3OK;
}
FMI3_Export fmi3Status fmi3SetFMUState(fmi3Instance c, fmi3FMUState state) {
    CHECK_INSTANCE(c);
    return glue_set_state(INST(c), "fmi3SetFMUState", state) ? fmi3OK : fmi3Error;
}
FMI3_Export fmi3Status fmi3FreeFMUState(fmi3Instance c, fmi3FMUState *state) {
    ALLOWED(c, "fmi3FreeFMUState", M_ANY);
    if (state) { glue_free_state(*state); *state = NULL; }
    return fmi3OK;
}
FMI3_Export fmi3Status fmi3SerializedFMUStateSize(fmi3Instance c, fmi3FMUState s, size_t *n) {
    (void)s; (void)n;
    return unsupported(c, "fmi3SerializedFMUStateSize (canSerializeFMUState is false)");
}
FMI3_Export fmi3Status fmi3SerializeFMUState(fmi3Instance c, fmi3FMUState s, fmi3Byte b[],
                                             size_t n) {
    (void)s; (void)b; (void)n;
    return unsupported(c, "fmi3SerializeFMUState (canSerializeFMUState is false)");
}
FMI3_Export fmi3Status fmi3DeserializeFMUState(fmi3Instance c, const fmi3Byte b[], size_t n,
                                               fmi3FMUState *s) {
    (void)b; (void)n; (void)s;
    return unsupported(c, "fmi3DeserializeFMUState (canSerializeFMUState is false)");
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
    return unsupported(c, "fmi3EnterConfigurationMode (no structural parameters)");
}
FMI3_Export fmi3Status fmi3ExitConfigurationMode(fmi3Instance c) {
    return unsupported(c, "fmi3ExitConfigurationMode (no structural parameters)");
}
FMI3_Export fmi3Status fmi3GetIntervalDecimal(fmi3Instance c, const fmi3ValueReference vr[],
                                              size_t n, fmi3Float64 iv[],
                                              fmi3IntervalQualifier q[]) {
    (void)vr; (void)n; (void)iv; (void)q;
    return unsupported(c, "fmi3GetIntervalDecimal");
}
FMI3_Export fmi3Status fmi3GetIntervalFraction(fmi3Instance c, const fmi3ValueReference vr[],
                                               size_t n, fmi3UInt64 cnt[], fmi3UInt64 res[],
                                               fmi3IntervalQualifier q[]) {
    (void)vr; (void)n; (void)cnt; (void)res; (void)q;
    return unsupported(c, "fmi3GetIntervalFraction");
}
FMI3_Export fmi3Status fmi3GetShiftDecimal(fmi3Instance c, const fmi3ValueReference vr[],
                                           size_t n, fmi3Float64 shifts[]) {
    (void)vr; (void)n; (void)shifts;
    return unsupported(c, "fmi3GetShiftDecimal");
}
FMI3_Export fmi3Status fmi3GetShiftFraction(fmi3Instance c, const fmi3ValueReference vr[],
                                            size_t n, fmi3UInt64 cnt[], fmi3UInt64 res[]) {
    (void)vr; (void)n; (void)cnt; (void)res;
    return unsupported(c, "fmi3GetShiftFraction");
}
FMI3_Export fmi3Status fmi3SetIntervalDecimal(fmi3Instance c, const fmi3ValueReference vr[],
                                              size_t n, const fmi3Float64 iv[]) {
    (void)vr; (void)n; (void)iv;
    return unsupported(c, "fmi3SetIntervalDecimal");
}
FMI3_Export fmi3Status fmi3SetIntervalFraction(fmi3Instance c, const fmi3ValueReference vr[],
                                               size_t n, const fmi3UInt64 cnt[],
                                               const fmi3UInt64 res[]) {
    (void)vr; (void)n; (void)cnt; (void)res;
    return unsupported(c, "fmi3SetIntervalFraction");
}
FMI3_Export fmi3Status fmi3SetShiftDecimal(fmi3Instance c, const fmi3ValueReference vr[],
                                           size_t n, const fmi3Float64 shifts[]) {
    (void)vr; (void)n; (void)shifts;
    return unsupported(c, "fmi3SetShiftDecimal");
}
FMI3_Export fmi3Status fmi3SetShiftFraction(fmi3Instance c, const fmi3ValueReference vr[],
                                            size_t n, const fmi3UInt64 cnt[],
                                            const fmi3UInt64 res[]) {
    (void)vr; (void)n; (void)cnt; (void)res;
    return unsupported(c, "fmi3SetShiftFraction");
}
FMI3_Export fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance c) {
    return unsupported(c, "fmi3EvaluateDiscreteStates");
}
FMI3_Export fmi3Status fmi3UpdateDiscreteStates(fmi3Instance c, fmi3Boolean *needUpdate,
                                                fmi3Boolean *terminate,
                                                fmi3Boolean *nominalsChanged,
                                                fmi3Boolean *valuesChanged,
                                                fmi3Boolean *nextTimeDefined,
                                                fmi3Float64 *nextTime) {
    int term = 0, status;
    ALLOWED(c, "fmi3UpdateDiscreteStates", M_EVENT);
    if (!needUpdate || !terminate || !nominalsChanged || !valuesChanged || !nextTimeDefined
        || !nextTime) {
        log_message(INST(c), ST_ERROR, "fmi3UpdateDiscreteStates: NULL argument");
        return fmi3Error;
    }
#if N_STATES > 0
    status = glue_me_update(INST(c), "fmi3UpdateDiscreteStates", &term);
#else
    status = ST_OK;
#endif
    *needUpdate = fmi3False;
    *terminate = term ? fmi3True : fmi3False;
    *nominalsChanged = fmi3False;
    *valuesChanged = fmi3False;
    *nextTimeDefined = fmi3False;
    *nextTime = 0.0;
    return (fmi3Status)status;
}

/* model exchange */
#if N_STATES > 0
#define ME_CALL(FN, MASK, CALL) do { ALLOWED(c, FN, MASK); return (fmi3Status)(CALL); } while (0)
#else
#define ME_CALL(FN, MASK, CALL) do { ALLOWED(c, FN, MASK); return unsupported(c, FN); } while (0)
#endif
FMI3_Export fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance c) {
    ALLOWED(c, "fmi3EnterContinuousTimeMode", M_EVENT);
    INST(c)->mode = MODE_CONT;
    return fmi3OK;
}
FMI3_Export fmi3Status fmi3CompletedIntegratorStep(fmi3Instance c, fmi3Boolean noSet,
                                                   fmi3Boolean *enter, fmi3Boolean *term) {
    (void)noSet;
    ALLOWED(c, "fmi3CompletedIntegratorStep", M_CONT);
    if (!enter || !term) {
        log_message(INST(c), ST_ERROR, "fmi3CompletedIntegratorStep: NULL argument");
        return fmi3Error;
    }
    *enter = fmi3False; /* the events are state events: the event indicators */
    *term = fmi3False;
    return fmi3OK;
}
FMI3_Export fmi3Status fmi3SetTime(fmi3Instance c, fmi3Float64 t) {
    ME_CALL("fmi3SetTime", M_EVENT | M_CONT, glue_me_set_time(INST(c), "fmi3SetTime", t));
}
FMI3_Export fmi3Status fmi3SetContinuousStates(fmi3Instance c, const fmi3Float64 x[], size_t n) {
    ME_CALL("fmi3SetContinuousStates", M_CONT,
            glue_me_states(INST(c), "fmi3SetContinuousStates", (double *)x, n, 1));
}
FMI3_Export fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance c, fmi3Float64 d[],
                                                         size_t n) {
    ME_CALL("fmi3GetContinuousStateDerivatives", MASK_ME_STATES,
            glue_me_derivatives(INST(c), "fmi3GetContinuousStateDerivatives", d, n));
}
FMI3_Export fmi3Status fmi3GetEventIndicators(fmi3Instance c, fmi3Float64 z[], size_t n) {
    ME_CALL("fmi3GetEventIndicators", MASK_ME_STATES,
            glue_me_event_indicators(INST(c), "fmi3GetEventIndicators", z, n));
}
FMI3_Export fmi3Status fmi3GetContinuousStates(fmi3Instance c, fmi3Float64 x[], size_t n) {
    ME_CALL("fmi3GetContinuousStates", MASK_ME_STATES,
            glue_me_states(INST(c), "fmi3GetContinuousStates", x, n, 0));
}
FMI3_Export fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance c, fmi3Float64 x[],
                                                         size_t n) {
    ME_CALL("fmi3GetNominalsOfContinuousStates", M_INST | MASK_ME_STATES,
            glue_me_nominals(INST(c), "fmi3GetNominalsOfContinuousStates", x, n));
}
FMI3_Export fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance c, size_t *n) {
    ALLOWED(c, "fmi3GetNumberOfEventIndicators", M_ANY);
    if (n) *n = N_EVENT_INDICATORS;
    return fmi3OK;
}
FMI3_Export fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance c, size_t *n) {
    ALLOWED(c, "fmi3GetNumberOfContinuousStates", M_ANY);
    if (n) *n = N_STATES;
    return fmi3OK;
}

/* co-simulation */
FMI3_Export fmi3Status fmi3EnterStepMode(fmi3Instance c) {
    return unsupported(c, "fmi3EnterStepMode (no event mode: step mode follows initialization)");
}
FMI3_Export fmi3Status fmi3GetOutputDerivatives(fmi3Instance c, const fmi3ValueReference vr[],
                                                size_t nvr, const fmi3Int32 orders[],
                                                fmi3Float64 values[], size_t nv) {
    (void)vr; (void)nvr; (void)orders; (void)values; (void)nv;
    return unsupported(c, "fmi3GetOutputDerivatives");
}

FMI3_Export fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 t, fmi3Float64 h,
                                  fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                  fmi3Boolean *eventHandlingNeeded,
                                  fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn,
                                  fmi3Float64 *lastSuccessfulTime) {
    int status;
    (void)noSetFMUStatePriorToCurrentPoint;
    CHECK_INSTANCE(c);
    status = glue_do_step(INST(c), "fmi3DoStep", t, h);
    if (eventHandlingNeeded) *eventHandlingNeeded = fmi3False;
    if (terminateSimulation) *terminateSimulation = fmi3False;

    if (earlyReturn) *earlyReturn = fmi3False;
    if (lastSuccessfulTime) *lastSuccessfulTime = INST(c)->time;
    return (fmi3Status)status;
}

FMI3_Export fmi3Status fmi3ActivateModelPartition(fmi3Instance c, fmi3ValueReference clock,
                                                  fmi3Float64 t) {
    (void)clock; (void)t;
    return unsupported(c, "fmi3ActivateModelPartition");
}
