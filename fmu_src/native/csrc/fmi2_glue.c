/*
 * FMI 2.0 glue, shared by every model of fmu_src/native/csrc/ (compiled with the model's model.c
 * and model_vars.h; the logic common to FMI 2.0 and 3.0 is in instance.c): co-simulation,
 * and Model Exchange for a model with continuous states (N_STATES > 0).
 * Every function that takes an instance (fmi2FreeInstance aside: allowed in every state)
 * first checks the instance's mode against the modes the FMI 2.0 state tables allow it in:
 * the getters too (fmi2GetReal/Integer/Boolean/String, the status getters and Model
 * Exchange's getters of states, derivatives, event indicators and nominals: no get before
 * initialization), the setters and every mode transition. Then its arguments: NULL arrays,
 * each value reference against the variable table (its kind), a set against the variable's
 * causality and the mode (outputs and locals never; parameters until initialization ends;
 * in continuous-time mode continuous inputs only). A refused call returns fmi2Error with a
 * log message naming the call, the variable and the reason; a get of a Real output that is
 * not a number it may take returns fmi2Discard, logged.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "glue.h"

static const char *const KIND_NAME[] = {"Real", "Integer", "Boolean", "String"};

typedef struct {
    fmi2CallbackFunctions cb;
} Fmi2Env;

static void sink(Instance *inst, int status, const char *category, const char *message) {
    const fmi2CallbackFunctions *cb = &((Fmi2Env *)inst->env)->cb;
    if (cb->logger) cb->logger(cb->componentEnvironment, inst->name, (fmi2Status)status,
                               category, message);
}

#define INST(c) ((Instance *)(c))
#define CHECK_INSTANCE(c) do { if (!(c)) return fmi2Error; } while (0)
#define ALLOWED(c, FN, MASK) do { CHECK_INSTANCE(c); \
    if (!glue_allowed(INST(c), FN, MASK)) return fmi2Error; } while (0)

/* file:///a/b or file:/a/b -> /a/b (percent-decoded; on Windows file:///C:/a -> C:/a) */
static void path_from_uri(const char *uri, char *out, size_t n) {
    const char *p = uri;
    size_t j = 0;
    out[0] = 0;
    if (!uri) return;
    if (strncmp(p, "file://", 7) == 0) {
        p += 7;
        if (strncmp(p, "localhost/", 10) == 0) p += 9;
    } else if (strncmp(p, "file:", 5) == 0) {
        p += 5;
    }
#ifdef _WIN32
    /* file:///C:/a/b -> C:/a/b */
    if (p[0] == '/' && p[1] && p[2] == ':') p++;
#endif
    while (*p && j + 1 < n) {
        if (p[0] == '%' && p[1] && p[2]) {
            char hex[3];
            hex[0] = p[1]; hex[1] = p[2]; hex[2] = 0;
            out[j++] = (char)strtol(hex, NULL, 16);
            p += 3;
        } else {
            out[j++] = *p++;
        }
    }
    out[j] = 0;
}

FMI2_Export const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
FMI2_Export const char *fmi2GetVersion(void) { return fmi2Version; }

FMI2_Export fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n,
                                           const fmi2String categories[]) {
    (void)n; (void)categories;
    ALLOWED(c, "fmi2SetDebugLogging", M_ANY);
    INST(c)->logging = on;
    return fmi2OK;
}

FMI2_Export fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid,
                                          fmi2String resources, const fmi2CallbackFunctions *cb,
                                          fmi2Boolean visible, fmi2Boolean loggingOn) {
    Instance *inst;
    Fmi2Env *env;
    char dir[4096];
    (void)visible;
    if (!cb || !cb->logger) return NULL;
    if (!name) name = MODEL_IDENTIFIER;
    if (type != fmi2CoSimulation && (type != fmi2ModelExchange || N_STATES == 0)) {
        cb->logger(cb->componentEnvironment, name, fmi2Error, "logStatusError",
                   N_STATES == 0 ? "fmi2Instantiate: " MODEL_IDENTIFIER " supports "
                   "co-simulation only" : "fmi2Instantiate: unknown fmi2Type");
        return NULL;
    }
    if (!guid || strcmp(guid, MODEL_GUID) != 0) {
        cb->logger(cb->componentEnvironment, name, fmi2Error, "logStatusError",
                   "fmi2Instantiate: the GUID does not match this binary's (" MODEL_GUID
                   "): rebuild the FMU");
        return NULL;
    }
    env = (Fmi2Env *)calloc(1, sizeof(Fmi2Env));
    if (!env) return NULL;
    env->cb = *cb;
    path_from_uri(resources, dir, sizeof dir);
    inst = glue_new(name, dir, loggingOn, sink, env);
    if (!inst) free(env);
    else inst->me = type == fmi2ModelExchange;
    return inst;
}

