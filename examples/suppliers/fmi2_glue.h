/*
 * Minimal FMI 2.0 co-simulation glue shared by the two supplier-style models in this folder
 * (the way Reference-FMUs keep fmi2Functions.c apart from each model.c). Include it at the
 * end of a model file that defines:
 *
 *   MODEL_GUID, NR, NI, NB            the GUID and the number of Real/Integer/Boolean variables
 *   typedef struct {...} State;       the model's own state
 *   static void model_defaults(Instance *m);          start values
 *   static int model_initialize(Instance *m);         0, or the number of invalid parameters
 *   static int model_step(Instance *m, double t, double h);  0 ok, 2 the simulation ends
 *                                     here (FMI 2.0's own stop: fmi2Discard, then
 *                                     fmi2GetBooleanStatus(fmi2Terminated) true and
 *                                     fmi2GetRealStatus(fmi2LastSuccessfulTime) m->stop_time),
 *                                     else fmi2Discard
 *   static void model_outputs(Instance *m);           outputs from the state and the inputs
 *   static int real_kind(unsigned vr);   0 output, 1 parameter, 2 input
 *   static int integer_settable / boolean_settable: none in these models
 *
 * Value references are per type (FMI 2.0 allows it): r[vr], i[vr], b[vr].
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

enum { M_INSTANTIATED, M_INIT, M_STEP, M_TERMINATED, M_ERROR };

struct Instance {
    fmi2CallbackFunctions cb;
    char name[128];
    int logging, mode, quiet;
    double start_time;
    double r[NR];
    int i[NI > 0 ? NI : 1];
    int b[NB > 0 ? NB : 1];
    State s;
    int terminated;    /* the last step ended the simulation */
    double stop_time;  /* where, set by model_step */
};

static void logm(Instance *m, fmi2Status status, const char *fmt, ...) {
    char buf[512];
    va_list ap;
    if (!m->cb.logger || m->quiet || (!m->logging && status == fmi2OK)) return;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    for (char *p = buf; *p; p++) if (*p == '%') *p = ' ';
    m->cb.logger(m->cb.componentEnvironment, m->name, status,
                 status >= fmi2Error ? "logStatusError" : "logAll", buf);
}

FMI2_Export const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
FMI2_Export const char *fmi2GetVersion(void) { return fmi2Version; }

FMI2_Export fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n,
                                           const fmi2String cat[]) {
    (void)n; (void)cat; ((Instance *)c)->logging = on; return fmi2OK;
}

FMI2_Export fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid,
                                          fmi2String res, const fmi2CallbackFunctions *cb,
                                          fmi2Boolean visible, fmi2Boolean loggingOn) {
    Instance *m;
    (void)res; (void)visible;
    if (!cb || !cb->logger || type != fmi2CoSimulation || !guid || strcmp(guid, MODEL_GUID))
        return NULL;
    m = (Instance *)calloc(1, sizeof(Instance));
    if (!m) return NULL;
    m->cb = *cb;
    snprintf(m->name, sizeof m->name, "%s", name ? name : "model");
    m->logging = loggingOn;
    model_defaults(m);
    m->mode = M_INSTANTIATED;
    return m;
}

FMI2_Export void fmi2FreeInstance(fmi2Component c) { free(c); }

FMI2_Export fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean a, fmi2Real tol,
                                           fmi2Real t0, fmi2Boolean b, fmi2Real t1) {
    (void)a; (void)tol; (void)b; (void)t1; ((Instance *)c)->start_time = t0; return fmi2OK;
}

FMI2_Export fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    ((Instance *)c)->mode = M_INIT; return fmi2OK;
}

FMI2_Export fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Instance *m = (Instance *)c;
    if (model_initialize(m)) { m->mode = M_ERROR; return fmi2Error; }
    model_outputs(m);
    m->mode = M_STEP;
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2Terminate(fmi2Component c) {
    ((Instance *)c)->mode = M_TERMINATED; return fmi2OK;
}

