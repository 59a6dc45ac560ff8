/*
 * SupplierEntryPlant3: a Mars entry vehicle as a Modelica tool would export it (FMI 3.0 CS).
 *
 * The physics of supplier_plant.c (point mass over a non-rotating spherical Mars,
 * exponential atmosphere, fixed entry state and vehicle, dispersion factors), RK4 with
 * substeps of at most 0.05 s (its DefaultExperiment step). It has no stop output: once the
 * speed has fallen to event.v_stop (or the vehicle reached the ground) at the end of a step,
 * fmi3DoStep returns terminateSimulation = true, as a Modelica terminate() does; stepped
 * on regardless, it keeps integrating and keeps asking.
 *
 * Its interface is a Modelica export's: structured names (bank.phi, pos.h, vel.V, ...),
 * altitude and downrange in km and the flight-path angle in deg through unit definitions,
 * longitude, latitude and heading in rad only through declaredType="Modelica.Units.SI.Angle",
 * value references not in the order of the variable list (see vr_kind), outputs calculated.
 */
#include <math.h>

#define MODEL_GUID "{c3e1f7a4-2b6d-4f80-9e15-7d4a0b8c6e21}"
#define NVR 26
#define PI 3.14159265358979323846
#define DEG (PI / 180.0)

enum { TIME = 0, BANK_PHI = 1, ACC_DRAG = 5, ACC_LIFT = 6, ACC_DRAG_RATE = 7, ATM_RHO = 8,
       POS_R = 11, POS_H = 12, VEL_V = 14, VEL_GAMMA = 15, POS_LON = 16, POS_LAT = 17,
       HEADING = 18, RANGE_DOWN = 19, DISP_RHO = 21, DISP_CD = 22, DISP_CL = 23,
       DISP_MASS = 24, EVENT_V_STOP = 25 };

static const double R0 = 3397.0e3, MU = 4.2828e13, RHO0 = 0.0158, HS = 9354.5;
static const double MASS = 992.0, AREA = 16.0, LD = 0.18, BETA = 115.0;
static const double H0 = 126.1e3, V0 = 6750.0, GAMMA0 = -14.4 * DEG, PSI0 = 90.0 * DEG;
static const double MAX_STEP = 0.05;

typedef struct {
    double x[6];  /* r, lon, lat, V, gamma, psi */
    double kd, kl, rho0;
} State;

typedef struct Instance Instance;
static void model_defaults(Instance *m);
static int model_initialize(Instance *m);
static int model_step(Instance *m, double t, double h, int *terminate);
static void model_outputs(Instance *m);
static int vr_kind(unsigned vr);

#include "fmi3_glue.h"

static int vr_kind(unsigned vr) {
    switch (vr) {
    case TIME: return VR_TIME;
    case BANK_PHI: return VR_INPUT;
    case DISP_RHO: case DISP_CD: case DISP_CL: case DISP_MASS: case EVENT_V_STOP:
        return VR_PARAMETER;
    case ACC_DRAG: case ACC_LIFT: case ACC_DRAG_RATE: case ATM_RHO: case POS_R: case POS_H:
    case VEL_V: case VEL_GAMMA: case POS_LON: case POS_LAT: case HEADING: case RANGE_DOWN:
        return VR_OUTPUT;
    default: return VR_NONE;
    }
}

static void f(const State *s, const double *x, double sigma, double *dx) {
    double r = x[0], lat = x[2], v = x[3], g = x[4], psi = x[5];
    double rho = s->rho0 * exp(-(r - R0) / HS), q = rho * v * v;
    double D = s->kd * q, L = s->kl * q, grav = MU / (r * r);
    dx[0] = v * sin(g);
    dx[1] = v * cos(g) * sin(psi) / (r * cos(lat));
    dx[2] = v * cos(g) * cos(psi) / r;
    dx[3] = -D - grav * sin(g);
    dx[4] = L * cos(sigma) / v - (grav / v - v / r) * cos(g);
    dx[5] = L * sin(sigma) / (v * cos(g)) + v * cos(g) * sin(psi) * tan(lat) / r;
}

