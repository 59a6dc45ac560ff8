/*
 * DragGuidanceC: the ISS drag-tracking guidance law with the high-gain observer of the
 * drag rate (Yan & He, Eqs. 9-16). The specification is controller/ (its guidance computer,
 * controller/computer.py, and the functions it calls): each function here is the twin of
 * one there, named after it (the comment at each says which), operation for operation, so
 * both give the same IEEE results where the arithmetic allows (tests/controller/test_computer_spec.py
 * walks both over the same inputs). The parameter checks are controller/parameters.py's
 * table, written into model.h. The FMI glue (model_*) only copies values, as the Python
 * FMU fmu_src/python_fmus/drag_guidance.py does.
 *
 *   D'' = f + g0 u (Eq. 10, f with the sign correction of controller/guidance.py)
 *   u   = g0^-1 (-f + D*'' - (a/eps0^2) x1 - (b/eps0) x2), saturated to [-1, 1]
 *   sigma = arccos(u),  x1 = D - D*,  x2 = D' - D*' (measured, or the observer's xh2)
 *   observer: xh' = M xh + N x1,  M = [[-l1/eps, 1], [-l2/eps^2, -b/eps0]],
 *             N = [l1/eps, l2/eps^2 - a/eps0^2]; per sample period T with x1 held:
 *             exact: [Phi Gamma] = top rows of exp([[M T, N T], [0, 0]]) (expm3.c)
 *             euler: Phi = I + M T, Gamma = T N
 *             rk4:   Phi = sum_{k<=4} (MT)^k/k!, Gamma = T sum_{k<=3} (MT)^k/(k+1)! N
 * The reference drag D*(t), D*', D*'' is the quintic Hermite interpolant of the table in
 * resources/reference_trajectory.csv (controller/reference.py), read at instantiation.
 *
 * Guidance modes (controller/modes.py, its section 3 is the numeric spec):
 *   indexing = energy: D*(E), D*_E, D*_EE from the table's energy columns (quintic Hermite
 *     in E), E = V^2/2 - mu/r, the law given D*, D*_eff' = -D*_E D V and
 *     D*_eff'' = D*_EE D^2 V^2 - D*_E (D' V - D (D + g sin gamma));
 *   range_update: the reference terms times the filtered, frozen scale k, advanced in each
 *     step from the reference range to go (R*(t), or R*_trig(E, r)) and the vehicle's,
 *     target_downrange - downrange;
 *   drag_average_period P > 0: the drag and lift inputs are window means, brought forward
 *     to t (guidance.window_mean_to_now) with D' = k D*'(t) + xh2 and D'' = k D*''(t) in
 *     time indexing, the nominal Eq. 9 rate and D'' = 0 in energy indexing.
 *
 * Lateral logic (controller/lateral.py; lateral = true): the bank's sign chosen by
 *   LateralLogic.sample from the target offset delta = r0 asin(t . n) (n the velocity
 *   plane's normal, from the longitude, latitude and heading inputs) against the corridor
 *   d(V), the magnitude from the law with its cos saturated at +-cos(bank_margin).
 *
 * Timing: the outputs at t_k are a direct feedthrough of the inputs at t_k; fmi2DoStep(t, h)
 * advances the observer over [t, t + h] with the sample x1(t) held.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "glue.h"
#include "expm3.h"

#define DIVERGENCE_LIMIT 1.0e6
#define N_COLUMNS 13 /* controller/reference.py COLUMNS; later ones are skipped */
#define C_TIME 0
#define C_VELOCITY 5
#define C_DOWNRANGE 7
#define C_ENERGY 10
#define C_SLOPE 11
#define C_CURVATURE 12
#define K_MIN 0.5
#define K_MAX 2.0
#define REFERENCE_FILE "reference_trajectory.csv"

#define PI 3.141592653589793 /* Python's math.pi */

static const int INPUTS[] = {VR_DRAG_ACCEL, VR_LIFT_ACCEL, VR_VELOCITY, VR_FLIGHT_PATH_ANGLE,
                             VR_RADIUS, VR_DRAG_RATE, VR_DOWNRANGE, VR_LONGITUDE,
                             VR_LATITUDE, VR_HEADING};

/* ---- the reference profile (controller/reference.py) ------------------------------- */

