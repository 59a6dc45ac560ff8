/* A Model Exchange FMU integrated in C between two communication points (me_integrator.h).
 *
 * The same calls, in the same order, as ModelExchange.do_step and its _integrate, _locate
 * and _event_iteration (cosim/components/model_exchange.py), with scipy's RK45 written
 * again: the Dormand-Prince 5(4) tableau of scipy.integrate.RK45 (C, A, B, E, and P for
 * the quartic dense output), its RMS error norm with scale atol + max(|y|, |y_new|) rtol,
 * its step-size control (safety 0.9, factors 0.2 to 10, exponent -1/5, no growth after a
 * rejection), its initial step (select_initial_step) and its minimum step (10 ulp of t).
 * So the same steps as the Python path; the sums are written out in scipy's order, but
 * numpy's dot may group them otherwise (BLAS), so equal to rounding, not always in bits.
 *
 * One communication step, as the Python path: the inputs are held (set before the call);
 * the event indicators read at t (an input jump may cross one); the solver restarted at t
 * from the step it last proposed; after every accepted step the indicators read (a sign
 * change of (z > 0) is bisected on the dense output to event_tol, keeping the right end,
 * and the FMU put into event mode there) and CompletedIntegratorStep called when the FMU
 * needs it (at the located instant for a step cut back; once at the end for an FMU without
 * states); the master's stops on the FMU's outputs (the stop signal, the stop condition:
 * ModelExchange.watch) tested after every accepted step and every event, one that holds
 * inside a step located like a state event, the flight ended there; the integration stops
 * at the FMU's next time event; in event mode
 * NewDiscreteStates / UpdateDiscreteStates is iterated until the FMU needs no more, the
 * states, nominals and indicators read again; terminateSimulation ends the flight at that
 * instant. One call fewer where the Python path sets the FMU's time and states to what it
 * holds already (the same bits: after a step's last stage, before its indicators; at the end
 * of the interval): nothing the FMU computes changes. Compiled with -ffp-contract=off (no
 * fused multiply-add), as the loop. */

#include "me_integrator.h"

#include <math.h>
#include <stdbool.h>
#include <stddef.h>
#include <string.h>

typedef int (*f_set_time)(void *, double);
typedef int (*f_vec)(void *, double *, size_t); /* Set/GetContinuousStates, derivatives, ... */
typedef int (*f_inst)(void *);                  /* EnterEventMode, EnterContinuousTimeMode */
typedef struct {
    int newDiscreteStatesNeeded, terminateSimulation, nominalsOfContinuousStatesChanged,
        valuesOfContinuousStatesChanged, nextEventTimeDefined;
    double nextEventTime;
} fmi2_event_info;
typedef int (*f2_new_discrete)(void *, fmi2_event_info *);
typedef int (*f3_update_discrete)(void *, bool *, bool *, bool *, bool *, bool *, double *);
typedef int (*f2_completed)(void *, int, int *, int *);
typedef int (*f3_completed)(void *, bool, bool *, bool *);
typedef int (*f2_get_real)(void *, const uint32_t *, size_t, double *);
typedef int (*f2_get_int)(void *, const uint32_t *, size_t, int *);
typedef int (*f3_get_f64)(void *, const uint32_t *, size_t, double *, size_t);
typedef int (*f3_get_f32)(void *, const uint32_t *, size_t, float *, size_t);
typedef int (*f3_get_i32)(void *, const uint32_t *, size_t, int32_t *, size_t);
typedef int (*f3_get_bool)(void *, const uint32_t *, size_t, bool *, size_t);

/* what stopped an integration (integrate's return) */
enum { WHY_NONE = 0, WHY_STATE = 1, WHY_TERMINATE = 2, WHY_STEP = 3, WHY_WATCH = 4 };

