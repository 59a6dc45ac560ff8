/*
 * SupplierEntryPlant: a Mars entry vehicle as another supplier would export it (FMI 2.0 CS).
 *
 * Point mass over a non-rotating spherical Mars, exponential atmosphere, the same equations
 * as the project's plant (plant/dynamics.py), fixed entry state and vehicle; dispersion
 * factors k_rho, k_cd, k_cl, k_m. RK4 with substeps of at most 0.1 s. The flight ends when
 * V falls to V_stop: the crossing inside the substep is located by two secant steps on the
 * length of one RK4 step, the state is frozen there, and the Boolean `done` turns true.
 *
 * Its interface is its own, not the project's contract: bank input sigma_deg [deg];
 * outputs h [km], r [m], V [m/s], gamma [deg], lon, lat, psi [deg], drag, lift [m/s2],
 * Ddot [m/s3], s_down [km], done; no state time, crossrange, density or gravity.
 *
 * Compiled with -DSTOP_BY_TERMINATE (SupplierPlantT.fmu, for tests of the standard's own
 * stop), the step that reaches V_stop also ends the simulation the FMI 2.0 way: fmi2Discard,
 * fmi2Terminated true, fmi2LastSuccessfulTime at the crossing.
 */
#include <math.h>

#define MODEL_GUID "{5b0f6a2e-9c1d-4e4f-8a51-0c2e7d3b9f10}"
#define NR 17
#define NI 0
#define NB 1
#define PI 3.14159265358979323846
#define DEG (PI / 180.0)

enum { K_RHO, K_CD, K_CL, K_M, V_STOP, SIGMA_DEG, H_KM, R, V, GAMMA_DEG, LON_DEG, LAT_DEG,
       PSI_DEG, DRAG, LIFT, DDOT, S_DOWN_KM };

/* vehicle and planet (the project's nominal values) */
static const double R0 = 3397.0e3, MU = 4.2828e13, RHO0 = 0.0158, HS = 9354.5;
static const double MASS = 992.0, AREA = 16.0, LD = 0.18, BETA = 115.0;
static const double H0 = 126.1e3, V0 = 6750.0, GAMMA0 = -14.4 * DEG, PSI0 = 90.0 * DEG;
static const double MAX_STEP = 0.1;

typedef struct {
    double x[6];  /* r, lon, lat, V, gamma, psi */
    double kd, kl, rho0;
    int done;
} State;

typedef struct Instance Instance;
static void model_defaults(Instance *m);
static int model_initialize(Instance *m);
static int model_step(Instance *m, double t, double h);
static void model_outputs(Instance *m);
static int real_kind(unsigned vr) { return vr <= V_STOP ? 1 : vr == SIGMA_DEG ? 2 : 0; }

#include "fmi2_glue.h"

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

static void rk4(const State *s, const double *x, double sigma, double h, double *out) {
    double k1[6], k2[6], k3[6], k4[6], y[6];
    int i;
    f(s, x, sigma, k1);
    for (i = 0; i < 6; i++) y[i] = x[i] + 0.5 * h * k1[i];
    f(s, y, sigma, k2);
    for (i = 0; i < 6; i++) y[i] = x[i] + 0.5 * h * k2[i];
    f(s, y, sigma, k3);
    for (i = 0; i < 6; i++) y[i] = x[i] + h * k3[i];
    f(s, y, sigma, k4);
    for (i = 0; i < 6; i++) out[i] = x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
}

static void model_defaults(Instance *m) {
    memset(m->r, 0, sizeof m->r);
    m->r[K_RHO] = m->r[K_CD] = m->r[K_CL] = m->r[K_M] = 1.0;
    m->r[V_STOP] = 503.0;
    m->b[0] = 0;
    memset(&m->s, 0, sizeof m->s);
    m->s.x[0] = R0 + H0; m->s.x[3] = V0; m->s.x[4] = GAMMA0; m->s.x[5] = PSI0;
    m->s.rho0 = RHO0; m->s.kd = AREA * (MASS / (BETA * AREA)) / (2.0 * MASS);
    m->s.kl = LD * m->s.kd;
}

