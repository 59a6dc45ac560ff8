/*
 * DragGuidanceC: the ISS drag-tracking guidance law with the high-gain observer of the
 * drag rate (Yan & He, Eqs. 9-16), the same law as controller/ and fmu_src/drag_guidance.py
 * (the executable specification), operation for operation where the arithmetic allows.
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
#define N_COLUMNS 10
#define REFERENCE_FILE "reference_trajectory.csv"

static const char *const METHODS[] = {"exact", "euler", "rk4"};
static const int INPUTS[] = {VR_DRAG_ACCEL, VR_LIFT_ACCEL, VR_VELOCITY, VR_FLIGHT_PATH_ANGLE,
                             VR_RADIUS, VR_DRAG_RATE};

/* ---- the reference profile (controller/reference.py) ------------------------------- */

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
    free(rows);
    return 0;
fail:
    if (fh) fclose(fh);
    free(rows);
    return -1;
}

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

/* ---- the law (controller/guidance.py) ---------------------------------------------- */

/* f, g0 of D'' = f + g0 u; returns 0 where Python divides by zero (the outputs are NaN) */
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

/* Eq. 14: u_raw, u (saturated), sigma; returns 0 where Python divides by zero */
static int guidance_law(const ModelState *m, double f, double g0, double ddot_ref, double x1,
                        double x2, double out[3]) {
    double e0 = m->eps0, nu, u_raw, u;
    if (e0 * e0 == 0.0) return 0;
    nu = -f + ddot_ref - m->a / (e0 * e0) * x1 - m->b / e0 * x2;
    if (g0 != 0.0) u_raw = nu / g0;
    else u_raw = nu != 0.0 ? -copysign(INFINITY, nu) : 0.0;
    if (u_raw != u_raw) { out[0] = out[1] = out[2] = u_raw; return 1; }
    u = u_raw > 1.0 ? 1.0 : u_raw < -1.0 ? -1.0 : u_raw;
    out[0] = u_raw; out[1] = u; out[2] = acos(u);
    return 1;
}

/* ---- the observer (controller/observer.py) ----------------------------------------- */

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

/* ---- the model interface ----------------------------------------------------------- */

int model_instantiate(Instance *inst) {
    ModelStatic *ref = (ModelStatic *)calloc(1, sizeof(ModelStatic));
    if (!ref) { log_message(inst, ST_ERROR, "fmi2Instantiate: out of memory"); return -1; }
    inst->fixed = ref;
    if (load_reference(inst, ref) != 0) return -1;
    model_reset(inst);
    return 0;
}

void model_free(Instance *inst) {
    if (inst->fixed) free(inst->fixed->coef);
    free(inst->fixed);
    inst->fixed = NULL;
}

void model_reset(Instance *inst) { memset(&inst->state, 0, sizeof inst->state); }

void model_initial_outputs(Instance *inst) { (void)inst; }

static void problem(char *buf, size_t n, const char *name, double value, const char *what) {
    char num[40];
    size_t len = strlen(buf);
    snprintf(buf + len, n - len, "%s%s = %s: %s", len ? "; " : "", name,
             py_repr(value, num, sizeof num), what);
}

static int method_of(const char *s) {
    int i;
    for (i = 0; i < 3; i++) if (s && strcmp(s, METHODS[i]) == 0) return i;
    return -1;
}

int model_exit_initialization(Instance *inst) {
    static const int gains[] = {VR_EPS0, VR_A, VR_B, VR_L1, VR_L2, VR_EPS, VR_SCALE_HEIGHT, VR_MU};
    ModelState *m = &inst->state;
    const double *v = inst->real;
    const char *src = inst->string[VR_DRAG_RATE_SOURCE];
    const char *disc = inst->string[VR_OBSERVER_DISCRETIZATION];
    char problems[900] = "";
    size_t i;
    for (i = 0; i < sizeof gains / sizeof gains[0]; i++) {
        double x = v[gains[i]];
        if (!isfinite(x) || x <= 0.0)
            problem(problems, sizeof problems, VAR_NAMES[gains[i]], x,
                    "must be a finite number > 0");
    }
    if (!src || (strcmp(src, "observer") != 0 && strcmp(src, "measured") != 0)) {
        size_t len = strlen(problems);
        snprintf(problems + len, sizeof problems - len, "%sdrag_rate_source = '%.200s': must be "
                 "one of observer, measured", len ? "; " : "", src ? src : "");
    }
    if (method_of(disc) < 0) {
        size_t len = strlen(problems);
        snprintf(problems + len, sizeof problems - len, "%sobserver_discretization = '%.200s': "
                 "must be one of exact, euler, rk4", len ? "; " : "", disc ? disc : "");
    }
#ifdef VR_INDEXING /* guidance modes of a newer variable table, not in this C code yet */
    if (inst->string[VR_INDEXING] && strcmp(inst->string[VR_INDEXING], "time") != 0) {
        size_t len = strlen(problems);
        snprintf(problems + len, sizeof problems - len, "%sindexing = '%.100s': only 'time' is "
                 "implemented in " MODEL_IDENTIFIER, len ? "; " : "", inst->string[VR_INDEXING]);
    }
#endif
#ifdef VR_RANGE_UPDATE
    if (inst->boolean[VR_RANGE_UPDATE]) {
        size_t len = strlen(problems);
        snprintf(problems + len, sizeof problems - len, "%srange_update = True: not "
                 "implemented in " MODEL_IDENTIFIER, len ? "; " : "");
    }
#endif
    if (problems[0]) {
        snprintf(inst->error, sizeof inst->error, "invalid parameters: %s", problems);
        log_message(inst, ST_ERROR, "[%s] %s", inst->name, inst->error);
        return -1;
    }
    memset(m, 0, sizeof *m);
    m->eps0 = v[VR_EPS0]; m->a = v[VR_A]; m->b = v[VR_B];
    m->l1 = v[VR_L1]; m->l2 = v[VR_L2]; m->eps = v[VR_EPS];
    m->hs = v[VR_SCALE_HEIGHT]; m->mu = v[VR_MU];
    m->measured = strcmp(src, "measured") == 0;
    m->method = method_of(disc);
    m->m[0][0] = -m->l1 / m->eps;
    m->m[0][1] = 1.0;
    m->m[1][0] = -m->l2 / pow(m->eps, 2.0);
    m->m[1][1] = -m->b / m->eps0;
    m->n[0] = m->l1 / m->eps;
    m->n[1] = m->l2 / pow(m->eps, 2.0) - m->a / pow(m->eps0, 2.0);
    m->ready = 1;
    return 0;
}