/* scipy.integrate.RK45 */
#define NS 6
static const double RK_C[NS] = {0, 1.0 / 5, 3.0 / 10, 4.0 / 5, 8.0 / 9, 1};
static const double RK_A[NS][NS - 1] = {
    {0, 0, 0, 0, 0},
    {1.0 / 5, 0, 0, 0, 0},
    {3.0 / 40, 9.0 / 40, 0, 0, 0},
    {44.0 / 45, -56.0 / 15, 32.0 / 9, 0, 0},
    {19372.0 / 6561, -25360.0 / 2187, 64448.0 / 6561, -212.0 / 729, 0},
    {9017.0 / 3168, -355.0 / 33, 46732.0 / 5247, 49.0 / 176, -5103.0 / 18656}};
static const double RK_B[NS] = {35.0 / 384, 0, 500.0 / 1113, 125.0 / 192, -2187.0 / 6784,
                                11.0 / 84};
static const double RK_E[NS + 1] = {-71.0 / 57600, 0, 71.0 / 16695, -71.0 / 1920,
                                    17253.0 / 339200, -22.0 / 525, 1.0 / 40};
static const double RK_P[NS + 1][4] = {
    {1, -8048581381.0 / 2820520608, 8663915743.0 / 2820520608, -12715105075.0 / 11282082432},
    {0, 0, 0, 0},
    {0, 131558114200.0 / 32700410799, -68118460800.0 / 10900136933,
     87487479700.0 / 32700410799},
    {0, -1754552775.0 / 470086768, 14199869525.0 / 1410260304, -10690763975.0 / 1880347072},
    {0, 127303824393.0 / 49829197408, -318862633887.0 / 49829197408,
     701980252875.0 / 199316789632},
    {0, -282668133.0 / 205662961, 2019193451.0 / 616988883, -1453857185.0 / 822651844},
    {0, 40617522.0 / 29380423, -110615467.0 / 29380423, 69997945.0 / 29380423}};
#define SAFETY 0.9
#define MIN_FACTOR 0.2
#define MAX_FACTOR 10.0
#define EXPONENT (-1.0 / 5) /* -1 / (error estimator order + 1) */

/* the work array, nx-vectors unless said */
typedef struct {
    double *K;                 /* (NS + 1) x nx, stages in rows */
    double *y, *f, *y_new, *y_old, *scale, *tmp, *xb, *xm, *dx, *Q; /* Q: nx x 4 */
    double *z0, *z1, *zm;      /* nz */
    double *held_x, held_t;    /* the time and states the FMU holds, when held */
    int held;
} work;

int64_t eme_work_size(int32_t nx, int32_t nz) {
    int64_t n = nx > 0 ? nx : 1, m = nz > 0 ? nz : 1;
    return (NS + 1) * n + 11 * n + 4 * n + 3 * m;
}

static work carve(const eme_plant *p) {
    int64_t n = p->nx > 0 ? p->nx : 1, m = p->nz > 0 ? p->nz : 1;
    double *w = p->work;
    work s;
    s.K = w, w += (NS + 1) * n;
    s.y = w, w += n;
    s.f = w, w += n;
    s.y_new = w, w += n;
    s.y_old = w, w += n;
    s.scale = w, w += n;
    s.tmp = w, w += n;
    s.xb = w, w += n;
    s.xm = w, w += n;
    s.dx = w, w += n;
    s.Q = w, w += 4 * n;
    s.z0 = w, w += m;
    s.z1 = w, w += m;
    s.zm = w, w += m;
    s.held_x = w;
    s.held_t = 0.0;
    s.held = 0;
    return s;
}

static int failed(eme_plant *p, int where, int status, double t) {
    p->err_where = where;
    p->err_status = status;
    p->err_t = t;
    return -1;
}

#define CHECK(call, where, t)                                  \
    do {                                                       \
        int st_ = (call);                                      \
        if (st_ > 1) return failed(p, (where), st_, (t));      \
    } while (0)

/* scipy.integrate._ivp.common.norm: the RMS norm */
static double rms(const double *v, int n) {
    double s = 0.0;
    for (int i = 0; i < n; i++) s += v[i] * v[i];
    return sqrt(s) / sqrt((double)n);
}

/* does the FMU hold time t and states x already (the same bits)? Setting them again would
   change nothing: the Python path's calls that the C path leaves out are these only */
