/*
 * SupplierMEPlant: a Mars entry vehicle exported as FMI 2.0 Model Exchange only, the way an
 * equation-based tool ships a plant: the importer integrates its states. The model (its
 * equations, states, event indicators and events) is in supplier_me_model.h, shared with
 * the FMI 3.0 export (supplier_me_plant3.c).
 */
#include "fmi2Functions.h"

#define GLUE_FIELDS fmi2CallbackFunctions cb;
#include "supplier_me_model.h"

static void say(Model *m, int error, const char *fmt, ...) {
    fmi2Status status = error ? fmi2Error : fmi2OK;
    char text[400];
    va_list ap;
    if (!m->cb.logger || (!m->logging && status == fmi2OK)) return;
    va_start(ap, fmt);
    vsnprintf(text, sizeof text, fmt, ap);
    va_end(ap);
    m->cb.logger(m->cb.componentEnvironment, m->name, status, "logStatusError", "%s", text);
}

#define M ((Model *)c)
#define EXPECT(cond, what) \
    if (!(cond)) { say(M, 1, "%s: not allowed in this state", what); return fmi2Error; }

FMI2_Export const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
FMI2_Export const char *fmi2GetVersion(void) { return fmi2Version; }

FMI2_Export fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n,
                                           const fmi2String cat[]) {
    (void)n; (void)cat; M->logging = on; return fmi2OK;
}

FMI2_Export fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid,
                                          fmi2String resources,
                                          const fmi2CallbackFunctions *cb,
                                          fmi2Boolean visible, fmi2Boolean loggingOn) {
    Model *m;
    (void)resources; (void)visible;
    if (!cb || !cb->logger) return NULL;
    if (type != fmi2ModelExchange || !guid || strcmp(guid, GUID) != 0) {
        cb->logger(cb->componentEnvironment, name, fmi2Error, "logStatusError",
                   "only Model Exchange with GUID %s is offered", GUID);
        return NULL;
    }
    m = (Model *)calloc(1, sizeof(Model));
    if (!m) return NULL;
    m->cb = *cb;
    snprintf(m->name, sizeof m->name, "%s", name ? name : "SupplierMEPlant");
    m->logging = loggingOn;
    start_values(m);
    m->mode = INSTANTIATED;
    return m;
}

FMI2_Export void fmi2FreeInstance(fmi2Component c) { free(c); }