FMI2_Export void fmi2FreeInstance(fmi2Component c) { glue_free(INST(c)); }

FMI2_Export fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolDefined, fmi2Real tol,
                                           fmi2Real startTime, fmi2Boolean stopDefined,
                                           fmi2Real stopTime) {
    Instance *inst = INST(c);
    (void)tolDefined; (void)tol; (void)stopDefined; (void)stopTime;
    ALLOWED(c, "fmi2SetupExperiment", M_INST);
    if (!isfinite(startTime)) {
        log_message(inst, ST_ERROR, "fmi2SetupExperiment: the start time must be finite");
        return fmi2Error;
    }
    inst->start_time = inst->time = startTime;
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    ALLOWED(c, "fmi2EnterInitializationMode", M_INST);
    INST(c)->mode = MODE_INIT;
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    ALLOWED(c, "fmi2ExitInitializationMode", M_INIT);
    return (fmi2Status)glue_exit_initialization(INST(c));
}

FMI2_Export fmi2Status fmi2Terminate(fmi2Component c) {
    ALLOWED(c, "fmi2Terminate", MASK_TERMINATE);
    INST(c)->mode = MODE_TERMINATED;
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2Reset(fmi2Component c) {
    ALLOWED(c, "fmi2Reset", M_ANY);
    glue_reset(INST(c));
    return fmi2OK;
}

/* ---- get / set --------------------------------------------------------------------- */

#define GET_BODY(FN, KIND, FIELD, CAST)                                                    \
    Instance *inst = INST(c);                                                              \
    size_t i;                                                                              \
    ALLOWED(c, FN, MASK_GET);                                                              \
    if (!glue_check_args(inst, FN, vr, n, value)) return fmi2Error;                        \
    for (i = 0; i < n; i++)                                                                \
        if (!glue_check_vr(inst, FN, vr[i], KIND, KIND_NAME[KIND])) return fmi2Error;      \
    glue_before_get(inst);                                                                 \
    if (KIND == K_REAL && glue_check_outputs(inst, FN, vr, n) != ST_OK) return fmi2Discard; \
    for (i = 0; i < n; i++) value[i] = CAST inst->FIELD[vr[i]];                            \
    return fmi2OK;

#define SET_CHECKS(FN, KIND)                                                               \
    Instance *inst = INST(c);                                                              \
    size_t i;                                                                              \
    ALLOWED(c, FN, KIND == K_REAL ? MASK_SET_REAL : MASK_SET_DISCRETE);                    \
    if (!glue_check_args(inst, FN, vr, n, value)) return fmi2Error;                        \
    for (i = 0; i < n; i++)                                                                \
        if (!glue_check_vr(inst, FN, vr[i], KIND, KIND_NAME[KIND]) ||                      \
            !glue_settable(inst, FN, vr[i])) return fmi2Error;

FMI2_Export fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                   fmi2Real value[]) {
    GET_BODY("fmi2GetReal", K_REAL, real, (fmi2Real))
}
FMI2_Export fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                      fmi2Integer value[]) {
    GET_BODY("fmi2GetInteger", K_INTEGER, integer, (fmi2Integer))
}
FMI2_Export fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                      fmi2Boolean value[]) {
    GET_BODY("fmi2GetBoolean", K_BOOLEAN, boolean, (fmi2Boolean))
}
FMI2_Export fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                     fmi2String value[]) {
    GET_BODY("fmi2GetString", K_STRING, string, (fmi2String))
}

FMI2_Export fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                   const fmi2Real value[]) {
    SET_CHECKS("fmi2SetReal", K_REAL)
    for (i = 0; i < n; i++) inst->real[vr[i]] = value[i];
    inst->dirty = 1;
    return fmi2OK;
}
FMI2_Export fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                      const fmi2Integer value[]) {
    SET_CHECKS("fmi2SetInteger", K_INTEGER)
    for (i = 0; i < n; i++) inst->integer[vr[i]] = value[i];
    inst->dirty = 1;
    return fmi2OK;
}
FMI2_Export fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                      const fmi2Boolean value[]) {
    SET_CHECKS("fmi2SetBoolean", K_BOOLEAN)
    for (i = 0; i < n; i++) inst->boolean[vr[i]] = value[i] ? 1 : 0;
    inst->dirty = 1;
    return fmi2OK;
}
FMI2_Export fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                     const fmi2String value[]) {
    SET_CHECKS("fmi2SetString", K_STRING)
    for (i = 0; i < n; i++)
        if (!glue_set_string(inst, "fmi2SetString", vr[i], value[i])) return fmi2Error;
    return fmi2OK;
}