static bool holds(const work *w, int nx, double t, const double *x) {
    return w->held && w->held_t == t && memcmp(w->held_x, x, sizeof(double) * (size_t)nx) == 0;
}

static void hold(work *w, int nx, double t, const double *x) {
    w->held = 1;
    w->held_t = t;
    memcpy(w->held_x, x, sizeof(double) * (size_t)nx);
}

/* the FMU's derivatives at (t, x) into dx (the three calls made whatever they return) */
static int rhs(eme_plant *p, work *w, double t, double *x, double *dx) {
    int a = 0, b = 0;
    if (!holds(w, p->nx, t, x)) {
        w->held = 0;
        a = ((f_set_time)p->set_time)(p->instance, t);
        b = ((f_vec)p->set_x)(p->instance, x, (size_t)p->nx);
        if (a <= 1 && b <= 1) hold(w, p->nx, t, x);
    }
    int c = ((f_vec)p->get_dx)(p->instance, dx, (size_t)p->nx);
    int st = a > b ? a : b;
    st = st > c ? st : c;
    if (st > 1) return failed(p, EME_ERR_RHS, st, t);
    p->rhs++;
    return 0;
}

static int set_state(eme_plant *p, work *w, double t, double *x) {
    if (holds(w, p->nx, t, x)) return 0;
    w->held = 0;
    CHECK(((f_set_time)p->set_time)(p->instance, t), EME_ERR_SET_TIME, t);
    if (p->nx) CHECK(((f_vec)p->set_x)(p->instance, x, (size_t)p->nx), EME_ERR_SET_STATES, t);
    hold(w, p->nx, t, x);
    return 0;
}

static int indicators(eme_plant *p, double *z, double t) {
    if (p->nz) CHECK(((f_vec)p->get_z)(p->instance, z, (size_t)p->nz), EME_ERR_INDICATORS, t);
    return 0;
}

static bool crossed(const double *z0, const double *z1, int n) {
    for (int i = 0; i < n; i++)
        if ((z0[i] > 0.0) != (z1[i] > 0.0)) return true;
    return false;
}

/* ModelExchange._watched: does a watched stop hold at the FMU's current (t, x)? 1, 0, or
   -1 when reading the output failed */
static int watched(eme_plant *p, double t) {
    for (int i = 0; i < p->n_watch; i++) {
        const uint32_t *vr = &p->watch_vr[i];
        double v = 0.0;
        int st;
        if (p->fmi == 3) {
            if (p->watch_type[i] == EME_FLOAT64) {
                st = ((f3_get_f64)p->get_real)(p->instance, vr, 1, &v, 1);
            } else if (p->watch_type[i] == EME_FLOAT32) {
                float f = 0.0f;
                st = ((f3_get_f32)p->get_float32)(p->instance, vr, 1, &f, 1);
                v = (double)f;
            } else if (p->watch_type[i] == EME_INT32) {
                int32_t k = 0;
                st = ((f3_get_i32)p->get_int)(p->instance, vr, 1, &k, 1);
                v = (double)k;
            } else {
                bool b = false;
                st = ((f3_get_bool)p->get_bool)(p->instance, vr, 1, &b, 1);
                v = b ? 1.0 : 0.0;
            }
        } else if (p->watch_type[i] == EME_FLOAT64) {
            st = ((f2_get_real)p->get_real)(p->instance, vr, 1, &v);
        } else {
            int k = 0;
            st = ((f2_get_int)(p->watch_type[i] == EME_INT32 ? p->get_int : p->get_bool))(
                p->instance, vr, 1, &k);
            v = (double)k;
        }
        if (st > 1) return failed(p, EME_ERR_WATCH, st, t);
        double x = p->watch_x[i];
        int hold;
        switch (p->watch_op[i]) {
        case -1: hold = v != 0.0; break;
        case 0: hold = v <= x; break;
        case 1: hold = v < x; break;
        case 2: hold = v >= x; break;
        default: hold = v > x; break;
        }
        if (hold) return 1;
    }
    return 0;
}