/* ReferenceProfile.load with ReferenceProfile.__init__ and EnergyReference.__init__ */
static int load_reference(Instance *inst, ModelStatic *ref) {
    char path[4200], line[4096];
    FILE *fh;
    double *rows = NULL;
    size_t n_rows = 0, cap = 0;
    int header = 0, i, lineno = 0, n_cols = N_COLUMNS;
    snprintf(path, sizeof path, "%s%s", inst->resources, REFERENCE_FILE);
    fh = fopen(path, "r");
    if (!fh) {
        log_message(inst, ST_ERROR, "cannot open the reference table %s (the FMU's resources "
                    "folder is '%s')", path, inst->resources);
        return -1;
    }
    while (fgets(line, sizeof line, fh)) {
        char *p = line, *end;
        lineno++;
        while (*p == ' ' || *p == '\t') p++;
        if (*p == '#' || *p == '\n' || *p == '\r' || *p == 0) continue;
        if (!header) { /* the table's own columns first; later ones (if any) are skipped */
            int commas = 0;
            for (; *p; p++) commas += *p == ',';
            if (commas < N_COLUMNS - 1) {
                log_message(inst, ST_ERROR, "%s: expected a header of at least %d columns",
                            path, N_COLUMNS);
                goto fail;
            }
            n_cols = commas + 1;
            header = 1;
            continue;
        }
        if (n_rows == cap) {
            double *more;
            cap = cap ? 2 * cap : 4096;
            more = (double *)realloc(rows, cap * N_COLUMNS * sizeof(double));
            if (!more) { log_message(inst, ST_ERROR, "%s: out of memory", path); goto fail; }
            rows = more;
        }
        for (i = 0; i < n_cols; i++) {
            double x = strtod(p, &end);
            if (end == p || !isfinite(x)) {
                log_message(inst, ST_ERROR, "%s, line %d: column %d is not a finite number",
                            path, lineno, i + 1);
                goto fail;
            }
            if (i < N_COLUMNS) rows[n_rows * N_COLUMNS + i] = x;
            p = end;
            while (*p == ' ') p++;
            if (i < n_cols - 1) {
                if (*p != ',') {
                    log_message(inst, ST_ERROR, "%s, line %d: expected %d columns", path,
                                lineno, n_cols);
                    goto fail;
                }
                p++;
            }
        }
        n_rows++;
    }
    fclose(fh);
    fh = NULL;
    {
        double smin = INFINITY, smax = -INFINITY, sum = 0.0, h;
        size_t k;
        for (k = 1; k < n_rows; k++) {
            double st = rows[k * N_COLUMNS] - rows[(k - 1) * N_COLUMNS];
            if (st < smin) smin = st;
            if (st > smax) smax = st;
            sum += st;
        }
        if (n_rows < 2 || !(smin > 0.0) || smax - smin > 1e-9 * (sum / (n_rows - 1)) + 1e-12) {
            log_message(inst, ST_ERROR, "%s: reference table: time must be a uniform "
                        "increasing grid", path);
            goto fail;
        }
        ref->n = (int)(n_rows - 1);
        ref->t0 = rows[0];
        ref->dt = (rows[(n_rows - 1) * N_COLUMNS] - rows[0]) / (double)(n_rows - 1);
        ref->last = rows[(n_rows - 1) * N_COLUMNS + 1];
        ref->first[0] = rows[1]; ref->first[1] = rows[2]; ref->first[2] = rows[3];
        ref->coef = (double *)malloc((size_t)ref->n * 6 * sizeof(double));
        if (!ref->coef) { log_message(inst, ST_ERROR, "%s: out of memory", path); goto fail; }
        h = ref->dt;
        for (k = 0; k < (size_t)ref->n; k++) {
            const double *r0 = rows + k * N_COLUMNS, *r1 = r0 + N_COLUMNS;
            double y0 = r0[1], d0 = r0[2], dd0 = r0[3], y1 = r1[1], d1 = r1[2], dd1 = r1[3];
            double c0 = y0, c1 = h * d0, c2 = 0.5 * h * h * dd0;
            double a = y1 - (c0 + c1 + c2);
            double b = h * d1 - (c1 + 2.0 * c2);
            double c = h * h * dd1 - 2.0 * c2;
            double *o = ref->coef + 6 * k;
            o[0] = c0; o[1] = c1; o[2] = c2;
            o[3] = 10.0 * a - 4.0 * b + 0.5 * c;
            o[4] = -15.0 * a + 7.0 * b - c;
            o[5] = 6.0 * a - 3.0 * b + 0.5 * c;
        }
    }
    {   /* the nodes' time, downrange and the energy index (controller/modes.py) */
        int n1 = ref->n + 1;
        size_t k;
        double v_f;
        ref->time = (double *)malloc((size_t)n1 * sizeof(double));
        ref->downrange = (double *)malloc((size_t)n1 * sizeof(double));
        ref->e = (double *)malloc((size_t)n1 * sizeof(double));
        ref->eh = (double *)malloc((size_t)ref->n * sizeof(double));
        ref->ecoef = (double *)malloc((size_t)ref->n * 6 * sizeof(double));
        ref->range_to_go = (double *)malloc((size_t)n1 * sizeof(double));
        ref->velocity = (double *)malloc((size_t)n1 * sizeof(double));
        if (!ref->time || !ref->downrange || !ref->e || !ref->eh || !ref->ecoef
            || !ref->range_to_go || !ref->velocity) {
            log_message(inst, ST_ERROR, "%s: out of memory", path);
            goto fail;
        }
        for (k = 0; k < (size_t)n1; k++) {
            const double *row = rows + k * N_COLUMNS;
            ref->time[k] = row[C_TIME];
            ref->downrange[k] = row[C_DOWNRANGE];
            ref->e[k] = row[C_ENERGY];
            ref->velocity[k] = row[C_VELOCITY];
            if (k > 0 && !(ref->e[k] - ref->e[k - 1] < 0.0)) {
                log_message(inst, ST_ERROR, "%s: reference table: energy must decrease "
                            "strictly", path);
                goto fail;
            }
        }
        for (k = 0; k < (size_t)n1; k++)
            ref->range_to_go[k] = ref->downrange[n1 - 1] - ref->downrange[k];
        for (k = 0; k < (size_t)ref->n; k++) {
            const double *r0 = rows + k * N_COLUMNS, *r1 = r0 + N_COLUMNS;
            double h = r1[C_ENERGY] - r0[C_ENERGY];
            double y0 = r0[1], d0 = r0[C_SLOPE], dd0 = r0[C_CURVATURE];
            double y1 = r1[1], d1 = r1[C_SLOPE], dd1 = r1[C_CURVATURE];
            double c0 = y0, c1 = h * d0, c2 = 0.5 * h * h * dd0;
            double a = y1 - (c0 + c1 + c2);
            double b = h * d1 - (c1 + 2.0 * c2);
            double c = h * h * dd1 - 2.0 * c2;
            double *o = ref->ecoef + 6 * k;
            ref->eh[k] = h;
            o[0] = c0; o[1] = c1; o[2] = c2;
            o[3] = 10.0 * a - 4.0 * b + 0.5 * c;
            o[4] = -15.0 * a + 7.0 * b - c;
            o[5] = 6.0 * a - 3.0 * b + 0.5 * c;
        }
        ref->efirst[0] = rows[1]; ref->efirst[1] = rows[C_SLOPE];
        ref->efirst[2] = rows[C_CURVATURE];
        v_f = ref->velocity[n1 - 1];
        ref->mu_over_rf = 0.5 * v_f * v_f - ref->e[n1 - 1];
    }
    free(rows);
    return 0;
fail:
    if (fh) fclose(fh);
    free(rows);
    return -1;
}

/* ReferenceProfile.drag: (D*, D*', D*'') at time t */
static void reference_drag(const ModelStatic *ref, double t, double out[3]) {
    double x = (t - ref->t0) / ref->dt, s, h = ref->dt;
    const double *c;
    int i;
    if (x > ref->n) { out[0] = ref->last; out[1] = 0.0; out[2] = 0.0; return; }
    if (x < 0.0) { memcpy(out, ref->first, 3 * sizeof(double)); return; }
    i = (int)x;
    if (i > ref->n - 1) i = ref->n - 1;
    s = x - i;
    c = ref->coef + 6 * i;
    out[0] = c[0] + s * (c[1] + s * (c[2] + s * (c[3] + s * (c[4] + s * c[5]))));
    out[1] = (c[1] + s * (2.0 * c[2] + s * (3.0 * c[3] + s * (4.0 * c[4] + s * 5.0 * c[5])))) / h;
    out[2] = (2.0 * c[2] + s * (6.0 * c[3] + s * (12.0 * c[4] + s * 20.0 * c[5]))) / (h * h);
}

/* R*(t) = S*_f - S*(t), S* linear between nodes, held at the ends (modes.time_range_to_go,
   numpy's interp) */
static double time_range_to_go(const ModelStatic *ref, double t) {
    const double *x = ref->time, *y = ref->downrange;
    int n1 = ref->n + 1, lo = 0, hi = n1 - 1;
    double slope, out;
    if (!(t == t)) return NAN;
    if (t <= x[0]) return y[n1 - 1] - y[0];
    if (t >= x[n1 - 1]) return y[n1 - 1] - y[n1 - 1];
    while (hi - lo > 1) { /* x[lo] <= t < x[hi] */
        int mid = (lo + hi) / 2;
        if (x[mid] <= t) lo = mid; else hi = mid;
    }
    slope = (y[lo + 1] - y[lo]) / (x[lo + 1] - x[lo]);
    out = slope * (t - x[lo]) + y[lo];
    if (out != out) out = slope * (t - x[lo + 1]) + y[lo + 1];
    return y[n1 - 1] - out;
}

/* the interval i and fraction s of an energy strictly between the first and last nodes
   (EnergyReference._locate) */
static int energy_locate(const ModelStatic *ref, double energy, double *s) {
    int lo = 0, hi = ref->n; /* e[lo] >= energy > e[hi] */
    while (hi - lo > 1) {
        int mid = (lo + hi) / 2;
        if (ref->e[mid] >= energy) lo = mid; else hi = mid;
    }
    *s = (energy - ref->e[lo]) / ref->eh[lo];
    return lo;
}

/* D*(E), D*_E, D*_EE (EnergyReference.drag) */
static void energy_drag(const ModelStatic *ref, double energy, double out[3]) {
    double s, h, ds;
    const double *c;
    int i;
    if (energy >= ref->e[0]) { memcpy(out, ref->efirst, 3 * sizeof(double)); return; }
    if (energy <= ref->e[ref->n]) { out[0] = ref->last; out[1] = 0.0; out[2] = 0.0; return; }
    if (energy != energy) { out[0] = out[1] = out[2] = NAN; return; }
    i = energy_locate(ref, energy, &s);
    c = ref->ecoef + 6 * i;
    h = ref->eh[i];
    out[0] = c[0] + s * (c[1] + s * (c[2] + s * (c[3] + s * (c[4] + s * c[5]))));
    ds = c[1] + s * (2.0 * c[2] + s * (3.0 * c[3] + s * (4.0 * c[4] + s * 5.0 * c[5])));
    out[1] = ds / h;
    out[2] = (2.0 * c[2] + s * (6.0 * c[3] + s * (12.0 * c[4] + s * 20.0 * c[5]))) / (h * h);
}

