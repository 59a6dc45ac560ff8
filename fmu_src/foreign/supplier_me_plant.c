/*
 * SupplierMEPlant: a Mars entry vehicle exported as FMI 2.0 Model Exchange only, the way an
 * equation-based tool ships a plant: the importer integrates its states.
 *
 * Point mass over a non-rotating spherical Mars (Yan & He, Eqs. 1a-1f, 2-4), exponential
 * atmosphere, inverse-square gravity, bank angle bankCmd [rad] an input. Six continuous
 * states, in this order:
 *
 *   posRadius r [m], posLongitude lon [rad], posLatitude lat [rad], speed V [m/s],
 *   gammaFPA gamma [rad], headingAngle psi [rad] (from north)
 *
 *   r'     = V sin(gamma)
 *   lon'   = V cos(gamma) sin(psi) / (r cos(lat))
 *   lat'   = V cos(gamma) cos(psi) / r
 *   V'     = -D - g sin(gamma)
 *   gamma' = L cos(sigma) / V - (g / V - V / r) cos(gamma)
 *   psi'   = L sin(sigma) / (V cos(gamma)) + V cos(gamma) sin(psi) tan(lat) / r
 *
 * with D, L = rho V^2 S C_D,L / (2 m), rho = rho0 exp(-(r - R0) / Hs), g = mu / r^2.
 *
 * Two event indicators: z0 = V - vTrigger (the parachute trigger), z1 = r - R0 (ground).
 * In event mode the discrete state `phase` becomes 1 (trigger) or 2 (ground) and
 * fmi2NewDiscreteStates sets terminateSimulation: the flight is over. A time event every
 * beaconPeriod seconds counts telemetry beacons (Integer `beacon`), as a sampled subsystem
 * of such a model would.
 *
 * Dispersion factors rhoScale, cdScale, clScale, massScale (1 = nominal).
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#define GUID "{a4e1c0d2-7f35-4b8e-9d60-3e9b1c5f7a21}"
#define NX 6
#define NZ 2
#define PI 3.14159265358979323846

/* Real value references */
enum { RHO_SCALE, CD_SCALE, CL_SCALE, MASS_SCALE, V_TRIGGER, BEACON_PERIOD, BANK_CMD,
       X0, /* 7..12: the states */
       DX0 = X0 + NX, /* 13..18: their derivatives */
       ALT_KM = DX0 + NX, DRAG_ACC, LIFT_ACC, DRAG_DOT, RANGE_KM, N_REAL };
/* Integer value references */
enum { PHASE, BEACON, N_INT };

static const double R0 = 3397.0e3, MU = 4.2828e13, RHO0 = 0.0158, HS = 9354.5;
static const double MASS = 992.0, AREA = 16.0, LD = 0.18, BETA = 115.0;

typedef enum { INSTANTIATED, INIT, EVENT, CONTINUOUS, TERMINATED, FAILED } Mode;

typedef struct {
    fmi2CallbackFunctions cb;
    char name[128];
    int logging;
    Mode mode;
    double time;
    double real[N_REAL];
    int integer[N_INT];
    double next_beacon;
    int dirty; /* derived values to recompute */
} Model;

static void say(Model *m, fmi2Status status, const char *fmt, ...) {
    char text[400];
    va_list ap;
    if (!m->cb.logger || (!m->logging && status == fmi2OK)) return;
    va_start(ap, fmt);
    vsnprintf(text, sizeof text, fmt, ap);
    va_end(ap);
    m->cb.logger(m->cb.componentEnvironment, m->name, status, "logStatusError", "%s", text);
}

static void start_values(Model *m) {
    memset(m->real, 0, sizeof m->real);
    memset(m->integer, 0, sizeof m->integer);
    m->real[RHO_SCALE] = m->real[CD_SCALE] = m->real[CL_SCALE] = m->real[MASS_SCALE] = 1.0;
    m->real[V_TRIGGER] = 503.0;
    m->real[BEACON_PERIOD] = 2.5;
    m->real[X0 + 0] = R0 + 126.1e3;
    m->real[X0 + 3] = 6750.0;
    m->real[X0 + 4] = -14.4 * PI / 180.0;
    m->real[X0 + 5] = 90.0 * PI / 180.0;
    m->time = 0.0;
    m->dirty = 1;
}