FMI2_Export fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolDefined,
                                           fmi2Real tol, fmi2Real t0, fmi2Boolean stopDefined,
                                           fmi2Real t1) {
    (void)tolDefined; (void)tol; (void)stopDefined; (void)t1;
    EXPECT(M->mode == INSTANTIATED, "fmi2SetupExperiment");
    M->time = t0;
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    EXPECT(M->mode == INSTANTIATED, "fmi2EnterInitializationMode");
    M->mode = INIT;
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    EXPECT(M->mode == INIT, "fmi2ExitInitializationMode");
    if (parameters_bad(M)) { M->mode = FAILED; return fmi2Error; }
    M->next_beacon = M->time + M->real[BEACON_PERIOD];
    M->dirty = 1;
    M->mode = EVENT;
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2Terminate(fmi2Component c) { M->mode = TERMINATED; return fmi2OK; }

FMI2_Export fmi2Status fmi2Reset(fmi2Component c) {
    start_values(M);
    M->mode = INSTANTIATED;
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                   fmi2Real v[]) {
    size_t k;
    evaluate(M);
    for (k = 0; k < n; k++) {
        if (vr[k] >= N_REAL) { say(M, 1, "no Real %u", vr[k]); return fmi2Error; }
        v[k] = M->real[vr[k]];
    }
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                      fmi2Integer v[]) {
    size_t k;
    for (k = 0; k < n; k++) {
        if (vr[k] >= N_INT) { say(M, 1, "no Integer %u", vr[k]); return fmi2Error; }
        v[k] = M->integer[vr[k]];
    }
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                      fmi2Boolean v[]) {
    (void)vr; (void)v;
    if (n) { say(M, 1, "the model has no Booleans"); return fmi2Error; }
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                     fmi2String v[]) {
    (void)vr; (void)v;
    if (n) { say(M, 1, "the model has no Strings"); return fmi2Error; }
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                   const fmi2Real v[]) {
    size_t k;
    for (k = 0; k < n; k++) {
        int input = vr[k] == BANK_CMD;
        if (vr[k] >= N_REAL || !real_settable(M, vr[k])) {
            say(M, 1, "Real %u cannot be set now", vr[k]);
            return fmi2Error;
        }
        if (input && !isfinite(v[k])) {
            say(M, 1, "bankCmd = %g: not a finite number", v[k]);
            return fmi2Error;
        }
        M->real[vr[k]] = v[k];
    }
    M->dirty = 1;
    return fmi2OK;
}

#define NOTHING_TO_SET(T, F) \
    FMI2_Export fmi2Status F(fmi2Component c, const fmi2ValueReference vr[], size_t n, \
                             const T v[]) { \
        (void)vr; (void)v; \
        if (n) { say(M, 1, #F ": nothing of this type can be set"); return fmi2Error; } \
        return fmi2OK; }
NOTHING_TO_SET(fmi2Integer, fmi2SetInteger)
NOTHING_TO_SET(fmi2Boolean, fmi2SetBoolean)
NOTHING_TO_SET(fmi2String, fmi2SetString)

/* Model Exchange */

FMI2_Export fmi2Status fmi2EnterEventMode(fmi2Component c) {
    EXPECT(M->mode == CONTINUOUS || M->mode == EVENT, "fmi2EnterEventMode");
    M->mode = EVENT;
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *info) {
    Model *m = M;
    EXPECT(m->mode == EVENT, "fmi2NewDiscreteStates");
    info->newDiscreteStatesNeeded = fmi2False;
    info->nominalsOfContinuousStatesChanged = fmi2False;
    info->valuesOfContinuousStatesChanged = fmi2False;
    info->terminateSimulation = model_event(m, &info->nextEventTime) ? fmi2True : fmi2False;
    info->nextEventTimeDefined = fmi2True;
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) {
    EXPECT(M->mode == EVENT, "fmi2EnterContinuousTimeMode");
    M->mode = CONTINUOUS;
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean noPrior,
                                                   fmi2Boolean *enterEventMode,
                                                   fmi2Boolean *terminateSimulation) {
    (void)noPrior;
    EXPECT(M->mode == CONTINUOUS, "fmi2CompletedIntegratorStep");
    *enterEventMode = fmi2False;
    *terminateSimulation = fmi2False;
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2SetTime(fmi2Component c, fmi2Real t) {
    M->time = t; M->dirty = 1; return fmi2OK;
}

FMI2_Export fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx) {
    EXPECT(nx == NX, "fmi2SetContinuousStates (nx != 6)");
    memcpy(M->real + X0, x, NX * sizeof(double));
    M->dirty = 1;
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) {
    EXPECT(nx == NX, "fmi2GetContinuousStates (nx != 6)");
    memcpy(x, M->real + X0, NX * sizeof(double));
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real dx[], size_t nx) {
    EXPECT(nx == NX, "fmi2GetDerivatives (nx != 6)");
    evaluate(M);
    memcpy(dx, M->real + DX0, NX * sizeof(double));
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real z[], size_t nz) {
    EXPECT(nz == NZ, "fmi2GetEventIndicators (nz != 2)");
    model_indicators(M, z);
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x[],
                                                         size_t nx) {
    EXPECT(nx == NX, "fmi2GetNominalsOfContinuousStates (nx != 6)");
    memcpy(x, NOMINAL, sizeof NOMINAL);
    return fmi2OK;
}

/* not offered */
static fmi2Status refuse(fmi2Component c, const char *what) {
    say(M, 1, "%s is not supported", what);
    return fmi2Error;
}
FMI2_Export fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)s; return refuse(c, "fmi2GetFMUstate"); }
FMI2_Export fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) { (void)s; return refuse(c, "fmi2SetFMUstate"); }
FMI2_Export fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)s; return refuse(c, "fmi2FreeFMUstate"); }
FMI2_Export fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n) { (void)s; (void)n; return refuse(c, "fmi2SerializedFMUstateSize"); }
FMI2_Export fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) { (void)s; (void)b; (void)n; return refuse(c, "fmi2SerializeFMUstate"); }
FMI2_Export fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s) { (void)s; (void)b; (void)n; return refuse(c, "fmi2DeSerializeFMUstate"); }
FMI2_Export fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu, const fmi2ValueReference z[], size_t nz, const fmi2Real dv[], fmi2Real dz[]) {
    (void)u; (void)nu; (void)z; (void)nz; (void)dv; (void)dz; return refuse(c, "fmi2GetDirectionalDerivative");
}