/* R*_trig(E, r) = R*(E) - g_f (r - r*(E)) / D*_f (EnergyReference.range_to_trigger) */
static double energy_range_to_trigger(const ModelStatic *ref, double energy, double r,
                                      double mu) {
    double rtg, v, s, r_f, g_f, dr;
    int i;
    if (energy >= ref->e[0]) { rtg = ref->range_to_go[0]; v = ref->velocity[0]; }
    else if (energy <= ref->e[ref->n]) { rtg = 0.0; v = ref->velocity[ref->n]; }
    else if (energy != energy) return NAN;
    else {
        i = energy_locate(ref, energy, &s);
        rtg = ref->range_to_go[i] + s * (ref->range_to_go[i + 1] - ref->range_to_go[i]);
        v = ref->velocity[i] + s * (ref->velocity[i + 1] - ref->velocity[i]);
    }
    r_f = mu / ref->mu_over_rf;
    g_f = mu / (r_f * r_f);
    dr = r - mu / (0.5 * v * v - energy);
    return rtg - g_f * dr / ref->last;
}

/* ---- the law (controller/guidance.py) ---------------------------------------------- */

/* drag_rate_model: D' from the nominal drag dynamics (Eq. 9) */
static double drag_rate_model(double drag, double v, double gamma, double r, double hs,
                              double mu) {
    double g = mu / (r * r), s = sin(gamma);
    return drag * (-v * s / hs - 2.0 * drag / v - 2.0 * g * s / v);
}

/* drag_dynamics: f, g0 of D'' = f + g0 u; returns 0 where Python divides by zero (the
   outputs are NaN) */
static int drag_dynamics(double drag, double lift, double v, double gamma, double r, double hs,
                         double mu, double *f_out, double *g0_out) {
    double g, s, c, a_, drag_dot, v_dot, g_dot, gamma_dot0, a_dot0;
    if (r * r == 0.0 || v == 0.0 || v * v == 0.0 || r == 0.0 || hs == 0.0) return 0;
    g = mu / (r * r);
    s = sin(gamma);
    c = cos(gamma);
    a_ = -v * s / hs - 2.0 * drag / v - 2.0 * g * s / v;
    drag_dot = drag * a_;
    v_dot = -drag - g * s;
    g_dot = -2.0 * g * v * s / r;
    gamma_dot0 = (v / r - g / v) * c;
    a_dot0 = -(v_dot * s + v * c * gamma_dot0) / hs
             - 2.0 * (drag_dot * v - drag * v_dot) / (v * v)
             - 2.0 * (g_dot * s + g * c * gamma_dot0) / v
             + 2.0 * g * s * v_dot / (v * v);
    *f_out = drag * a_ * a_ + drag * a_dot0;
    *g0_out = -(v / hs + 2.0 * g / v) * lift * drag * c / v;
    return 1;
}

/* guidance_law (Eq. 14): u_raw, u (saturated), sigma; returns 0 where Python divides by
   zero */
/* command_from_nu: the command for nu = g0 u (guidance_law's end) */
static int command_from_nu(double nu, double g0, double out[3]) {
    double u_raw, u;
    if (g0 != 0.0) u_raw = nu / g0;
    else u_raw = nu != 0.0 ? -copysign(INFINITY, nu) : 0.0;
    if (u_raw != u_raw) { out[0] = out[1] = out[2] = u_raw; return 1; }
    u = u_raw > 1.0 ? 1.0 : u_raw < -1.0 ? -1.0 : u_raw;
    out[0] = u_raw; out[1] = u; out[2] = acos(u);
    return 1;
}

static int guidance_law(const ModelState *m, double f, double g0, double ddot_ref, double x1,
                        double x2, double out[3]) {
    double e0 = m->eps0, nu;
    if (e0 * e0 == 0.0) return 0;
    nu = -f + ddot_ref - m->a / (e0 * e0) * x1 - m->b / e0 * x2;
    return command_from_nu(nu, g0, out);
}

/* window_mean_to_now: (D, L) at t from their means over [t - P, t] */
static void window_mean_to_now(double *drag, double *lift, double rate, double ddot,
                               double window) {
    double mean = *drag, d = mean + rate * window / 2.0 - ddot * window * window / 6.0;
    *lift = mean != 0.0 ? *lift * (d / mean) : *lift;
    *drag = d;
}

/* ---- the modes (controller/modes.py) ----------------------------------------------- */

/* specific_energy: E = V^2/2 - mu/r */
static double specific_energy(double v, double r, double mu) { return 0.5 * v * v - mu / r; }

/* energy_reference_terms (with energy_derivatives): (D*, D*_eff', D*_eff'') of the
   energy-indexed law (E4, E5) from d_e = (D*(E), D*_E, D*_EE); rate: the D' the law uses */
static void energy_reference_terms(const double d_e[3], double drag, double rate, double v,
                                   double gamma, double r, double mu, double out[3]) {
    double g = mu / (r * r);
    double e_dot = -drag * v;
    double e_ddot = -(rate * v - drag * (drag + g * sin(gamma)));
    out[0] = d_e[0];
    out[1] = d_e[1] * e_dot;
    out[2] = d_e[2] * e_dot * e_dot + d_e[1] * e_ddot;
}

/* RangeUpdate.step (with raw_scale): the filtered, frozen scale k over one sample period */
static void range_update_step(ModelState *m, double ref_togo, double togo, double period) {
    double alpha, raw;
    if (m->frozen) return;
    if (togo < m->freeze) { m->frozen = 1; return; }
    alpha = 1.0 - exp(-period / m->tau);
    if (togo <= 0.0) raw = K_MAX;
    else {
        double q = ref_togo / togo;
        q = q > K_MIN ? q : K_MIN; /* Python's max(K_MIN, q), min(K_MAX, .) */
        raw = q < K_MAX ? q : K_MAX;
    }
    m->k += alpha * (raw - m->k);
}

/* ---- the lateral logic (controller/lateral.py) ------------------------------------- */

/* target_offset (with velocity_plane_normal and unit_position): delta [m], the target's
   distance from the velocity plane, positive to the left; NaN where Python raises (the
   cosine of an infinite angle) */
static double target_offset(double lon, double lat, double heading, double target_lon,
                            double target_lat, double radius) {
    double cp, sp, ct, st, ch, sh, r[3], v[3], n[3], tc, t[3], s;
    if (isinf(lon) || isinf(lat) || isinf(heading) || isinf(target_lon) || isinf(target_lat))
        return NAN;
    cp = cos(lon); sp = sin(lon);
    ct = cos(lat); st = sin(lat);
    ch = cos(heading); sh = sin(heading);
    r[0] = ct * cp; r[1] = ct * sp; r[2] = st;
    v[0] = -ch * st * cp - sh * sp; v[1] = -ch * st * sp + sh * cp; v[2] = ch * ct;
    n[0] = r[1] * v[2] - r[2] * v[1];
    n[1] = r[2] * v[0] - r[0] * v[2];
    n[2] = r[0] * v[1] - r[1] * v[0];
    tc = cos(target_lat);
    t[0] = tc * cos(target_lon); t[1] = tc * sin(target_lon); t[2] = sin(target_lat);
    s = n[0] * t[0] + n[1] * t[1] + n[2] * t[2];
    s = s < 1.0 ? s : 1.0;   /* Python's max(-1.0, min(1.0, s)) */
    s = s > -1.0 ? s : -1.0;
    return radius * asin(s);
}

/* LateralSettings.corridor: d(V) [m] */
static double lateral_corridor(const ModelState *m, double velocity) {
    double x = (velocity - m->cor_vlow) / (m->cor_vhigh - m->cor_vlow);
    x = x < 0.0 ? 0.0 : (1.0 < x ? 1.0 : x); /* 0.0 if x < 0.0 else min(x, 1.0) */
    return m->cor_low + (m->cor_high - m->cor_low) * pow(x, m->cor_p);
}

/* margin_cos: the law's cos clipped to [-cos m, cos m] */
static double margin_cos(double u, double margin) {
    double c = cos(margin);
    return u > c ? c : (-c > u ? -c : u); /* c if u > c else max(u, -c) */
}

/* LateralLogic.sample: the signed bank command [rad] at t from the law's magnitude, the
   target offset, V and whether the range update is frozen; sampled again at the same t it
   re-decides from the state before that sample */