/* derivatives and outputs from the states, the input and the parameters */
static void evaluate(Model *m) {
    const double *x = m->real + X0, *p = m->real;
    double *dx = m->real + DX0;
    double r = x[0], lat = x[2], v = x[3], g = x[4], psi = x[5], sigma = p[BANK_CMD];
    double mass, cd, cl, rho, q, D, L, grav;
    if (!m->dirty) return;
    mass = MASS * p[MASS_SCALE];
    cd = MASS / (BETA * AREA) * p[CD_SCALE];
    cl = LD * MASS / (BETA * AREA) * p[CL_SCALE];
    rho = RHO0 * p[RHO_SCALE] * exp(-(r - R0) / HS);
    q = 0.5 * rho * v * v * AREA / mass;
    D = q * cd;
    L = q * cl;
    grav = MU / (r * r);
    dx[0] = v * sin(g);
    dx[1] = v * cos(g) * sin(psi) / (r * cos(lat));
    dx[2] = v * cos(g) * cos(psi) / r;
    dx[3] = -D - grav * sin(g);
    dx[4] = L * cos(sigma) / v - (grav / v - v / r) * cos(g);
    dx[5] = L * sin(sigma) / (v * cos(g)) + v * cos(g) * sin(psi) * tan(lat) / r;
    m->real[ALT_KM] = (r - R0) / 1000.0;
    m->real[DRAG_ACC] = D;
    m->real[LIFT_ACC] = L;
    m->real[DRAG_DOT] = D * (-dx[0] / HS + 2.0 * dx[3] / v);
    /* along the entry great circle (east from (0, 0)): the angle in the equatorial plane */
    m->real[RANGE_KM] = R0 * atan2(cos(lat) * sin(x[1]), cos(lat) * cos(x[1])) / 1000.0;
    m->dirty = 0;
}

static int parameters_bad(Model *m) {
    static const char *names[] = {"rhoScale", "cdScale", "clScale", "massScale", "vTrigger",
                                  "beaconPeriod"};
    int i, bad = 0;
    for (i = RHO_SCALE; i <= BEACON_PERIOD; i++) {
        if (!isfinite(m->real[i]) || m->real[i] <= 0.0) {
            say(m, fmi2Error, "%s = %g: must be a finite number > 0", names[i], m->real[i]);
            bad++;
        }
    }
    return bad;
}

#define M ((Model *)c)
#define EXPECT(cond, what) \
    if (!(cond)) { say(M, fmi2Error, "%s: not allowed in this state", what); return fmi2Error; }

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
        if (vr[k] >= N_REAL) { say(M, fmi2Error, "no Real %u", vr[k]); return fmi2Error; }
        v[k] = M->real[vr[k]];
    }
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                      fmi2Integer v[]) {
    size_t k;
    for (k = 0; k < n; k++) {
        if (vr[k] >= N_INT) { say(M, fmi2Error, "no Integer %u", vr[k]); return fmi2Error; }
        v[k] = M->integer[vr[k]];
    }
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                      fmi2Boolean v[]) {
    (void)vr; (void)v;
    if (n) { say(M, fmi2Error, "the model has no Booleans"); return fmi2Error; }
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                     fmi2String v[]) {
    (void)vr; (void)v;
    if (n) { say(M, fmi2Error, "the model has no Strings"); return fmi2Error; }
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                   const fmi2Real v[]) {
    size_t k;
    for (k = 0; k < n; k++) {
        int param = vr[k] <= BEACON_PERIOD, input = vr[k] == BANK_CMD;
        int state = vr[k] >= X0 && vr[k] < X0 + NX;  /* start values of the states */
        if (!(input || ((param || state) && (M->mode == INSTANTIATED || M->mode == INIT)))) {
            say(M, fmi2Error, "Real %u cannot be set now", vr[k]);
            return fmi2Error;
        }
        if (input && !isfinite(v[k])) {
            say(M, fmi2Error, "bankCmd = %g: not a finite number", v[k]);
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
        if (n) { say(M, fmi2Error, #F ": nothing of this type can be set"); return fmi2Error; } \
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
    info->terminateSimulation = fmi2False;
    info->nominalsOfContinuousStatesChanged = fmi2False;
    info->valuesOfContinuousStatesChanged = fmi2False;
    if (m->time >= m->next_beacon) {
        m->integer[BEACON]++;
        m->next_beacon += m->real[BEACON_PERIOD];
    }
    if (m->integer[PHASE] == 0) {
        if (m->real[X0 + 3] <= m->real[V_TRIGGER]) m->integer[PHASE] = 1;
        else if (m->real[X0 + 0] <= R0) m->integer[PHASE] = 2;
    }
    if (m->integer[PHASE] != 0) info->terminateSimulation = fmi2True;
    info->nextEventTimeDefined = fmi2True;
    info->nextEventTime = m->next_beacon;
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
    z[0] = M->real[X0 + 3] - M->real[V_TRIGGER];
    z[1] = M->real[X0 + 0] - R0;
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x[],
                                                         size_t nx) {
    static const double nominal[NX] = {3.4e6, 0.1, 0.1, 1000.0, 0.1, 1.0};
    EXPECT(nx == NX, "fmi2GetNominalsOfContinuousStates (nx != 6)");
    memcpy(x, nominal, sizeof nominal);
    return fmi2OK;
}

/* not offered */
static fmi2Status refuse(fmi2Component c, const char *what) {
    say(M, fmi2Error, "%s is not supported", what);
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