/* in event mode at t: the discrete states iterated, then continuous-time mode (states,
   nominals when changed, indicators read again), or stopped when the FMU asks */
static int event_iteration(eme_plant *p, double t) {
    bool nominals = false, next_defined = false;
    double next_time = 0.0;
    int settled = 0;
    for (int it = 0; it < 1000; it++) {
        bool more, terminate;
        int st;
        if (p->fmi == 3) {
            bool values;
            st = ((f3_update_discrete)p->update)(p->instance, &more, &terminate, &nominals,
                                                 &values, &next_defined, &next_time);
        } else {
            fmi2_event_info e = {0, 0, 0, 0, 0, 0.0};
            st = ((f2_new_discrete)p->update)(p->instance, &e);
            more = e.newDiscreteStatesNeeded != 0;
            terminate = e.terminateSimulation != 0;
            nominals = e.nominalsOfContinuousStatesChanged != 0;
            next_defined = e.nextEventTimeDefined != 0;
            next_time = e.nextEventTime;
        }
        if (st > 1) return failed(p, EME_ERR_UPDATE, st, t);
        if (terminate) {
            p->stopped = 1;
            p->stopped_by = EME_BY_TERMINATE;
            p->time = t;
            return 0;
        }
        if (!more) {
            settled = 1;
            break;
        }
    }
    if (!settled) return failed(p, EME_ERR_SETTLE, 3, t);
    p->has_next_event = next_defined;
    p->next_event = next_defined ? next_time : 0.0;
    CHECK(((f_inst)p->enter_continuous)(p->instance), EME_ERR_CONTINUOUS, t);
    if (p->nx) CHECK(((f_vec)p->get_x)(p->instance, p->x, (size_t)p->nx), EME_ERR_GET_STATES, t);
    if (nominals && p->nx) {
        CHECK(((f_vec)p->get_nominal)(p->instance, p->atol, (size_t)p->nx), EME_ERR_NOMINALS, t);
        for (int i = 0; i < p->nx; i++) {
            double a = fabs(p->atol[i]);
            p->atol[i] = p->rtol * ((a > 0.0 && isfinite(a)) ? a : 1.0);
        }
    }
    return indicators(p, p->z, t);
}

/* the FMU put into event mode at (t, x) and its event iteration */
static int event(eme_plant *p, work *w, double t, double *x) {
    if (set_state(p, w, t, x)) return -1;
    w->held = 0; /* the event iteration may change the states */
    CHECK(((f_inst)p->enter_event)(p->instance), EME_ERR_ENTER_EVENT, t);
    return event_iteration(p, t);
}

/* CompletedIntegratorStep at the state the FMU holds: 0, 1 enter event mode, 2 terminate */
static int completed(eme_plant *p, double t) {
    int st;
    p->completed_steps++;
    bool enter, terminate;
    if (p->fmi == 3) {
        st = ((f3_completed)p->completed)(p->instance, true, &enter, &terminate);
    } else {
        int e2 = 0, t2 = 0;
        st = ((f2_completed)p->completed)(p->instance, 1, &e2, &t2);
        enter = e2 != 0;
        terminate = t2 != 0;
    }
    if (st > 1) return failed(p, EME_ERR_COMPLETED, st, t);
    return terminate ? 2 : enter ? 1 : 0;
}

/* the quartic dense output of the last step at t into out */
static void dense(const work *w, int nx, double t_old, double h, double t, double *out) {
    double s = (t - t_old) / h;
    double q[4];
    q[0] = s;
    q[1] = q[0] * s;
    q[2] = q[1] * s;
    q[3] = q[2] * s;
    for (int i = 0; i < nx; i++) {
        const double *Qi = w->Q + 4 * i;
        double v = Qi[0] * q[0] + Qi[1] * q[1] + Qi[2] * q[2] + Qi[3] * q[3];
        out[i] = h * v + w->y_old[i];
    }
}