static int model_initialize(Instance *m) {
    const double *p = m->r;
    double cd, cl, mass;
    int i, bad = 0;
    for (i = K_RHO; i <= V_STOP; i++) {
        if (!isfinite(p[i]) || p[i] <= 0.0) {
            logm(m, fmi2Error, "parameter %s = %g: must be a finite number > 0",
                 (const char *[]){"k_rho", "k_cd", "k_cl", "k_m", "V_stop"}[i], p[i]);
            bad++;
        }
    }
    if (bad) return bad;
    cd = MASS / (BETA * AREA) * p[K_CD];
    cl = LD * MASS / (BETA * AREA) * p[K_CL];
    mass = MASS * p[K_M];
    m->s.kd = AREA * cd / (2.0 * mass);
    m->s.kl = AREA * cl / (2.0 * mass);
    m->s.rho0 = RHO0 * p[K_RHO];
    m->s.x[0] = R0 + H0; m->s.x[1] = 0.0; m->s.x[2] = 0.0;
    m->s.x[3] = V0; m->s.x[4] = GAMMA0; m->s.x[5] = PSI0;
    m->s.done = 0;
    return 0;
}

static int model_step(Instance *m, double t, double h) {
    State *s = &m->s;
    double sigma = m->r[SIGMA_DEG] * DEG, x1[6], hs, tau, va, vb, ta, tb;
    int n, k, it;
    if (!isfinite(sigma)) {
        logm(m, fmi2Error, "sigma_deg = %g at t = %g s: not a finite number", m->r[SIGMA_DEG], t);
        return 1;
    }
    if (s->done) return 0;
    n = (int)ceil(h / MAX_STEP - 1e-9);
    if (n < 1) n = 1;
    hs = h / n;
    for (k = 0; k < n; k++) {
        rk4(s, s->x, sigma, hs, x1);
        if (x1[3] > m->r[V_STOP]) { memcpy(s->x, x1, sizeof x1); continue; }
        /* V crosses V_stop inside this substep: secant on the step length */
        ta = 0.0; va = s->x[3]; tb = hs; vb = x1[3];
        for (it = 0; it < 2; it++) {
            tau = ta + (m->r[V_STOP] - va) * (tb - ta) / (vb - va);
            rk4(s, s->x, sigma, tau, x1);
            ta = tb; va = vb; tb = tau; vb = x1[3];
        }
        memcpy(s->x, x1, sizeof x1);
        s->done = 1;
#ifdef STOP_BY_TERMINATE
        m->stop_time = t + k * hs + tau;
        return 2;
#endif
        break;
    }
    return 0;
}

static void model_outputs(Instance *m) {
    const State *s = &m->s;
    const double *x = s->x;
    double r = x[0], v = x[3], g = x[4];
    double rho = s->rho0 * exp(-(r - R0) / HS), q = rho * v * v;
    double D = s->kd * q, grav = MU / (r * r);
    m->r[H_KM] = (r - R0) / 1000.0;
    m->r[R] = r;
    m->r[V] = v;
    m->r[GAMMA_DEG] = g / DEG;
    m->r[LON_DEG] = x[1] / DEG;
    m->r[LAT_DEG] = x[2] / DEG;
    m->r[PSI_DEG] = x[5] / DEG;
    m->r[DRAG] = D;
    m->r[LIFT] = s->kl * q;
    m->r[DDOT] = D * (-v * sin(g) / HS + 2.0 * (-D - grav * sin(g)) / v);
    m->r[S_DOWN_KM] = R0 * atan2(cos(x[2]) * sin(x[1]), cos(x[2]) * cos(x[1])) / 1000.0;
    m->b[0] = s->done;
}
