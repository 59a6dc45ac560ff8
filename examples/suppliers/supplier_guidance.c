/*
 * SupplierGuidance: a guidance computer as another supplier would export it (FMI 2.0 CS).
 *
 * A velocity-scheduled bank angle with altitude feedback, sampled every communication step:
 *
 *   s        = (v0 - v) / (v0 - vf)                       (0 at entry, 1 at the end)
 *   bank     = sigma0 + (sigmaf - sigma0) s + k_alt (alt - (alt0 + (altf - alt0) s))
 *
 * clipped to [0, 180] deg, with v = v_nav_kms [km/s] and alt = alt_nav_km [km]. The command
 * bank_cmd_deg [deg] is a direct feedthrough of the inputs set at the same instant; the
 * Integer `steps` counts the steps taken. Its names and units are its own.
 */
#include <math.h>

#define MODEL_GUID "{a3c9e1f4-2b6d-4f08-9e7a-61d0b5c4e2a7}"
#define NR 10
#define NI 1
#define NB 0

enum { SIGMA0, SIGMAF, V0_KMS, VF_KMS, ALT0_KM, ALTF_KM, K_ALT, V_NAV_KMS, ALT_NAV_KM,
       BANK_CMD_DEG };

typedef struct { int steps; } State;

typedef struct Instance Instance;
static void model_defaults(Instance *m);
static int model_initialize(Instance *m);
static int model_step(Instance *m, double t, double h);
static void model_outputs(Instance *m);
static int real_kind(unsigned vr) { return vr <= K_ALT ? 1 : vr <= ALT_NAV_KM ? 2 : 0; }

#include "fmi2_glue.h"

static void model_defaults(Instance *m) {
    static const double start[NR] = {54.045, 47.72, 6.75, 0.503, 126.1, 10.0, 0.0, 6.75, 126.1,
                                     0.0};
    memcpy(m->r, start, sizeof start);
    m->s.steps = 0;
    m->i[0] = 0;
}

static int model_initialize(Instance *m) {
    int i, bad = 0;
    for (i = SIGMA0; i <= K_ALT; i++) bad += !isfinite(m->r[i]);
    if (m->r[V0_KMS] <= m->r[VF_KMS]) bad++;
    if (bad) logm(m, fmi2Error, "invalid parameters: all finite, v0_kms > vf_kms");
    m->s.steps = 0;
    return bad;
}

static int model_step(Instance *m, double t, double h) {
    (void)h;
    if (!isfinite(m->r[V_NAV_KMS]) || !isfinite(m->r[ALT_NAV_KM])) {
        logm(m, fmi2Error, "non-finite input at t = %g s", t);
        return 1;
    }
    m->s.steps++;
    return 0;
}

static void model_outputs(Instance *m) {
    const double *p = m->r;
    double s = (p[V0_KMS] - p[V_NAV_KMS]) / (p[V0_KMS] - p[VF_KMS]);
    double alt_ref = p[ALT0_KM] + (p[ALTF_KM] - p[ALT0_KM]) * s;
    double bank = p[SIGMA0] + (p[SIGMAF] - p[SIGMA0]) * s + p[K_ALT] * (p[ALT_NAV_KM] - alt_ref);
    m->r[BANK_CMD_DEG] = bank < 0.0 ? 0.0 : bank > 180.0 ? 180.0 : bank;
    m->i[0] = m->s.steps;
}