/* scipy's select_initial_step for an order-4 error estimator */
static int initial_step(eme_plant *p, work *w, double t0, double t1, double *h_out) {
    int n = p->nx;
    double interval = fabs(t1 - t0);
    for (int i = 0; i < n; i++) w->scale[i] = p->atol[i] + fabs(w->y[i]) * p->rtol;
    for (int i = 0; i < n; i++) w->tmp[i] = w->y[i] / w->scale[i];
    double d0 = rms(w->tmp, n);
    for (int i = 0; i < n; i++) w->tmp[i] = w->f[i] / w->scale[i];
    double d1 = rms(w->tmp, n);
    double h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
    if (interval < h0) h0 = interval;
    for (int i = 0; i < n; i++) w->y_new[i] = w->y[i] + h0 * w->f[i];
    if (rhs(p, w, t0 + h0, w->y_new, w->dx)) return -1;
    for (int i = 0; i < n; i++) w->tmp[i] = (w->dx[i] - w->f[i]) / w->scale[i];
    double d2 = rms(w->tmp, n) / h0;
    double h1;
    if (d1 <= 1e-15 && d2 <= 1e-15) {
        h1 = h0 * 1e-3;
        if (h1 < 1e-6) h1 = 1e-6;
    } else {
        h1 = pow(0.01 / (d1 > d2 ? d1 : d2), 1.0 / 5);
    }
    double h = 100 * h0;
    if (h1 < h) h = h1;
    if (interval < h) h = interval;
    if (p->max_step < h) h = p->max_step;
    *h_out = h;
    return 0;
}

/* one accepted RK45 step from (t, w->y, w->f) towards t_bound: w->y_new, w->f (f_new), t_new;
   the stages stay in K for the dense output */
static int rk45_step(eme_plant *p, work *w, double t, double t_bound, double *h_abs_io,
                     double *t_new_out) {
    int n = p->nx;
    double min_step = 10 * fabs(nextafter(t, INFINITY) - t);
    double h_abs = *h_abs_io;
    if (h_abs > p->max_step) h_abs = p->max_step;
    else if (h_abs < min_step) h_abs = min_step;
    bool accepted = false, rejected = false;
    double t_new = t;
    while (!accepted) {
        if (h_abs < min_step) return failed(p, EME_ERR_STEP, 3, t);
        double h = h_abs;
        t_new = t + h;
        if (t_new - t_bound > 0) t_new = t_bound;
        h = t_new - t;
        h_abs = fabs(h);
        double *K = w->K;
        memcpy(K, w->f, sizeof(double) * (size_t)n);
        for (int s = 1; s < NS; s++) {
            for (int i = 0; i < n; i++) {
                double dy = 0.0;
                for (int j = 0; j < s; j++) dy += K[j * n + i] * RK_A[s][j];
                w->tmp[i] = w->y[i] + dy * h;
            }
            if (rhs(p, w, t + RK_C[s] * h, w->tmp, K + s * n)) return -1;
        }
        for (int i = 0; i < n; i++) {
            double v = 0.0;
            for (int j = 0; j < NS; j++) v += K[j * n + i] * RK_B[j];
            w->y_new[i] = w->y[i] + h * v;
        }
        if (rhs(p, w, t + h, w->y_new, K + NS * n)) return -1;
        for (int i = 0; i < n; i++) {
            double a = fabs(w->y[i]), b = fabs(w->y_new[i]);
            w->scale[i] = p->atol[i] + (a > b ? a : b) * p->rtol;
            double e = 0.0;
            for (int j = 0; j <= NS; j++) e += K[j * n + i] * RK_E[j];
            w->tmp[i] = e * h / w->scale[i];
        }
        double error_norm = rms(w->tmp, n);
        if (error_norm < 1) {
            double factor = error_norm == 0 ? MAX_FACTOR : SAFETY * pow(error_norm, EXPONENT);
            if (factor > MAX_FACTOR) factor = MAX_FACTOR;
            if (rejected && factor > 1) factor = 1;
            h_abs *= factor;
            accepted = true;
        } else {
            double factor = SAFETY * pow(error_norm, EXPONENT);
            h_abs *= factor > MIN_FACTOR ? factor : MIN_FACTOR;
            rejected = true;
        }
    }
    memcpy(w->y_old, w->y, sizeof(double) * (size_t)n);
    memcpy(w->f, w->K + NS * n, sizeof(double) * (size_t)n);
    *h_abs_io = h_abs;
    *t_new_out = t_new;
    return 0;
}

