/*
 * SupplierMEPlant's model, shared by its FMI 2.0 (supplier_me_plant.c) and FMI 3.0
 * (supplier_me_plant3.c) Model Exchange glue: the equations, the state, the events.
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
 * the event update (fmi2NewDiscreteStates, fmi3UpdateDiscreteStates) sets
 * terminateSimulation: the flight is over. A time event every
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
    GLUE_FIELDS  /* the FMI version's own: its callbacks */
    char name[128];
    int logging;
    Mode mode;
    double time;
    double real[N_REAL];
    int integer[N_INT];
    double next_beacon;
    int dirty; /* derived values to recompute */
} Model;

/* logging: defined by the FMI glue that includes this file (error: 0 info, 1 error) */
static void say(Model *m, int error, const char *fmt, ...);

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
            say(m, 1, "%s = %g: must be a finite number > 0", names[i], m->real[i]);
            bad++;
        }
    }
    return bad;
}

/* the event update: beacons due by now, the trigger or the ground reached; returns 1 when
   the flight is over (terminateSimulation), the next beacon time in *next */
static int model_event(Model *m, double *next) {
    if (m->time >= m->next_beacon) {
        m->integer[BEACON]++;
        m->next_beacon += m->real[BEACON_PERIOD];
    }
    if (m->integer[PHASE] == 0) {
        if (m->real[X0 + 3] <= m->real[V_TRIGGER]) m->integer[PHASE] = 1;
        else if (m->real[X0 + 0] <= R0) m->integer[PHASE] = 2;
    }
    *next = m->next_beacon;
    return m->integer[PHASE] != 0;
}

static void model_indicators(const Model *m, double z[]) {
    z[0] = m->real[X0 + 3] - m->real[V_TRIGGER];
    z[1] = m->real[X0 + 0] - R0;
}

static const double NOMINAL[NX] = {3.4e6, 0.1, 0.1, 1000.0, 0.1, 1.0};

static int real_settable(const Model *m, unsigned vr) {
    int param = vr <= BEACON_PERIOD, input = vr == BANK_CMD;
    int state = vr >= X0 && vr < X0 + NX;  /* start values of the states */
    return input || ((param || state) && (m->mode == INSTANTIATED || m->mode == INIT));
}