FMI2_Export fmi2Status fmi2Reset(fmi2Component c) {
    Instance *m = (Instance *)c;
    model_defaults(m);
    m->mode = M_INSTANTIATED;
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                   fmi2Real v[]) {
    Instance *m = (Instance *)c;
    if (m->mode == M_INIT) {
        /* outputs are calculated initial unknowns: in initialization mode they follow from
           the parameters and inputs set so far (a master may propagate them, as libcosim does) */
        m->quiet = 1;
        if (model_initialize(m) == 0) model_outputs(m);
        m->quiet = 0;
    } else if (m->mode == M_STEP) {
        model_outputs(m);  /* direct feedthrough of the inputs set */
    }
    for (size_t k = 0; k < n; k++) {
        if (vr[k] >= NR) { logm(m, fmi2Error, "no Real with value reference %u", vr[k]); return fmi2Error; }
        v[k] = m->r[vr[k]];
    }
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                      fmi2Integer v[]) {
    Instance *m = (Instance *)c;
    for (size_t k = 0; k < n; k++) {
        if (vr[k] >= NI) { logm(m, fmi2Error, "no Integer with value reference %u", vr[k]); return fmi2Error; }
        v[k] = m->i[vr[k]];
    }
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                      fmi2Boolean v[]) {
    Instance *m = (Instance *)c;
    for (size_t k = 0; k < n; k++) {
        if (vr[k] >= NB) { logm(m, fmi2Error, "no Boolean with value reference %u", vr[k]); return fmi2Error; }
        v[k] = m->b[vr[k]];
    }
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                     fmi2String v[]) {
    (void)vr; (void)v;
    if (n) { logm((Instance *)c, fmi2Error, "the model has no Strings"); return fmi2Error; }
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                   const fmi2Real v[]) {
    Instance *m = (Instance *)c;
    for (size_t k = 0; k < n; k++) {
        int kind = vr[k] < NR ? real_kind(vr[k]) : 0;
        if (kind == 0 || (kind == 1 && m->mode != M_INSTANTIATED && m->mode != M_INIT)) {
            logm(m, fmi2Error, "Real value reference %u cannot be set now", vr[k]);
            return fmi2Error;
        }
        m->r[vr[k]] = v[k];
    }
    return fmi2OK;
}

#define REFUSE_SET(T, F) \
    FMI2_Export fmi2Status F(fmi2Component c, const fmi2ValueReference vr[], size_t n, \
                             const T v[]) { \
        (void)vr; (void)v; \
        if (n) { logm((Instance *)c, fmi2Error, #F ": nothing of this type can be set"); return fmi2Error; } \
        return fmi2OK; }
REFUSE_SET(fmi2Integer, fmi2SetInteger)
REFUSE_SET(fmi2Boolean, fmi2SetBoolean)
REFUSE_SET(fmi2String, fmi2SetString)

static fmi2Status unsupported(fmi2Component c, const char *what) {
    logm((Instance *)c, fmi2Error, "%s is not supported", what);
    return fmi2Error;
}

FMI2_Export fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)s; return unsupported(c, "fmi2GetFMUstate"); }
FMI2_Export fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) { (void)s; return unsupported(c, "fmi2SetFMUstate"); }
FMI2_Export fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)s; return unsupported(c, "fmi2FreeFMUstate"); }
FMI2_Export fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n) { (void)s; (void)n; return unsupported(c, "fmi2SerializedFMUstateSize"); }
FMI2_Export fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) { (void)s; (void)b; (void)n; return unsupported(c, "fmi2SerializeFMUstate"); }
FMI2_Export fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s) { (void)s; (void)b; (void)n; return unsupported(c, "fmi2DeSerializeFMUstate"); }
FMI2_Export fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu, const fmi2ValueReference z[], size_t nz, const fmi2Real dv[], fmi2Real dz[]) {
    (void)u; (void)nu; (void)z; (void)nz; (void)dv; (void)dz; return unsupported(c, "fmi2GetDirectionalDerivative");
}
FMI2_Export fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer o[], const fmi2Real v[]) {
    (void)vr; (void)n; (void)o; (void)v; return unsupported(c, "fmi2SetRealInputDerivatives");
}
FMI2_Export fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer o[], fmi2Real v[]) {
    (void)vr; (void)n; (void)o; (void)v; return unsupported(c, "fmi2GetRealOutputDerivatives");
}

FMI2_Export fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean flag) {
    Instance *m = (Instance *)c;
    (void)flag;
    if (m->mode != M_STEP) {
        logm(m, fmi2Error, "cannot step at t = %g s: %s", t,
             m->mode == M_ERROR ? "invalid parameters" : "not initialized");
        return fmi2Error;
    }
    m->terminated = 0;
    m->stop_time = t + h;
    switch (model_step(m, t, h)) {
    case 0: break;
    case 2: model_outputs(m); m->terminated = 1; return fmi2Discard;
    default: return fmi2Discard;
    }
    model_outputs(m);
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2CancelStep(fmi2Component c) { return unsupported(c, "fmi2CancelStep"); }
FMI2_Export fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *v) { (void)c; (void)s; (void)v; return fmi2Discard; }
FMI2_Export fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *v) {
    if (s != fmi2LastSuccessfulTime) return fmi2Discard;
    *v = ((Instance *)c)->stop_time; return fmi2OK;
}
FMI2_Export fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *v) { (void)c; (void)s; (void)v; return fmi2Discard; }
FMI2_Export fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *v) {
    if (s != fmi2Terminated) return fmi2Discard;
    *v = ((Instance *)c)->terminated ? fmi2True : fmi2False; return fmi2OK;
}
FMI2_Export fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *v) { (void)c; (void)s; (void)v; return fmi2Discard; }