/* the stop point's state: p->x = x, *tc = t, and the reason */
static int reached_at(eme_plant *p, double t, const double *x, double *tc, int why) {
    memcpy(p->x, x, sizeof(double) * (size_t)p->nx);
    *tc = t;
    return why;
}

/* ModelExchange._integrate: from (t0, p->x) towards t1, one accepted step at a time. After
   each: the event indicators and the watched stops at its end; where one has turned, the
   step is cut back to the instant located on its dense output; at that accepted point
   CompletedIntegratorStep (when the FMU needs it). *tc the time reached, p->x the state
   there; returns WHY_NONE (t1 reached), WHY_STATE, WHY_STEP (CompletedIntegratorStep asked
   for event mode), WHY_WATCH (a watched stop holds), WHY_TERMINATE (terminateSimulation
   from CompletedIntegratorStep), or -1 (failed) */
static int integrate(eme_plant *p, work *w, double t0, double t1, double *tc) {
    int n = p->nx, m = p->nz;
    if (t1 <= t0 || n == 0) {
        *tc = t1;
        return WHY_NONE;
    }
    memcpy(w->y, p->x, sizeof(double) * (size_t)n);
    if (rhs(p, w, t0, w->y, w->f)) return -1;
    double h_abs;
    if (p->h_try > 0) {
        h_abs = p->h_try < t1 - t0 ? p->h_try : t1 - t0;
    } else if (initial_step(p, w, t0, t1, &h_abs)) {
        return -1;
    }
    if (m) memcpy(w->z0, p->z, sizeof(double) * (size_t)m);
    double t = t0;
    for (;;) {
        double t_new;
        if (rk45_step(p, w, t, t1, &h_abs, &t_new)) return -1;
        p->steps++;
        p->h_try = h_abs;
        double t_old = t, hs = t_new - t_old, ts = t_new;
        double *xs = w->y_new; /* the accepted point: the step's end, or the located instant */
        int why = WHY_NONE;
        if (set_state(p, w, ts, xs)) return -1;
        if (m || p->n_watch) {
            if (indicators(p, w->z1, ts)) return -1;
            int hold = 0;
            if (!crossed(w->z0, w->z1, m) && p->n_watch && (hold = watched(p, ts)) < 0) return -1;
            if (hold || crossed(w->z0, w->z1, m)) {
                /* _locate: bisect [t_old, t_new] on the dense output for the first instant
                   where an indicator has turned or a watched stop holds, the right end kept */
                for (int i = 0; i < n; i++)
                    for (int c = 0; c < 4; c++) {
                        double v = 0.0;
                        for (int j = 0; j <= NS; j++) v += w->K[j * n + i] * RK_P[j][c];
                        w->Q[4 * i + c] = v;
                    }
                double ta = t_old, tb = t_new;
                dense(w, n, t_old, hs, tb, w->xb);
                for (int it = 0; it < 200 && tb - ta > p->event_tol; it++) {
                    double tm = 0.5 * (ta + tb);
                    dense(w, n, t_old, hs, tm, w->xm);
                    if (set_state(p, w, tm, w->xm)) return -1;
                    if (m && indicators(p, w->zm, tm)) return -1;
                    int in = crossed(w->z0, w->zm, m);
                    if (!in && p->n_watch && (in = watched(p, tm)) < 0) return -1;
                    if (in) {
                        tb = tm;
                        memcpy(w->xb, w->xm, sizeof(double) * (size_t)n);
                    } else {
                        ta = tm;
                    }
                }
                ts = tb;
                xs = w->xb;
                if (set_state(p, w, ts, xs)) return -1;
                if (m && indicators(p, w->zm, ts)) return -1;
                why = crossed(w->z0, w->zm, m) ? WHY_STATE : WHY_WATCH;
            }
            if (m) memcpy(w->z0, w->z1, sizeof(double) * (size_t)m);
        }
        if (p->completed_needed) {
            int c = completed(p, ts);
            if (c < 0) return -1;
            if (c == 2) {
                p->stopped = 1;
                p->stopped_by = EME_BY_TERMINATE;
                p->time = ts;
                return reached_at(p, ts, xs, tc, WHY_TERMINATE);
            }
            if (c == 1 && why != WHY_STATE) why = WHY_STEP;
        }
        if (why) return reached_at(p, ts, xs, tc, why);
        memcpy(w->y, w->y_new, sizeof(double) * (size_t)n);
        t = t_new;
        if (t - t1 >= 0) break;
    }
    return reached_at(p, t, w->y, tc, WHY_NONE);
}