static int bm_cheap_reversal(const ModelState *m, double reversed_bank);

static double lateral_sample(ModelState *m, double t, double magnitude, double offset,
                             double velocity, int frozen, int cheap_from_model) {
    double mg = m->margin, d;
    int outside;
    if (m->have_t && t == m->lat_t) {
        m->sign = m->before_sign;
        m->last_reversal = m->before_last;
        m->reversals = m->before_reversals;
    } else {
        m->have_t = 1;
        m->lat_t = t;
        m->before_sign = m->sign;
        m->before_last = m->last_reversal;
        m->before_reversals = m->reversals;
    }
    /* m if magnitude < m else min(magnitude, pi - m) */
    magnitude = magnitude < mg ? mg : (PI - mg < magnitude ? PI - mg : magnitude);
    if (m->sign == 0.0) {
        m->sign = offset > 0.0 ? -1.0 : 1.0;
        return m->sign * magnitude;
    }
    d = lateral_corridor(m, velocity);
    outside = m->sign > 0.0 ? offset > d : offset < -d;
    if (outside && !frozen && velocity > m->rev_vmin
        && t - m->last_reversal >= m->rev_interval
        && ((cheap_from_model ? bm_cheap_reversal(m, -m->sign * magnitude)
             : 2.0 * (PI - magnitude < magnitude ? PI - magnitude : magnitude) <= m->rev_swing)
            || fabs(offset) > m->critical * d)) {
        m->sign = -m->sign;
        m->last_reversal = t;
        m->reversals += 1;
    }
    return m->sign * magnitude;
}

/* ---- the guidance's actuator model (controller/bank_model.py) ----------------------- */

#define TWO_PI (2.0 * PI)
#define BM_LEAD (150.0 * (PI / 180.0))
#define BM_QUADRATURE 8
#define BM_SIMPSON_PANEL 0.5
#define BM_CURVE_TOL 1e-12

/* slew(): up to three constant-acceleration phases and the start rate they use */
typedef struct {
    int n;
    double dt[3], acc[3], w[3], w0;
} Slew;

/* wrap_angle: x wrapped to [-pi, pi) */
static double wrap_angle(double x) {
    double y = fmod(x + PI, TWO_PI);
    if (y < 0.0) y += TWO_PI;
    return y - PI;
}

/* reversal_time: rest to rest over |delta| */
static double reversal_time(double delta, double wm, double am) {
    double d = fabs(delta);
    if (am <= 0.0) return wm > 0.0 ? d / wm : 0.0;
    if (wm <= 0.0 || d <= wm * wm / am) return 2.0 * sqrt(d / am);
    return d / wm + wm / am;
}

/* slew: the time-optimal turn by e (not wrapped) from rate w0 to rest */
static void slew(double e, double w0, double wm, double am, Slew *s) {
    double margin, sg, big_e, big_w0, wp, t1, t2;
    s->n = 0;
    s->w0 = 0.0;
    if (am <= 0.0) { /* the rate jumps */
        if (wm <= 0.0 || e == 0.0) return;
        s->n = 1;
        s->dt[0] = fabs(e) / wm; s->acc[0] = 0.0; s->w[0] = copysign(wm, e);
        return;
    }
    if (wm > 0.0) w0 = -wm > (wm < w0 ? wm : w0) ? -wm : (wm < w0 ? wm : w0);
    margin = e - w0 * fabs(w0) / (2.0 * am);
    if (fabs(margin) <= BM_CURVE_TOL) {
        if (w0 == 0.0) return;
        s->n = 1;
        s->w0 = w0;
        s->dt[0] = fabs(w0) / am; s->acc[0] = -copysign(am, w0); s->w[0] = w0;
        return;
    }
    s->w0 = w0;
    sg = margin > 0.0 ? 1.0 : -1.0;
    big_e = sg * e;
    big_w0 = sg * w0;
    wp = (2.0 * am * big_e + big_w0 * big_w0) / 2.0;
    wp = sqrt(wp > 0.0 ? wp : 0.0);
    if (wm > 0.0 && wp > wm) wp = wm;
    t1 = (wp - big_w0) / am;
    t1 = t1 > 0.0 ? t1 : 0.0;
    t2 = 0.0;
    if (wp > 0.0) {
        t2 = (big_e - (2.0 * wp * wp - big_w0 * big_w0) / (2.0 * am)) / wp;
        t2 = t2 > 0.0 ? t2 : 0.0;
    }
    s->n = 3;
    s->dt[0] = t1; s->acc[0] = sg * am; s->w[0] = w0;
    s->dt[1] = t2; s->acc[1] = 0.0; s->w[1] = sg * wp;
    s->dt[2] = wp / am; s->acc[2] = -sg * am; s->w[2] = sg * wp;
}

/* slew_state: the bank turned at tau of a slew by e (and its rate, if asked) */
static double slew_state(const Slew *s, double e, double tau, double *rate) {
    double turned = 0.0, w = s->w0, left = tau;
    int i;
    for (i = 0; i < s->n; i++) {
        w = s->w[i];
        if (left <= s->dt[i]) {
            if (rate) *rate = w + s->acc[i] * left;
            return turned + w * left + 0.5 * s->acc[i] * left * left;
        }
        turned += w * s->dt[i] + 0.5 * s->acc[i] * s->dt[i] * s->dt[i];
        left -= s->dt[i];
    }
    if (rate) *rate = 0.0;
    return e;
}

static double slew_duration(const Slew *s) {
    double d = 0.0;
    int i;
    for (i = 0; i < s->n; i++) d += s->dt[i];
    return d;
}

/* BankModel.mean_cos: the mean cos of the model's bank over [0, interval] of a slew */
static double bm_mean_cos(const ModelState *m, const Slew *s, double e, double interval) {
    int k, j;
    double h, acc = 0.0;
    if (interval <= 0.0) return cos(m->bm_angle);
    k = (int)ceil(interval / BM_SIMPSON_PANEL);
    if (k < 1) k = 1;
    h = interval / (2 * k);
    for (j = 0; j <= 2 * k; j++) {
        double w = (j == 0 || j == 2 * k) ? 1.0 : (j % 2 ? 4.0 : 2.0);
        acc += w * cos(m->bm_angle + slew_state(s, e, j * h, NULL));
    }
    return acc * h / 3.0 / interval;
}

/* BankModel.predicted_cos; returns 0 where Python returns None */
static int bm_predicted_cos(const ModelState *m, double *c) {
    double e;
    Slew s;
    if (!m->bm_have_held || m->bm_horizon <= 0.0) return 0;
    e = wrap_angle(m->bm_held - m->bm_angle);
    slew(e, m->bm_rate, m->bank_rate_limit, m->bank_accel_limit, &s);
    *c = bm_mean_cos(m, &s, e, m->bm_horizon);
    return 1;
}

/* BankModel.command_weight */
static double bm_command_weight(const ModelState *m, double c) {
    double held = m->bm_held, d = fabs(held) < 0.5 * PI ? PI / 180.0 : -(PI / 180.0), e, w;
    Slew s;
    if (held < 0.0) d = -d;
    e = wrap_angle(held + d - m->bm_angle);
    slew(e, m->bm_rate, m->bank_rate_limit, m->bank_accel_limit, &s);
    w = (bm_mean_cos(m, &s, e, m->bm_horizon) - c) / (cos(held + d) - cos(held));
    return w < 0.0 ? 0.0 : (w > 1.0 ? 1.0 : w);
}

/* BankModel.lift_cost */
static double bm_lift_cost(const ModelState *m, double e, double u) {
    Slew s;
    double d, c = 0.0;
    int i;
    slew(e, m->bm_rate, m->bank_rate_limit, m->bank_accel_limit, &s);
    d = slew_duration(&s);
    for (i = 0; i < BM_QUADRATURE; i++) {
        double turned = slew_state(&s, e, d * (i + 0.5) / BM_QUADRATURE, NULL);
        double dc = cos(m->bm_angle + turned) - u;
        c += dc * dc;
    }
    return c * d / BM_QUADRATURE;
}