/* ---- FMU state: get/set/free in memory; serialization refused ----------------------- */

FMI2_Export fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *out) {
    void *s;
    ALLOWED(c, "fmi2GetFMUstate", M_ANY);
    if (!out) {
        log_message(INST(c), ST_ERROR, "fmi2GetFMUstate: NULL state pointer");
        return fmi2Error;
    }
    s = glue_get_state(INST(c), "fmi2GetFMUstate", *out);
    if (!s) return fmi2Error;
    *out = s;
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) {
    CHECK_INSTANCE(c);
    return glue_set_state(INST(c), "fmi2SetFMUstate", state) ? fmi2OK : fmi2Error;
}

FMI2_Export fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state) {
    ALLOWED(c, "fmi2FreeFMUstate", M_ANY);
    if (state) { glue_free_state(*state); *state = NULL; }
    return fmi2OK;
}

static fmi2Status unsupported(fmi2Component c, const char *what) {
    CHECK_INSTANCE(c);
    log_message(INST(c), ST_ERROR, "%s is not supported by " MODEL_IDENTIFIER, what);
    return fmi2Error;
}

FMI2_Export fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n) {
    (void)s; (void)n;
    ALLOWED(c, "fmi2SerializedFMUstateSize", M_ANY);
    return unsupported(c, "fmi2SerializedFMUstateSize (canSerializeFMUstate is false)");
}
FMI2_Export fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[],
                                             size_t n) {
    (void)s; (void)b; (void)n;
    ALLOWED(c, "fmi2SerializeFMUstate", M_ANY);
    return unsupported(c, "fmi2SerializeFMUstate (canSerializeFMUstate is false)");
}
FMI2_Export fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n,
                                               fmi2FMUstate *s) {
    (void)s; (void)b; (void)n;
    ALLOWED(c, "fmi2DeSerializeFMUstate", M_ANY);
    return unsupported(c, "fmi2DeSerializeFMUstate (canSerializeFMUstate is false)");
}
FMI2_Export fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[],
                                                    size_t nu, const fmi2ValueReference z[],
                                                    size_t nz, const fmi2Real dv[],
                                                    fmi2Real dz[]) {
    (void)u; (void)nu; (void)z; (void)nz; (void)dv; (void)dz;
    ALLOWED(c, "fmi2GetDirectionalDerivative", MASK_GET);
    return unsupported(c, "fmi2GetDirectionalDerivative");
}
FMI2_Export fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                                   size_t n, const fmi2Integer order[],
                                                   const fmi2Real value[]) {
    (void)vr; (void)n; (void)order; (void)value;
    ALLOWED(c, "fmi2SetRealInputDerivatives", M_INST | M_INIT | M_STEP);
    return unsupported(c, "fmi2SetRealInputDerivatives");
}
FMI2_Export fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                                    size_t n, const fmi2Integer order[],
                                                    fmi2Real value[]) {
    (void)vr; (void)n; (void)order; (void)value;
    ALLOWED(c, "fmi2GetRealOutputDerivatives", M_STEP | M_FAILED | M_TERM | M_ERROR);
    return unsupported(c, "fmi2GetRealOutputDerivatives");
}

/* ---- stepping ---------------------------------------------------------------------- */

FMI2_Export fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h,
                                  fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    (void)noSetFMUStatePriorToCurrentPoint;
    CHECK_INSTANCE(c);
    return (fmi2Status)glue_do_step(INST(c), "fmi2DoStep", t, h);
}

FMI2_Export fmi2Status fmi2CancelStep(fmi2Component c) {
    ALLOWED(c, "fmi2CancelStep (no step is ever in progress: steps are synchronous)", 0u);
    return fmi2Error;
}

#define MASK_STATUS (M_STEP | M_FAILED | M_TERM)
/* status information this FMU cannot give: fmi2Discard (FMI 2.0, 2.1.3: "fmi2Discard is
   returned also if the slave is not able to return the required status information"),
   not fmi2Error, which would end the instance */