/* the flight stopped at t (a watched stop) */
static int stop_watch(eme_plant *p, double t, double *reached) {
    p->stopped = 1;
    p->stopped_by = EME_BY_WATCH;
    p->time = t;
    *reached = t;
    return 1;
}

int eme_do_step(eme_plant *p, double t, double h, double *reached) {
    p->err_where = EME_OK;
    if (p->stopped) {
        *reached = p->time;
        return 1;
    }
    work w = carve(p);
    int m = p->nz, hold;
    double t_end = t + h;
    double slack = 1e-12 * (fabs(t_end) > 1.0 ? fabs(t_end) : 1.0);
    if (set_state(p, &w, t, p->x)) return -1;
    if (indicators(p, w.z1, t)) return -1; /* an input jump at t may cross an indicator */
    if (crossed(p->z, w.z1, m)) {
        p->state_events++;
        if (event(p, &w, t, p->x)) return -1;
        if (p->stopped) {
            *reached = t;
            return 1;
        }
        if (p->n_watch && (hold = watched(p, t)) != 0) return hold < 0 ? -1 : stop_watch(p, t, reached);
    } else if (m) {
        memcpy(p->z, w.z1, sizeof(double) * (size_t)m);
    }
    double tc = t;
    int events = 0;
    while (tc < t_end) {
        if (++events > 10000) return failed(p, EME_ERR_EVENTS, 3, tc);
        bool time_event = p->has_next_event && p->next_event <= t_end + slack;
        double t_stop = time_event ? (p->next_event > tc ? p->next_event : tc) : t_end;
        int why = integrate(p, &w, tc, t_stop, &tc);
        if (why < 0) return -1;
        if (p->stopped) { /* terminateSimulation from CompletedIntegratorStep */
            *reached = p->time;
            return 1;
        }
        if (why == WHY_WATCH) return stop_watch(p, tc, reached);
        if (why || (time_event && tc >= t_stop)) {
            if (why == WHY_STATE) p->state_events++;
            else if (why == WHY_STEP) p->step_events++;
            else p->time_events++;
            if (event(p, &w, tc, p->x)) return -1;
            if (p->stopped) {
                *reached = tc;
                return 1;
            }
            if (p->n_watch && (hold = watched(p, tc)) != 0)
                return hold < 0 ? -1 : stop_watch(p, tc, reached);
            if (time_event && !why && t_stop >= t_end - slack) break;
        }
    }
    if (p->nx == 0 && p->completed_needed) { /* no integrator steps: one at the end */
        if (set_state(p, &w, t_end, p->x)) return -1;
        int c = completed(p, t_end);
        if (c < 0) return -1;
        if (c == 2) {
            p->stopped = 1;
            p->stopped_by = EME_BY_TERMINATE;
            p->time = t_end;
            *reached = t_end;
            return 1;
        }
        if (c == 1) {
            p->step_events++;
            if (event(p, &w, t_end, p->x)) return -1;
            if (p->stopped) {
                *reached = t_end;
                return 1;
            }
        }
    }
    if (set_state(p, &w, t_end, p->x)) return -1;
    p->time = t_end;
    return indicators(p, p->z, t_end);
}