/* BankModel.cheap_reversal */
static int bm_cheap_reversal(const ModelState *m, double reversed_bank) {
    double e1 = wrap_angle(reversed_bank - m->bm_angle), e2, d1, d2;
    Slew s;
    e2 = e1 >= 0.0 ? e1 - TWO_PI : e1 + TWO_PI;
    slew(e1, m->bm_rate, m->bank_rate_limit, m->bank_accel_limit, &s);
    d1 = slew_duration(&s);
    slew(e2, m->bm_rate, m->bank_rate_limit, m->bank_accel_limit, &s);
    d2 = slew_duration(&s);
    return (d2 < d1 ? d2 : d1)
        <= reversal_time(m->rev_swing, m->bank_rate_limit, m->bank_accel_limit);
}

/* BankModel.plan: the command toward target and its way round */
static double bm_plan(const ModelState *m, double target, double u, int reversed_now,
                      double sign, double *direction) {
    double e1, e;
    *direction = m->bm_direction;
    if (!m->bm_started) { *direction = 0.0; return target; }
    e1 = wrap_angle(target - m->bm_angle);
    if (reversed_now) {
        double e2 = e1 >= 0.0 ? e1 - TWO_PI : e1 + TWO_PI;
        *direction = copysign(1.0, bm_lift_cost(m, e2, u) < bm_lift_cost(m, e1, u) ? e2 : e1);
    }
    if (m->bm_angle * sign > 0.0) *direction = 0.0;
    e = e1;
    if (*direction != 0.0 && (e1 > 0.0) != (*direction > 0.0) && e1 != 0.0)
        e = e1 + *direction * TWO_PI;
    e = e > BM_LEAD ? BM_LEAD : (-BM_LEAD > e ? -BM_LEAD : e);
    return wrap_angle(m->bm_angle + e);
}

/* BankModel.hold and BankModel.step: the mean cos of the model's bank over the step */
static double bm_step(ModelState *m, double h) {
    double e, mean, turned, rate;
    Slew s;
    if (!m->bm_started) {
        m->bm_angle = wrap_angle(m->pend_bank);
        m->bm_rate = 0.0;
        m->bm_started = 1;
    }
    m->bm_direction = m->pend_direction;
    m->bm_held = m->pend_bank;
    m->bm_have_held = 1;
    e = wrap_angle(m->bm_held - m->bm_angle);
    slew(e, m->bm_rate, m->bank_rate_limit, m->bank_accel_limit, &s);
    mean = bm_mean_cos(m, &s, e, h);
    turned = slew_state(&s, e, h, &rate);
    m->bm_rate = rate;
    m->bm_angle = wrap_angle(m->bm_angle + turned);
    return mean;
}

/* ---- the observer (controller/observer.py) ----------------------------------------- */

/* discretize: (Phi, Gamma) of one sample period; m->method is the position of the method
   in controller/observer.py DISCRETIZATIONS (0 exact, 1 euler, 2 rk4) */
static void discretize(ModelState *m, double period) {
    double mt[2][2], *o = m->coef;
    int i, j;
    for (i = 0; i < 2; i++) for (j = 0; j < 2; j++) mt[i][j] = m->m[i][j] * period;
    if (m->method == 0) {
        double aug[3][3] = {{mt[0][0], mt[0][1], m->n[0] * period},
                            {mt[1][0], mt[1][1], m->n[1] * period},
                            {0.0, 0.0, 0.0}}, e[3][3];
        expm3(aug, e);
        o[0] = e[0][0]; o[1] = e[0][1]; o[2] = e[1][0]; o[3] = e[1][1];
        o[4] = e[0][2]; o[5] = e[1][2];
    } else if (m->method == 1) {
        o[0] = 1.0 + mt[0][0]; o[1] = mt[0][1]; o[2] = mt[1][0]; o[3] = 1.0 + mt[1][1];
        o[4] = m->n[0] * period; o[5] = m->n[1] * period;
    } else {
        double m2[2][2], m3[2][2], m4[2][2], ph[2][2], sg[2][2];
        for (i = 0; i < 2; i++)
            for (j = 0; j < 2; j++) m2[i][j] = mt[i][0] * mt[0][j] + mt[i][1] * mt[1][j];
        for (i = 0; i < 2; i++)
            for (j = 0; j < 2; j++) m3[i][j] = m2[i][0] * mt[0][j] + m2[i][1] * mt[1][j];
        for (i = 0; i < 2; i++)
            for (j = 0; j < 2; j++) m4[i][j] = m3[i][0] * mt[0][j] + m3[i][1] * mt[1][j];
        for (i = 0; i < 2; i++)
            for (j = 0; j < 2; j++) {
                double eye = i == j ? 1.0 : 0.0;
                ph[i][j] = eye + mt[i][j] + m2[i][j] / 2.0 + m3[i][j] / 6.0 + m4[i][j] / 24.0;
                sg[i][j] = period * (eye + mt[i][j] / 2.0 + m2[i][j] / 6.0 + m3[i][j] / 24.0);
            }
        o[0] = ph[0][0]; o[1] = ph[0][1]; o[2] = ph[1][0]; o[3] = ph[1][1];
        o[4] = sg[0][0] * m->n[0] + sg[0][1] * m->n[1];
        o[5] = sg[1][0] * m->n[0] + sg[1][1] * m->n[1];
    }
    m->period = period;
    m->have_period = 1;
}

/* HighGainObserver.step: one sample period with the measurement x1 held */
static void observer_step(ModelState *m, double x1, double period) {
    double z1, z2;
    if (!m->have_period || period != m->period) discretize(m, period);
    z1 = m->x1_hat;
    z2 = m->x2_hat;
    m->x1_hat = m->coef[0] * z1 + m->coef[1] * z2 + m->coef[4] * x1;
    m->x2_hat = m->coef[2] * z1 + m->coef[3] * z2 + m->coef[5] * x1;
}

/* disturbance_gain: Gamma_d of a disturbance on the x2 channel held over the period */
static void disturbance_gain(ModelState *m, double period) {
    double mt[2][2], *o = m->dcoef;
    int i, j;
    for (i = 0; i < 2; i++) for (j = 0; j < 2; j++) mt[i][j] = m->m[i][j] * period;
    if (m->method == 0) {
        double aug[3][3] = {{mt[0][0], mt[0][1], 0.0 * period},
                            {mt[1][0], mt[1][1], 1.0 * period},
                            {0.0, 0.0, 0.0}}, e[3][3];
        expm3(aug, e);
        o[0] = e[0][2]; o[1] = e[1][2];
    } else if (m->method == 1) {
        o[0] = 0.0 * period; o[1] = 1.0 * period;
    } else {
        double m2[2][2], m3[2][2], sg[2][2];
        for (i = 0; i < 2; i++)
            for (j = 0; j < 2; j++) m2[i][j] = mt[i][0] * mt[0][j] + mt[i][1] * mt[1][j];
        for (i = 0; i < 2; i++)
            for (j = 0; j < 2; j++) m3[i][j] = m2[i][0] * mt[0][j] + m2[i][1] * mt[1][j];
        for (i = 0; i < 2; i++)
            for (j = 0; j < 2; j++) {
                double eye = i == j ? 1.0 : 0.0;
                sg[i][j] = period * (eye + mt[i][j] / 2.0 + m2[i][j] / 6.0 + m3[i][j] / 24.0);
            }
        o[0] = sg[0][0] * 0.0 + sg[0][1] * 1.0;
        o[1] = sg[1][0] * 0.0 + sg[1][1] * 1.0;
    }
    m->dperiod = period;
    m->have_dperiod = 1;
}

/* HighGainObserver.step with a disturbance d on the x2 channel */
static void observer_step_disturbed(ModelState *m, double x1, double period, double d) {
    observer_step(m, x1, period);
    if (!m->have_dperiod || period != m->dperiod) disturbance_gain(m, period);
    m->x1_hat += m->dcoef[0] * d;
    m->x2_hat += m->dcoef[1] * d;
}