void model_update(Instance *inst) {
    ModelState *m = &inst->state;
    double *v = inst->real, ref[3], x1, rate, f, g0, cmd[3];
    if (!m->ready) return;
    reference_drag(inst->fixed, inst->time, ref);
    x1 = v[VR_DRAG_ACCEL] - ref[0];
    rate = m->measured ? v[VR_DRAG_RATE] : ref[1] + m->x2_hat;
    if (!drag_dynamics(v[VR_DRAG_ACCEL], v[VR_LIFT_ACCEL], v[VR_VELOCITY],
                       v[VR_FLIGHT_PATH_ANGLE], v[VR_RADIUS], m->hs, m->mu, &f, &g0)
        || !guidance_law(m, f, g0, ref[2], x1, rate - ref[1], cmd))
        cmd[0] = cmd[1] = cmd[2] = NAN;
    v[VR_BANK_ANGLE] = cmd[2];
    v[VR_BANK_COS] = cmd[1];
    v[VR_BANK_COS_UNSATURATED] = cmd[0];
    v[VR_DRAG_REF] = ref[0];
    v[VR_DRAG_RATE_REF] = ref[1];
    v[VR_DRAG_DDOT_REF] = ref[2];
    v[VR_DRAG_ERROR] = x1;
    v[VR_DRAG_RATE_ESTIMATE] = ref[1] + m->x2_hat;
    v[VR_DRAG_ERROR_ESTIMATE] = m->x1_hat;
    v[VR_DRAG_RATE_ERROR_ESTIMATE] = m->x2_hat;
    v[VR_DRAG_RATE_USED] = rate;
#ifdef VR_RANGE_SCALE /* outputs of a newer variable table: what they are without its modes */
    v[VR_RANGE_SCALE] = 1.0;
#endif
#ifdef VR_SPECIFIC_ENERGY
    v[VR_SPECIFIC_ENERGY] = v[VR_RADIUS] != 0.0
        ? 0.5 * v[VR_VELOCITY] * v[VR_VELOCITY] - m->mu / v[VR_RADIUS] : NAN;
#endif
}

int model_do_step(Instance *inst, double t, double h) {
    ModelState *m = &inst->state;
    const double *v = inst->real;
    char bad[600] = "", a[40], b[40];
    double z1, z2, x1;
    size_t i;
    for (i = 0; i < sizeof INPUTS / sizeof INPUTS[0]; i++) {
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
    if (!m->have_period || h != m->period) discretize(m, h);
    x1 = inst->real[VR_DRAG_ERROR];
    z1 = m->x1_hat;
    z2 = m->x2_hat;
    m->x1_hat = m->coef[0] * z1 + m->coef[1] * z2 + m->coef[4] * x1;
    m->x2_hat = m->coef[2] * z1 + m->coef[3] * z2 + m->coef[5] * x1;
    if (!(fabs(m->x1_hat) <= DIVERGENCE_LIMIT && fabs(m->x2_hat) <= DIVERGENCE_LIMIT)) {
        snprintf(inst->error, sizeof inst->error, "observer diverged at t = %s s (step %s s, "
                 "%s)", py_repr(t, b, sizeof b), py_repr(h, a, sizeof a), METHODS[m->method]);
        log_message(inst, ST_ERROR, "[%s] %s", inst->name, inst->error);
        return ST_ERROR;
    }
    return ST_OK;
}