static void rk4(const State *s, double *x, double sigma, double h) {
    double k1[6], k2[6], k3[6], k4[6], y[6];
    int i;
    f(s, x, sigma, k1);
    for (i = 0; i < 6; i++) y[i] = x[i] + 0.5 * h * k1[i];
    f(s, y, sigma, k2);
    for (i = 0; i < 6; i++) y[i] = x[i] + 0.5 * h * k2[i];
    f(s, y, sigma, k3);
    for (i = 0; i < 6; i++) y[i] = x[i] + h * k3[i];
    f(s, y, sigma, k4);
    for (i = 0; i < 6; i++) x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
}

static void model_defaults(Instance *m) {
    memset(m->v, 0, sizeof m->v);
    m->v[DISP_RHO] = m->v[DISP_CD] = m->v[DISP_CL] = m->v[DISP_MASS] = 1.0;
    m->v[EVENT_V_STOP] = 503.0;
    memset(&m->s, 0, sizeof m->s);
    m->s.x[0] = R0 + H0; m->s.x[3] = V0; m->s.x[4] = GAMMA0; m->s.x[5] = PSI0;
    m->s.rho0 = RHO0;
    m->s.kd = AREA / (BETA * AREA) / 2.0;
    m->s.kl = LD * m->s.kd;
}

static int model_initialize(Instance *m) {
    static const unsigned params[] = {DISP_RHO, DISP_CD, DISP_CL, DISP_MASS, EVENT_V_STOP};
    static const char *names[] = {"disp.rho", "disp.Cd", "disp.Cl", "disp.mass",
                                  "event.v_stop"};
    const double *p = m->v;
    double cd, cl, mass;
    int i, bad = 0;
    for (i = 0; i < 5; i++) {
        if (!isfinite(p[params[i]]) || p[params[i]] <= 0.0) {
            logm(m, fmi3Error, "parameter %s = %g: must be a finite number > 0", names[i],
                 p[params[i]]);
            bad++;
        }
    }
    if (bad) return bad;
    cd = MASS / (BETA * AREA) * p[DISP_CD];
    cl = LD * MASS / (BETA * AREA) * p[DISP_CL];
    mass = MASS * p[DISP_MASS];
    m->s.kd = AREA * cd / (2.0 * mass);
    m->s.kl = AREA * cl / (2.0 * mass);
    m->s.rho0 = RHO0 * p[DISP_RHO];
    m->s.x[0] = R0 + H0; m->s.x[1] = 0.0; m->s.x[2] = 0.0;
    m->s.x[3] = V0; m->s.x[4] = GAMMA0; m->s.x[5] = PSI0;
    return 0;
}

static int model_step(Instance *m, double t, double h, int *terminate) {
    State *s = &m->s;
    double sigma = m->v[BANK_PHI] * DEG, hs;
    int n, k;
    if (!isfinite(sigma) || !isfinite(h) || h <= 0.0) {
        logm(m, fmi3Error, "fmi3DoStep at t = %g s: bank.phi = %g deg, step %g s: not "
             "finite and positive", t, m->v[BANK_PHI], h);
        return 1;
    }
    n = (int)ceil(h / MAX_STEP - 1e-9);
    if (n < 1) n = 1;
    hs = h / n;
    for (k = 0; k < n; k++) rk4(s, s->x, sigma, hs);
    *terminate = s->x[3] <= m->v[EVENT_V_STOP] || s->x[0] <= R0;
    if (*terminate) logm(m, fmi3OK, "terminate at t = %g s: V = %g m/s", t + h, s->x[3]);
    return 0;
}

static void model_outputs(Instance *m) {
    const State *s = &m->s;
    const double *x = s->x;
    double r = x[0], v = x[3], g = x[4];
    double rho = s->rho0 * exp(-(r - R0) / HS), q = rho * v * v;
    double D = s->kd * q, grav = MU / (r * r);
    m->v[POS_H] = (r - R0) / 1000.0;
    m->v[POS_R] = r;
    m->v[VEL_V] = v;
    m->v[VEL_GAMMA] = g / DEG;
    m->v[POS_LON] = x[1];
    m->v[POS_LAT] = x[2];
    m->v[HEADING] = x[5];
    m->v[ATM_RHO] = rho;
    m->v[ACC_DRAG] = D;
    m->v[ACC_LIFT] = s->kl * q;
    m->v[ACC_DRAG_RATE] = D * (-v * sin(g) / HS + 2.0 * (-D - grav * sin(g)) / v);
    m->v[RANGE_DOWN] = R0 * atan2(cos(x[2]) * sin(x[1]), cos(x[2]) * cos(x[1])) / 1000.0;
}