/* HighGainObserver.diverged */
static int observer_diverged(const ModelState *m) {
    return !(fabs(m->x1_hat) <= DIVERGENCE_LIMIT && fabs(m->x2_hat) <= DIVERGENCE_LIMIT);
}

/* ---- the parameters (controller/parameters.py; the table is in model.h) ------------ */

/* the position of s among words (NULL-terminated), -1 if none */
static int word_index(const char *s, const char *const *words) {
    int i;
    for (i = 0; words[i]; i++) if (s && strcmp(s, words[i]) == 0) return i;
    return -1;
}

static void problem(char *buf, size_t n, const char *name, double value, const char *what) {
    char num[40];
    size_t len = strlen(buf);
    snprintf(buf + len, n - len, "%s%s = %s: %s", len ? "; " : "", name,
             py_repr(value, num, sizeof num), what);
}

/* problems: 'name = value: rule' for each parameter the table refuses, in its order,
   joined by "; " into buf; then the corridor's wide end above its narrow end */
static void parameter_problems(const Instance *inst, char *buf, size_t n) {
    int i, corridor_ok = 1;
    double lo = inst->real[VR_LATERAL_CORRIDOR_VELOCITY_LOW];
    double hi = inst->real[VR_LATERAL_CORRIDOR_VELOCITY_HIGH];
    for (i = 0; i < N_PARAMETER_RULES; i++) {
        const ParameterRule *p = &PARAMETER_RULES[i];
        if (p->is_word) {
            const char *s = inst->string[p->vr];
            if (word_index(s, p->words) < 0) {
                size_t len = strlen(buf);
                snprintf(buf + len, n - len, "%s%s = '%.200s': %s", len ? "; " : "",
                         VAR_NAMES[p->vr], s ? s : "", p->rule);
            }
        } else {
            double x = inst->real[p->vr];
            if (!(isfinite(x) && x <= p->upper && (p->closed ? x >= p->lower : x > p->lower))) {
                problem(buf, n, VAR_NAMES[p->vr], x, p->rule);
                if (p->vr == VR_LATERAL_CORRIDOR_VELOCITY_LOW
                    || p->vr == VR_LATERAL_CORRIDOR_VELOCITY_HIGH)
                    corridor_ok = 0;
            }
        }
    }
    if (corridor_ok && !(hi > lo)) {
        char a[40], b[40];
        size_t len = strlen(buf);
        snprintf(buf + len, n - len, "%s%s = %s: must be above %s = %s", len ? "; " : "",
                 VAR_NAMES[VR_LATERAL_CORRIDOR_VELOCITY_HIGH], py_repr(hi, a, sizeof a),
                 VAR_NAMES[VR_LATERAL_CORRIDOR_VELOCITY_LOW], py_repr(lo, b, sizeof b));
    }
}

/* ---- the guidance computer (controller/computer.py) -------------------------------- */

/* GuidanceSettings.from_parameters and GuidanceComputer.__init__: the settings from the
   parameters (checked before), the observer at zero, the scale at 1 */
static void guidance_start(ModelState *m, const Instance *inst) {
    const double *v = inst->real;
    memset(m, 0, sizeof *m);
    m->eps0 = v[VR_EPS0]; m->a = v[VR_A]; m->b = v[VR_B];
    m->l1 = v[VR_L1]; m->l2 = v[VR_L2]; m->eps = v[VR_EPS];
    m->hs = v[VR_SCALE_HEIGHT]; m->mu = v[VR_MU];
    m->measured = strcmp(inst->string[VR_DRAG_RATE_SOURCE], "measured") == 0;
    m->method = word_index(inst->string[VR_OBSERVER_DISCRETIZATION],
                           WORDS_OBSERVER_DISCRETIZATION);
    m->window = v[VR_DRAG_AVERAGE_PERIOD];
    m->energy = strcmp(inst->string[VR_INDEXING], "energy") == 0;
    m->update = inst->boolean[VR_RANGE_UPDATE] != 0;
    m->tau = v[VR_RANGE_UPDATE_TIME_CONSTANT];
    m->freeze = v[VR_RANGE_UPDATE_FREEZE_RANGE];
    m->target = v[VR_TARGET_DOWNRANGE];
    m->k = 1.0;
    m->frozen = 0;
    m->held_t = 0.0;
    m->held_x1 = 0.0;
    m->held_energy = m->held_r = m->held_range_to_go = NAN;
    m->lateral = inst->boolean[VR_LATERAL] != 0;
    m->cor_low = v[VR_LATERAL_CORRIDOR_LOW];
    m->cor_high = v[VR_LATERAL_CORRIDOR_HIGH];
    m->cor_vlow = v[VR_LATERAL_CORRIDOR_VELOCITY_LOW];
    m->cor_vhigh = v[VR_LATERAL_CORRIDOR_VELOCITY_HIGH];
    m->cor_p = v[VR_LATERAL_CORRIDOR_EXPONENT];
    m->rev_interval = v[VR_LATERAL_REVERSAL_MIN_INTERVAL];
    m->rev_vmin = v[VR_LATERAL_REVERSAL_MIN_VELOCITY];
    m->rev_swing = v[VR_LATERAL_REVERSAL_MAX_SWING];
    m->critical = v[VR_LATERAL_CRITICAL_CORRIDOR_FACTOR];
    m->margin = v[VR_LATERAL_BANK_MARGIN];
    m->target_lon = v[VR_TARGET_LONGITUDE];
    m->target_lat = v[VR_TARGET_LATITUDE];
    m->r0 = v[VR_PLANET_RADIUS];
    m->sign = 0.0; /* LateralLogic.__init__ */
    m->last_reversal = -INFINITY;
    m->reversals = 0;
    m->have_t = 0;
    m->bank_rate_limit = v[VR_BANK_RATE_LIMIT];
    m->bank_accel_limit = v[VR_BANK_ACCELERATION_LIMIT];
    m->feed = v[VR_BANK_MODEL_FEED];
    m->aware = m->bank_rate_limit > 0.0 || m->bank_accel_limit > 0.0;
    m->bm_horizon = m->bank_rate_limit > 0.0 && m->bank_accel_limit > 0.0
        ? m->bank_rate_limit / m->bank_accel_limit : 0.0;
    m->bm_angle = m->bm_rate = m->bm_direction = m->bm_held = 0.0;
    m->bm_started = m->bm_have_held = 0;
    m->pend_bank = NAN;
    m->pend_direction = 0.0;
    m->law_g0 = m->law_u = m->law_nu = 0.0;
    m->have_dperiod = 0;
    m->m[0][0] = -m->l1 / m->eps;
    m->m[0][1] = 1.0;
    m->m[1][0] = -m->l2 / pow(m->eps, 2.0);
    m->m[1][1] = -m->b / m->eps0;
    m->n[0] = m->l1 / m->eps;
    m->n[1] = m->l2 / pow(m->eps, 2.0) - m->a / pow(m->eps0, 2.0);
    m->ready = 1;
}

/* GuidanceComputer.sample: the outputs at time t from the inputs at t. Where Python raises
   (a division by zero, the sine of an infinite angle) the values not yet computed stay NaN
   (goto done). */