static fmi2Status no_status(fmi2Component c, const char *what) {
    log_message(INST(c), ST_DISCARD, "%s is not available from " MODEL_IDENTIFIER, what);
    return fmi2Discard;
}
FMI2_Export fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    (void)s; (void)value;
    ALLOWED(c, "fmi2GetStatus", MASK_STATUS);
    return no_status(c, "fmi2GetStatus");
}
FMI2_Export fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    ALLOWED(c, "fmi2GetRealStatus", MASK_STATUS);
    if (s == fmi2LastSuccessfulTime && value) { *value = INST(c)->time; return fmi2OK; }
    return no_status(c, "fmi2GetRealStatus of this kind");
}
FMI2_Export fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s,
                                            fmi2Integer *value) {
    (void)s; (void)value;
    ALLOWED(c, "fmi2GetIntegerStatus", MASK_STATUS);
    return no_status(c, "fmi2GetIntegerStatus");
}
FMI2_Export fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s,
                                            fmi2Boolean *value) {
    (void)s; (void)value;
    ALLOWED(c, "fmi2GetBooleanStatus", MASK_STATUS);
    return no_status(c, "fmi2GetBooleanStatus");
}
FMI2_Export fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s,
                                           fmi2String *value) {
    (void)s; (void)value;
    ALLOWED(c, "fmi2GetStringStatus", MASK_STATUS);
    return no_status(c, "fmi2GetStringStatus");
}

/* ---- Model Exchange ---------------------------------------------------------------- */

#if N_STATES > 0
#define ME_CALL(FN, MASK, CALL) do { ALLOWED(c, FN, MASK); return (fmi2Status)(CALL); } while (0)
#else
#define ME_CALL(FN, MASK, CALL) do { ALLOWED(c, FN, MASK); \
    return unsupported(c, FN " (a co-simulation FMU)"); } while (0)
#endif

FMI2_Export fmi2Status fmi2EnterEventMode(fmi2Component c) {
    ALLOWED(c, "fmi2EnterEventMode", M_EVENT | M_CONT);
    INST(c)->mode = MODE_EVENT;
    return fmi2OK;
}
FMI2_Export fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *info) {
    int terminate = 0, status;
    ALLOWED(c, "fmi2NewDiscreteStates", M_EVENT);
    if (!info) {
        log_message(INST(c), ST_ERROR, "fmi2NewDiscreteStates: NULL fmi2EventInfo");
        return fmi2Error;
    }
#if N_STATES > 0
    status = glue_me_update(INST(c), "fmi2NewDiscreteStates", &terminate);
#else
    status = ST_OK;
#endif
    info->newDiscreteStatesNeeded = fmi2False;
    info->terminateSimulation = terminate ? fmi2True : fmi2False;
    info->nominalsOfContinuousStatesChanged = fmi2False;
    info->valuesOfContinuousStatesChanged = fmi2False;
    info->nextEventTimeDefined = fmi2False;
    info->nextEventTime = 0.0;
    return (fmi2Status)status;
}
FMI2_Export fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) {
    ALLOWED(c, "fmi2EnterContinuousTimeMode", M_EVENT);
    INST(c)->mode = MODE_CONT;
    return fmi2OK;
}
FMI2_Export fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean noSet,
                                                   fmi2Boolean *enterEventMode,
                                                   fmi2Boolean *terminateSimulation) {
    (void)noSet;
    ALLOWED(c, "fmi2CompletedIntegratorStep", M_CONT);
    if (!enterEventMode || !terminateSimulation) {
        log_message(INST(c), ST_ERROR, "fmi2CompletedIntegratorStep: NULL argument");
        return fmi2Error;
    }
    *enterEventMode = fmi2False; /* the events are state events: the event indicators */
    *terminateSimulation = fmi2False;
    return fmi2OK;
}
FMI2_Export fmi2Status fmi2SetTime(fmi2Component c, fmi2Real t) {
    ME_CALL("fmi2SetTime", M_EVENT | M_CONT, glue_me_set_time(INST(c), "fmi2SetTime", t));
}
FMI2_Export fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t n) {
    ME_CALL("fmi2SetContinuousStates", M_CONT,
            glue_me_states(INST(c), "fmi2SetContinuousStates", (double *)x, n, 1));
}
FMI2_Export fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real dx[], size_t n) {
    ME_CALL("fmi2GetDerivatives", M_EVENT | M_CONT | M_TERM | M_ERROR,
            glue_me_derivatives(INST(c), "fmi2GetDerivatives", dx, n));
}
FMI2_Export fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real z[], size_t n) {
    ME_CALL("fmi2GetEventIndicators", MASK_ME_STATES,
            glue_me_event_indicators(INST(c), "fmi2GetEventIndicators", z, n));
}
FMI2_Export fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t n) {
    ME_CALL("fmi2GetContinuousStates", MASK_ME_STATES,
            glue_me_states(INST(c), "fmi2GetContinuousStates", x, n, 0));
}
FMI2_Export fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x[],
                                                         size_t n) {
    ME_CALL("fmi2GetNominalsOfContinuousStates", M_INST | M_EVENT | M_CONT | M_TERM | M_ERROR,
            glue_me_nominals(INST(c), "fmi2GetNominalsOfContinuousStates", x, n));
}
