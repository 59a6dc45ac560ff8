/*
 * FMI 2.0 co-simulation glue, shared by every model of fmu_src/csrc/ (compiled with the
 * model's model.c and model_vars.h; the logic common to FMI 2.0 and 3.0 is in instance.c).
 * Every call is checked against the instance's mode and the variable table; a refused call
 * returns fmi2Error with a log message naming the call, the variable and the reason.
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
    CHECK_INSTANCE(c);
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
    if (type != fmi2CoSimulation) {
        cb->logger(cb->componentEnvironment, name, fmi2Error, "logStatusError",
                   "fmi2Instantiate: " MODEL_IDENTIFIER " supports co-simulation only");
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
    return inst;
}

FMI2_Export void fmi2FreeInstance(fmi2Component c) { glue_free(INST(c)); }

FMI2_Export fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolDefined, fmi2Real tol,
                                           fmi2Real startTime, fmi2Boolean stopDefined,
                                           fmi2Real stopTime) {
    Instance *inst = INST(c);
    (void)tolDefined; (void)tol; (void)stopDefined; (void)stopTime;
    CHECK_INSTANCE(c);
    if (!glue_allowed(inst, "fmi2SetupExperiment", MODE_BIT(MODE_INSTANTIATED))) return fmi2Error;
    if (!isfinite(startTime)) {
        log_message(inst, ST_ERROR, "fmi2SetupExperiment: the start time must be finite");
        return fmi2Error;
    }
    inst->start_time = inst->time = startTime;
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    CHECK_INSTANCE(c);
    if (!glue_allowed(INST(c), "fmi2EnterInitializationMode", MODE_BIT(MODE_INSTANTIATED)))
        return fmi2Error;
    INST(c)->mode = MODE_INIT;
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    CHECK_INSTANCE(c);
    if (!glue_allowed(INST(c), "fmi2ExitInitializationMode", MODE_BIT(MODE_INIT)))
        return fmi2Error;
    return (fmi2Status)glue_exit_initialization(INST(c));
}

FMI2_Export fmi2Status fmi2Terminate(fmi2Component c) {
    CHECK_INSTANCE(c);
    if (INST(c)->mode == MODE_ERROR) return fmi2OK; /* nothing to finish */
    if (!glue_allowed(INST(c), "fmi2Terminate", MODE_BIT(MODE_STEP))) return fmi2Error;
    INST(c)->mode = MODE_TERMINATED;
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2Reset(fmi2Component c) {
    CHECK_INSTANCE(c);
    glue_reset(INST(c));
    return fmi2OK;
}

/* ---- get / set --------------------------------------------------------------------- */

#define GET_BODY(FN, KIND, FIELD, CAST)                                                    \
    Instance *inst = INST(c);                                                              \
    size_t i;                                                                              \
    CHECK_INSTANCE(c);                                                                     \
    if (!glue_check_args(inst, FN, vr, n, value)) return fmi2Error;                        \
    for (i = 0; i < n; i++)                                                                \
        if (!glue_check_vr(inst, FN, vr[i], KIND, KIND_NAME[KIND])) return fmi2Error;      \
    glue_before_get(inst);                                                                 \
    for (i = 0; i < n; i++) value[i] = CAST inst->FIELD[vr[i]];                            \
    return fmi2OK;

#define SET_CHECKS(FN, KIND)                                                               \
    Instance *inst = INST(c);                                                              \
    size_t i;                                                                              \
    CHECK_INSTANCE(c);                                                                     \
    if (!glue_allowed(inst, FN, MODE_BIT(MODE_INSTANTIATED) | MODE_BIT(MODE_INIT) |        \
                      MODE_BIT(MODE_STEP))) return fmi2Error;                              \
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
    CHECK_INSTANCE(c);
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
    (void)c;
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
    return unsupported(c, "fmi2SerializedFMUstateSize (canSerializeFMUstate is false)");
}
FMI2_Export fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[],
                                             size_t n) {
    (void)s; (void)b; (void)n;
    return unsupported(c, "fmi2SerializeFMUstate (canSerializeFMUstate is false)");
}
FMI2_Export fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n,
                                               fmi2FMUstate *s) {
    (void)s; (void)b; (void)n;
    return unsupported(c, "fmi2DeSerializeFMUstate (canSerializeFMUstate is false)");
}
FMI2_Export fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[],
                                                    size_t nu, const fmi2ValueReference z[],
                                                    size_t nz, const fmi2Real dv[],
                                                    fmi2Real dz[]) {
    (void)u; (void)nu; (void)z; (void)nz; (void)dv; (void)dz;
    return unsupported(c, "fmi2GetDirectionalDerivative");
}
FMI2_Export fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                                   size_t n, const fmi2Integer order[],
                                                   const fmi2Real value[]) {
    (void)vr; (void)n; (void)order; (void)value;
    return unsupported(c, "fmi2SetRealInputDerivatives");
}
FMI2_Export fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                                    size_t n, const fmi2Integer order[],
                                                    fmi2Real value[]) {
    (void)vr; (void)n; (void)order; (void)value;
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
    return unsupported(c, "fmi2CancelStep (steps are never asynchronous)");
}

FMI2_Export fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    (void)s; (void)value;
    return unsupported(c, "fmi2GetStatus");
}
FMI2_Export fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    CHECK_INSTANCE(c);
    if (s == fmi2LastSuccessfulTime && value) { *value = INST(c)->time; return fmi2OK; }
    return unsupported(c, "fmi2GetRealStatus of this kind");
}
FMI2_Export fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s,
                                            fmi2Integer *value) {
    (void)s; (void)value;
    return unsupported(c, "fmi2GetIntegerStatus");
}
FMI2_Export fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s,
                                            fmi2Boolean *value) {
    (void)s; (void)value;
    return unsupported(c, "fmi2GetBooleanStatus");
}
FMI2_Export fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s,
                                           fmi2String *value) {
    (void)s; (void)value;
    return unsupported(c, "fmi2GetStringStatus");
}