static void guidance_sample(ModelState *m, const ModelStatic *fixed, double t,
                            const GuidanceInputs *u, GuidanceOutputs *out) {
    double ref[3] = {NAN, NAN, NAN}, d_e[3], cmd[3] = {NAN, NAN, NAN}, terms[3];
    double x1 = NAN, rate = NAN, energy = NAN, f, g0 = NAN, nu = NAN, k, offset, corridor;
    double sign = 0.0;
    int reversals = 0, reversed_now = 0;
    double drag = u->drag_accel, lift = u->lift_accel, vel = u->velocity;
    double gamma = u->flight_path_angle, r = u->radius;
    k = m->update ? m->k : 1.0;
    if (r == 0.0) goto done;
    energy = specific_energy(vel, r, m->mu);
    if (m->window != 0.0) { /* an integrating accelerometer's mean, brought forward to t_k */
        double now_rate, now_ddot;
        if (m->energy) { /* the nominal drag-rate model (Eq. 9) */
            if (r * r == 0.0 || vel == 0.0 || isinf(gamma)) goto done;
            now_rate = drag_rate_model(drag, vel, gamma, r, m->hs, m->mu);
            now_ddot = 0.0;
        } else { /* the guidance's own estimate D*' + xh2, and D*'' */
            double t3[3];
            reference_drag(fixed, t, t3);
            now_rate = k * t3[1] + m->x2_hat;
            now_ddot = k * t3[2];
        }
        window_mean_to_now(&drag, &lift, now_rate, now_ddot, m->window);
    }
    if (m->energy) {
        if (r * r == 0.0 || isinf(gamma)) goto done;
        energy_drag(fixed, energy, d_e);
        energy_reference_terms(d_e, drag, 0.0, vel, gamma, r, m->mu, terms);
        ref[0] = terms[0];
        ref[1] = terms[1];
    } else {
        reference_drag(fixed, t, ref);
    }
    ref[0] = k * ref[0];
    ref[1] = k * ref[1];
    x1 = drag - ref[0];
    rate = m->measured ? u->drag_rate : ref[1] + m->x2_hat;
    if (m->energy) { /* D*_eff'' needs the drag rate the law uses (modes.py, E5) */
        energy_reference_terms(d_e, drag, rate, vel, gamma, r, m->mu, terms);
        ref[2] = k * terms[2];
    } else if (k != 1.0) {
        ref[2] = k * ref[2];
    }
    if (!drag_dynamics(drag, lift, vel, gamma, r, m->hs, m->mu, &f, &g0)) {
        cmd[0] = cmd[1] = cmd[2] = NAN;
        g0 = NAN;
    } else if (!m->aware) {
        if (!guidance_law(m, f, g0, ref[2], x1, rate - ref[1], cmd))
            cmd[0] = cmd[1] = cmd[2] = NAN;
    } else { /* the error the actuator's lag will meet, the law solved (bank_model.py, 1.) */
        double e0 = m->eps0, x2 = rate - ref[1], ka, kb, c;
        if (e0 * e0 == 0.0) { g0 = NAN; goto done; }
        ka = -m->a / (e0 * e0);
        kb = -m->b / e0;
        if (!bm_predicted_cos(m, &c)) {
            nu = -f + ref[2] + ka * x1 + kb * x2;
        } else {
            double tau = m->bm_horizon, w = bm_command_weight(m, c);
            double big_b = ka * tau * tau / 2.0 + kb * tau;
            double nu0 = -f + ref[2] + ka * (x1 + x2 * tau) + kb * x2;
            nu = (nu0 + big_b * (f + g0 * c - ref[2] - g0 * w * cos(m->bm_held)))
                / (1.0 - big_b * w);
        }
        command_from_nu(nu, g0, cmd);
    }
done:
    offset = target_offset(u->longitude, u->latitude, u->heading, m->target_lon,
                           m->target_lat, m->r0);
    corridor = lateral_corridor(m, vel);
    if (m->lateral) { /* the sign from the lateral logic, the bank margin */
        cmd[1] = margin_cos(cmd[0], m->margin);
        cmd[2] = lateral_sample(m, t, acos(cmd[1]), offset, vel, m->update && m->frozen,
                                m->aware && m->bm_started);
        reversals = m->reversals;
        sign = m->sign;
        reversed_now = m->last_reversal == t && reversals > 0;
    }
    if (m->aware) { /* the way round, within what the actuator turns (2.) */
        double direction;
        cmd[2] = bm_plan(m, cmd[2], cmd[1], reversed_now, sign, &direction);
        m->pend_bank = cmd[2];
        m->pend_direction = direction;
        m->law_g0 = g0;
        m->law_u = cmd[1];
        m->law_nu = nu;
    }
    m->held_t = t;
    m->held_x1 = x1;
    m->held_energy = energy;
    m->held_r = r;
    m->held_range_to_go = m->target - u->downrange;
    out->bank_angle = cmd[2];
    out->bank_cos = cmd[1];
    /* clipped as controller/computer.py's U_RAW_LIMIT: an output is a finite number */
    out->bank_cos_unsaturated = cmd[0] > 1e300 ? 1e300 : cmd[0] < -1e300 ? -1e300 : cmd[0];
    out->drag_ref = ref[0];
    out->drag_rate_ref = ref[1];
    out->drag_ddot_ref = ref[2];
    out->drag_error = x1;
    out->drag_rate_estimate = ref[1] + m->x2_hat;
    out->drag_error_estimate = m->x1_hat;
    out->drag_rate_error_estimate = m->x2_hat;
    out->drag_rate_used = rate;
    out->range_scale = k;
    out->specific_energy = energy;
    out->target_offset = offset;
    out->lateral_corridor = corridor;
    out->bank_reversals = reversals;
}

/* GuidanceComputer.step: advance over [t, t + h] from the last sample (its x1 and ranges
   held) */
static void guidance_step(ModelState *m, const ModelStatic *fixed, double h) {
    if (!m->aware) {
        observer_step(m, m->held_x1, h);
    } else { /* the model over the step; the observer told the saturation (4.) */
        double mean = bm_step(m, h), d = m->law_g0 * m->law_u - m->law_nu;
        if (m->feed != 0.0) d += m->feed * m->law_g0 * (mean - m->law_u);
        observer_step_disturbed(m, m->held_x1, h, d);
    }
    if (m->update) {
        double ref_togo = m->energy
            ? energy_range_to_trigger(fixed, m->held_energy, m->held_r, m->mu)
            : time_range_to_go(fixed, m->held_t);
        range_update_step(m, ref_togo, m->held_range_to_go, h);
    }
}

/* ---- the model interface (the glue's calls; fmu_src/python_fmus/drag_guidance.py is the Python
   FMU's twin: values copied into and out of the guidance computer) ------------------- */

int model_instantiate(Instance *inst) {
    ModelStatic *ref = (ModelStatic *)calloc(1, sizeof(ModelStatic));
    if (!ref) { log_message(inst, ST_ERROR, "fmi2Instantiate: out of memory"); return -1; }
    inst->fixed = ref;
    if (load_reference(inst, ref) != 0) return -1;
    model_reset(inst);
    return 0;
}

void model_free(Instance *inst) {
    if (inst->fixed) {
        free(inst->fixed->coef); free(inst->fixed->time); free(inst->fixed->downrange);
        free(inst->fixed->e); free(inst->fixed->eh); free(inst->fixed->ecoef);
        free(inst->fixed->range_to_go); free(inst->fixed->velocity);
    }
    free(inst->fixed);
    inst->fixed = NULL;
}

void model_reset(Instance *inst) { memset(&inst->state, 0, sizeof inst->state); }

/* DragGuidance._initial_outputs: in Initialization Mode, the outputs an importer may read
   before it sets any input, from the inputs' current values (their start values: the entry
   interface) and the parameters set so far, by a provisional computer (the guidance's own
   is made at the exit); nothing when a parameter is refused (the exit says why) */
void model_initial_outputs(Instance *inst) {
    char problems[1900] = "";
    ModelState keep = inst->state;
    parameter_problems(inst, problems, sizeof problems);
    if (problems[0]) return;
    guidance_start(&inst->state, inst);
    model_update(inst);
    inst->state = keep;
}

/* DragGuidance.exit_initialization_mode */
int model_exit_initialization(Instance *inst) {
    char problems[1900] = ""; /* every rule wrong at once: about 1700 characters */
    parameter_problems(inst, problems, sizeof problems);
    if (problems[0]) {
        snprintf(inst->error, sizeof inst->error, "invalid parameters: %s", problems);
        log_message(inst, ST_ERROR, "[%s] invalid parameters: %s", inst->name, problems);
        return -1;
    }
    guidance_start(&inst->state, inst);
    return 0;
}

/* DragGuidance._update_outputs: the guidance sample at the current time and inputs */
void model_update(Instance *inst) {
    double *v = inst->real;
    GuidanceInputs u;
    GuidanceOutputs o;
    if (!inst->state.ready) return;
    u.drag_accel = v[VR_DRAG_ACCEL];
    u.lift_accel = v[VR_LIFT_ACCEL];
    u.velocity = v[VR_VELOCITY];
    u.flight_path_angle = v[VR_FLIGHT_PATH_ANGLE];
    u.radius = v[VR_RADIUS];
    u.drag_rate = v[VR_DRAG_RATE];
    u.downrange = v[VR_DOWNRANGE];
    u.longitude = v[VR_LONGITUDE];
    u.latitude = v[VR_LATITUDE];
    u.heading = v[VR_HEADING];
    guidance_sample(&inst->state, inst->fixed, inst->time, &u, &o);
    v[VR_BANK_ANGLE] = o.bank_angle;
    v[VR_BANK_COS] = o.bank_cos;
    v[VR_BANK_COS_UNSATURATED] = o.bank_cos_unsaturated;
    v[VR_DRAG_REF] = o.drag_ref;
    v[VR_DRAG_RATE_REF] = o.drag_rate_ref;
    v[VR_DRAG_DDOT_REF] = o.drag_ddot_ref;
    v[VR_DRAG_ERROR] = o.drag_error;
    v[VR_DRAG_RATE_ESTIMATE] = o.drag_rate_estimate;
    v[VR_DRAG_ERROR_ESTIMATE] = o.drag_error_estimate;
    v[VR_DRAG_RATE_ERROR_ESTIMATE] = o.drag_rate_error_estimate;
    v[VR_DRAG_RATE_USED] = o.drag_rate_used;
    v[VR_RANGE_SCALE] = o.range_scale;
    v[VR_SPECIFIC_ENERGY] = o.specific_energy;
    v[VR_TARGET_OFFSET] = o.target_offset;
    v[VR_LATERAL_CORRIDOR] = o.lateral_corridor;
    inst->integer[VR_BANK_REVERSALS] = o.bank_reversals;
}

/* DragGuidance.do_step: the inputs checked (computer.input_problem), the sample's outputs
   checked (GuidanceComputer.explain, through the glue), then GuidanceComputer.step */
int model_do_step(Instance *inst, double t, double h) {
    ModelState *m = &inst->state;
    const double *v = inst->real;
    char bad[600] = "", a[40], b[40];
    size_t i, n_in = sizeof INPUTS / sizeof INPUTS[0], zeros = 0;
    for (i = 0; i < n_in; i++) zeros += v[INPUTS[i]] == 0.0;
    if (!m->stepped && zeros == n_in) {
        /* every input 0.0 at the first step: a master that has not set them yet (fmpy's
           simulate_ssp starts every connector at 0); this sample takes their start values */
        for (i = 0; i < n_in; i++) inst->real[INPUTS[i]] = REAL_STARTS[INPUTS[i]];
        inst->dirty = 1;
        log_message(inst, ST_WARNING, "[%s] every input is 0.0 at the first step (t = %s s): "
                    "not set by the importer; this step uses their start values (the entry "
                    "interface)", inst->name, py_repr(t, b, sizeof b));
    }
    for (i = 0; i < n_in; i++) {
        if (!isfinite(v[INPUTS[i]])) {
            size_t len = strlen(bad);
            snprintf(bad + len, sizeof bad - len, "%s%s = %s", len ? ", " : "",
                     VAR_NAMES[INPUTS[i]], py_repr(v[INPUTS[i]], a, sizeof a));
        }
    }
    if (bad[0]) {
        log_message(inst, ST_ERROR, "[%s] non-finite input at t = %s s: %s", inst->name,
                    py_repr(t, b, sizeof b), bad);
        return ST_DISCARD;
    }
    if (v[VR_VELOCITY] <= 0.0 || v[VR_RADIUS] <= 0.0) {
        int vr = v[VR_VELOCITY] <= 0.0 ? VR_VELOCITY : VR_RADIUS;
        log_message(inst, ST_ERROR, "[%s] input %s = %s at t = %s s: must be > 0", inst->name,
                    VAR_NAMES[vr], py_repr(v[vr], a, sizeof a), py_repr(t, b, sizeof b));
        return ST_DISCARD;
    }
    if (inst->dirty) { model_update(inst); inst->dirty = 0; }
    for (i = 0; i < N_VARS; i++) {
        if (VAR_KIND[i] == K_REAL && !isfinite(v[i]) && !glue_number_ok(inst, (unsigned)i)) {
            unsigned vr = (unsigned)i;
            glue_check_outputs(inst, "fmi2DoStep", &vr, 1); /* logs the input at fault */
            return ST_DISCARD;
        }
    }
    guidance_step(m, inst->fixed, h);
    if (observer_diverged(m)) {
        snprintf(inst->error, sizeof inst->error, "observer diverged at t = %s s (step %s s, "
                 "%s)", py_repr(t, b, sizeof b), py_repr(h, a, sizeof a),
                 WORDS_OBSERVER_DISCRETIZATION[m->method]);
        log_message(inst, ST_ERROR, "[%s] %s", inst->name, inst->error);
        return ST_DISCARD; /* as the Python guidance: the step is refused */
    }
    m->stepped = 1;
    return ST_OK;
}

static int outputs_finite(const Instance *inst) {
    int i;
    for (i = 0; i < N_VARS; i++)
        if (VAR_KIND[i] == K_REAL && !isfinite(inst->real[i])
            && !glue_number_ok(inst, (unsigned)i)) return 0;
    return 1;
}

/* GuidanceComputer.explain (called by the glue). Non-finite outputs (out names them): a
   non-finite input is named as fmi2DoStep names it;
   finite inputs out of the law's range are found by putting each back to its start value
   (the nominal entry state) alone: those that alone make the outputs finite are at fault
   (all of them if none does). The outputs are then computed again as they were. */
void model_explain_outputs(Instance *inst, const char *fn, const char *out) {
    double *v = inst->real, keep;
    char names[600] = "", all[600] = "", a[40], b[40];
    size_t i, len, n_in = sizeof INPUTS / sizeof INPUTS[0];
    int n_fault = 0, non_finite = 0;
    (void)fn;
    for (i = 0; i < n_in; i++) {
        len = strlen(all);
        snprintf(all + len, sizeof all - len, "%s%s = %s", len ? ", " : "",
                 VAR_NAMES[INPUTS[i]], py_repr(v[INPUTS[i]], a, sizeof a));
        if (!isfinite(v[INPUTS[i]])) {
            non_finite = 1;
            len = strlen(names);
            snprintf(names + len, sizeof names - len, "%s%s = %s", len ? ", " : "",
                     VAR_NAMES[INPUTS[i]], py_repr(v[INPUTS[i]], a, sizeof a));
        }
    }
    if (non_finite) {
        log_message(inst, ST_ERROR, "[%s] non-finite input at t = %s s: %s", inst->name,
                    py_repr(inst->time, b, sizeof b), names);
        return;
    }
    for (i = 0; i < n_in; i++) {
        keep = v[INPUTS[i]];
        v[INPUTS[i]] = REAL_STARTS[INPUTS[i]];
        model_update(inst);
        v[INPUTS[i]] = keep;
        if (outputs_finite(inst)) {
            len = strlen(names);
            snprintf(names + len, sizeof names - len, "%s%s = %s", len ? ", " : "",
                     VAR_NAMES[INPUTS[i]], py_repr(keep, a, sizeof a));
            n_fault++;
        }
    }
    model_update(inst);
    log_message(inst, ST_ERROR, "[%s] non-finite output at t = %s s: %s: %s %s %s out of the "
                "guidance's range", inst->name, py_repr(inst->time, b, sizeof b), out,
                n_fault == 1 ? "input" : "inputs", n_fault ? names : all,
                n_fault == 1 ? "is" : "are");
}
