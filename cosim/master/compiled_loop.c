/* The master's exchange loop in C: the step loop of cosim/master/algorithm.py (Master.run), call for
 * call, for FMI 2.0 and 3.0 co-simulation FMUs that fmpy has loaded, instantiated and
 * initialized. Python passes the FMI function pointers fmpy resolved, the instances, the
 * value references and the wiring (cosim/master/compiled.py); this file knows no FMU.
 *
 * Same arithmetic as the Python loop, so the same bits: t = t0 + k h, inputs gain x + offset
 * (every input of a group transformed when any connection of the group is), integers and
 * Booleans read as doubles. Compiled with -ffp-contract=off (no fused multiply-add).
 *
 * What one run does, as Master.run: one Gauss-Seidel exchange at t0; then at every base
 * step k: the exchange (Gauss-Seidel or Jacobi; in the timed form when components have
 * rates, latency or jitter), the row [t_k, outputs...] recorded, the stop signal and stop
 * condition checked, every (sampling) component stepped. An FMI call that returns discard,
 * error or fatal ends the run with what failed (a step's failures all collected); a doStep
 * that asks to terminate (FMI 3.0 terminateSimulation; FMI 2.0 fmi2Discard with
 * fmi2GetBooleanStatus(fmi2Terminated) true) takes no more inputs or steps, and the run
 * ends at the next communication point, after its exchange and row, as in Python. */

#include <math.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "me_integrator.h"

typedef int (*f2_get_real)(void *, const uint32_t *, size_t, double *);
typedef int (*f2_get_int)(void *, const uint32_t *, size_t, int *);
typedef int (*f2_set_real)(void *, const uint32_t *, size_t, const double *);
typedef int (*f2_do_step)(void *, double, double, int);
typedef int (*f3_get_f64)(void *, const uint32_t *, size_t, double *, size_t);
typedef int (*f3_get_i32)(void *, const uint32_t *, size_t, int32_t *, size_t);
typedef int (*f3_get_bool)(void *, const uint32_t *, size_t, bool *, size_t);
typedef int (*f3_set_f64)(void *, const uint32_t *, size_t, const double *, size_t);
typedef int (*f3_do_step)(void *, double, double, bool, bool *, bool *, bool *, double *);
/* the master's word on an FMU's own stop (cosim/master/compiled.py), called with the component's
   index: FMI 2.0, on a doStep's discard: 1 when it is the FMU's request to terminate
   (*reached set to the time its state reached), 0 when it is a failure; FMI 3.0, when
   terminateSimulation is set (*reached holds the time it reached): 1 */
typedef int (*stop_cb)(int32_t, double, double, double *);

enum { KIND_CONSTANT = 0, KIND_FMI2 = 2, KIND_FMI3 = 3 };
enum { FUNC_GET = 1, FUNC_SET = 2, FUNC_STEP = 3, FUNC_EVENT = 4, FUNC_ME = 5,
       FUNC_NONFINITE = 6 };
enum { END_TIME = 0, END_SIGNAL = 1, END_CONDITION = 2, END_TERMINATED = 3, END_ERROR = 4 };

typedef struct {
    int32_t kind, n_real, n_int, n_bool;
    void *instance;
    void *get_real, *get_int, *get_bool, *set_real, *do_step;
    const uint32_t *vr_real, *vr_int, *vr_bool;
    const double *constant; /* KIND_CONSTANT: its outputs */
    int32_t out_offset, n_out;
    int32_t n_in[2];        /* [0] inputs fed by earlier components, [1] by later ones */
    const uint32_t *in_vr[2];
    const int32_t *in_src[2]; /* column of the source output in the outputs vector */
    const double *in_gain[2], *in_off[2]; /* NULL: the group is untransformed */
    /* per run */
    int32_t rate, delay;
    double jitter;
    uint64_t jitter_key; /* crc32 of the component's name */
    int32_t sampled;     /* record its sample indices into samples */
    int64_t *samples;
    int64_t n_samples;
    int32_t terminated; /* out: asked to terminate */
    void *on_stop;      /* stop_cb, or NULL: a discard is a failure */
    double reached;     /* out: the time its state reached when it asked to terminate */
    int32_t stopped;    /* it asked to terminate: no more inputs or steps */
    eme_plant *me;      /* a Model Exchange FMU: its doStep integrates it (me_step) */
} efl_comp;

typedef struct {
    int32_t n_comp, n_cols, scheme, general; /* scheme 0 Gauss-Seidel, 1 Jacobi */
    double t0, h;
    int64_t n_max;
    int32_t stop_col, when_col, when_op, _pad; /* columns of the outputs vector, -1: none */
    double when_x;
    uint64_t jitter_seed;
    double *rows; /* (n_max + 1) x (1 + n_cols) */
    /* out */
    int64_t n_rows, k;
    int32_t ended, n_err;
    double t_err;
    int32_t *err_comp, *err_func, *err_status; /* n_comp each */
    double *err_h;
    double *where; /* NULL, or [the index + 1 of the component being called, last row's t] */
} efl_run;

typedef struct {
    int64_t j, current, next;
} schedule;

typedef struct {
    int64_t *at;   /* arrival base step */
    double *vals;  /* n_out per entry */
    int32_t head, count, cap;
} queue;

typedef struct {
    efl_run *r;
    efl_comp *c;
    double *cur, *seen; /* outputs as read; as the consumers see them (latency) */
    double *in_buf;
    int32_t *ibuf;
    bool *bbuf;
    queue *q;
} ctx;

static uint64_t splitmix64(uint64_t x) {
    x += 0x9E3779B97F4A7C15ULL;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
    return x ^ (x >> 31);
}

/* master.jitter_offset */
static int64_t jitter_offset(uint64_t seed, uint64_t key, int64_t j, double jitter, double h) {
    if (j == 0 || jitter == 0.0) return 0;
    uint64_t x = splitmix64(seed * 0x632BE59BD9B4E019ULL + key * 0x8CB92BA72F3D8DD7ULL
                            + (uint64_t)j);
    double u = ((double)(x >> 11) / 9007199254740991.0) * 2.0 - 1.0;
    double y = u * jitter / h;
    return y >= 0.0 ? (int64_t)floor(y + 0.5) : -(int64_t)floor(-y + 0.5);
}

static int64_t sample_at(const ctx *x, const efl_comp *c, int64_t j) {
    int64_t s = j * c->rate;
    if (c->jitter > 0.0) s += jitter_offset(x->r->jitter_seed, c->jitter_key, j, c->jitter, x->r->h);
    return s;
}

static bool schedule_at(const ctx *x, const efl_comp *c, schedule *s, int64_t k) {
    if (k == s->next) {
        s->j += 1;
        s->current = s->next;
        s->next = sample_at(x, c, s->j + 1);
    }
    return k == s->current;
}

static void fail(ctx *x, int i, int func, int status, double h) {
    efl_run *r = x->r;
    r->err_comp[r->n_err] = i;
    r->err_func[r->n_err] = func;
    r->err_status[r->n_err] = status;
    r->err_h[r->n_err] = h;
    r->n_err++;
}

/* -(p + 1) when Real output p of component i is not finite (NaN, inf), else 0 */
static int check_finite(const efl_comp *c, const double *out) {
    for (int p = 0; p < c->n_real; p++)
        if (!isfinite(out[p])) return -(p + 1);
    return 0;
}


/* get_outputs of component i into out (its slice of the outputs vector); the failing
   status, -(p + 1) for a Real output p that is not finite, or 0 */
static int read_outputs(ctx *x, int i, double *out) {
    efl_comp *c = &x->c[i];
    int st = 0;
    if (c->kind == KIND_CONSTANT) {
        memcpy(out, c->constant, sizeof(double) * (size_t)c->n_out);
        return 0;
    }
    if (x->r->where) *x->r->where = (double)(i + 1);
    if (c->kind == KIND_FMI2) {
        if (c->n_real) {
            st = ((f2_get_real)c->get_real)(c->instance, c->vr_real, (size_t)c->n_real, out);
            if (st > 1) return st;
        }
        if (c->n_int) {
            int *b = (int *)x->ibuf;
            st = ((f2_get_int)c->get_int)(c->instance, c->vr_int, (size_t)c->n_int, b);
            if (st > 1) return st;
            for (int p = 0; p < c->n_int; p++) out[c->n_real + p] = (double)b[p];
        }
        if (c->n_bool) {
            int *b = (int *)x->ibuf;
            st = ((f2_get_int)c->get_bool)(c->instance, c->vr_bool, (size_t)c->n_bool, b);
            if (st > 1) return st;
            for (int p = 0; p < c->n_bool; p++) out[c->n_real + c->n_int + p] = (double)b[p];
        }
        return check_finite(c, out);
    }
    if (c->n_real) {
        st = ((f3_get_f64)c->get_real)(c->instance, c->vr_real, (size_t)c->n_real, out,
                                       (size_t)c->n_real);
        if (st > 1) return st;
    }
    if (c->n_int) {
        st = ((f3_get_i32)c->get_int)(c->instance, c->vr_int, (size_t)c->n_int, x->ibuf,
                                      (size_t)c->n_int);
        if (st > 1) return st;
        for (int p = 0; p < c->n_int; p++) out[c->n_real + p] = (double)x->ibuf[p];
    }
    if (c->n_bool) {
        st = ((f3_get_bool)c->get_bool)(c->instance, c->vr_bool, (size_t)c->n_bool, x->bbuf,
                                        (size_t)c->n_bool);
        if (st > 1) return st;
        for (int p = 0; p < c->n_bool; p++)
            out[c->n_real + c->n_int + p] = x->bbuf[p] ? 1.0 : 0.0;
    }
    return check_finite(c, out);
}

/* set_inputs of group g of component i from the vector src; 0 or the failing status */
static int set_group(ctx *x, int i, int g, const double *src) {
    efl_comp *c = &x->c[i];
    if (c->stopped) return 0; /* after a terminating step only getters are allowed */
    int n = c->n_in[g];
    const int32_t *s = c->in_src[g];
    double *buf = x->in_buf;
    if (c->in_gain[g] == NULL) {
        for (int p = 0; p < n; p++) buf[p] = src[s[p]];
    } else {
        const double *gain = c->in_gain[g], *off = c->in_off[g];
        for (int p = 0; p < n; p++) buf[p] = src[s[p]] * gain[p] + off[p];
    }
    if (x->r->where) *x->r->where = (double)(i + 1);
    int st = c->kind == KIND_FMI2
                 ? ((f2_set_real)c->set_real)(c->instance, c->in_vr[g], (size_t)n, buf)
                 : ((f3_set_f64)c->set_real)(c->instance, c->in_vr[g], (size_t)n, buf, (size_t)n);
    return st > 1 ? st : 0;
}

#define SET(i, g, src)                                        \
    do {                                                      \
        int st_ = set_group(x, (i), (g), (src));              \
        if (st_) {                                            \
            fail(x, (i), FUNC_SET, st_, 0.0);                 \
            return -1;                                        \
        }                                                     \
    } while (0)

#define READ(i, dst)                                          \
    do {                                                      \
        int st_ = read_outputs(x, (i), (dst));                \
        if (st_) {                                            \
            if (st_ < 0) fail(x, (i), FUNC_NONFINITE, -st_ - 1, (dst)[-st_ - 1]); \
            else fail(x, (i), FUNC_GET, st_, 0.0);            \
            return -1;                                        \
        }                                                     \
    } while (0)

static int reread(ctx *x, int i) {
    READ(i, x->cur + x->c[i].out_offset);
    return 0;
}

static int gauss_seidel(ctx *x) {
    int n = x->r->n_comp;
    for (int i = 0; i < n; i++) {
        efl_comp *c = &x->c[i];
        if (c->n_in[0]) SET(i, 0, x->cur);
        READ(i, x->cur + c->out_offset);
    }
    for (int i = 0; i < n; i++)
        if (x->c[i].n_in[1]) SET(i, 1, x->cur);
    return 0;
}

static int jacobi(ctx *x) {
    int n = x->r->n_comp;
    for (int i = 0; i < n; i++) READ(i, x->cur + x->c[i].out_offset);
    for (int i = 0; i < n; i++)
        for (int g = 0; g < 2; g++)
            if (x->c[i].n_in[g]) SET(i, g, x->cur);
    return 0;
}

/* Master._timed_exchange: read(i, k, now) */
static int timed_read(ctx *x, int i, int64_t k, int now) {
    efl_comp *c = &x->c[i];
    double *fresh = x->cur + c->out_offset;
    READ(i, fresh);
    size_t bytes = sizeof(double) * (size_t)c->n_out;
    if (c->delay == 0 || now) {
        memcpy(x->seen + c->out_offset, fresh, bytes);
    } else {
        queue *q = &x->q[i];
        int slot = (q->head + q->count) % q->cap;
        q->at[slot] = k + c->delay;
        memcpy(q->vals + (size_t)slot * (size_t)c->n_out, fresh, bytes);
        q->count++;
    }
    return 0;
}

static int timed_exchange(ctx *x, int64_t k, const bool *active, int scheme, int now) {
    int n = x->r->n_comp;
    for (int i = 0; i < n; i++) { /* arrive(k) */
        queue *q = &x->q[i];
        efl_comp *c = &x->c[i];
        while (q->count && q->at[q->head] <= k) {
            memcpy(x->seen + c->out_offset, q->vals + (size_t)q->head * (size_t)c->n_out,
                   sizeof(double) * (size_t)c->n_out);
            q->head = (q->head + 1) % q->cap;
            q->count--;
        }
    }
    if (scheme == 0) {
        for (int i = 0; i < n; i++) {
            if (!active[i]) continue;
            if (x->c[i].n_in[0]) SET(i, 0, x->seen);
            if (timed_read(x, i, k, now)) return -1;
        }
    } else {
        for (int i = 0; i < n; i++)
            if (active[i] && timed_read(x, i, k, now)) return -1;
        for (int i = 0; i < n; i++)
            if (active[i] && x->c[i].n_in[0]) SET(i, 0, x->seen);
    }
    for (int i = 0; i < n; i++)
        if (active[i] && x->c[i].n_in[1]) SET(i, 1, x->seen);
    return 0;
}

/* one doStep; 0 ok, 1 asked to terminate (FMI's terminateSimulation: c->reached is the
   time its state reached), -1 failed (recorded); as FmuComponent.do_step in co-simulation */
static int me_step(ctx *x, int i, double t, double h);

static int do_step(ctx *x, int i, double t, double h) {
    efl_comp *c = &x->c[i];
    if (c->kind == KIND_CONSTANT) return 0;
    if (x->r->where) *x->r->where = (double)(i + 1);
    if (c->me) return me_step(x, i, t, h);
    if (c->kind == KIND_FMI2) {
        int st = ((f2_do_step)c->do_step)(c->instance, t, h, 1);
        if (st <= 1) return 0;
        /* FMI 2.0's own stop: fmi2Discard with fmi2GetBooleanStatus(fmi2Terminated) true */
        double last = t + h;
        if (st == 2 && c->on_stop && ((stop_cb)c->on_stop)(i, t, h, &last)) {
            c->reached = last;
            c->stopped = 1;
            return 1;
        }
        fail(x, i, FUNC_STEP, st, h);
        return -1;
    }
    bool event = false, term = false, early = false;
    double last = t;
    int st = ((f3_do_step)c->do_step)(c->instance, t, h, true, &event, &term, &early, &last);
    if (term && st <= 2) { /* FMI 3.0's own stop, the state at lastSuccessfulTime */
        c->reached = (t <= last && last <= t + h) ? last : t + h;
        if (c->on_stop) ((stop_cb)c->on_stop)(i, t, h, &c->reached);
        c->stopped = 1;
        return 1;
    }
    if (st > 1) {
        fail(x, i, FUNC_STEP, st, h);
        return -1;
    }
    if (event || early) {
        fail(x, i, FUNC_EVENT, 3, h);
        return -1;
    }
    return 0;
}

/* a Model Exchange FMU's doStep: its states integrated from t to t + h (me_integrator.c),
   the inputs held; 0 ok, 1 it asked to terminate, -1 failed (what failed in c->me) */
static int me_step(ctx *x, int i, double t, double h) {
    efl_comp *c = &x->c[i];
    double reached = t + h;
    int s = eme_do_step(c->me, t, h, &reached);
    if (s == 1) {
        c->reached = reached;
        c->stopped = 1;
        return 1;
    }
    if (s < 0) {
        fail(x, i, FUNC_ME, c->me->err_status, h);
        return -1;
    }
    return 0;
}

static int stop_met(const efl_run *r, double v) {
    switch (r->when_op) {
    case 0: return v <= r->when_x;
    case 1: return v < r->when_x;
    case 2: return v >= r->when_x;
    default: return v > r->when_x;
    }
}

/* 0 on a normal end (r->ended says which), -1 when out of memory */
int efl_run_loop(efl_run *r, efl_comp *comps) {
    int n = r->n_comp, width = r->n_cols + 1, max_in = 1, max_int = 1;
    for (int i = 0; i < n; i++) {
        for (int g = 0; g < 2; g++)
            if (comps[i].n_in[g] > max_in) max_in = comps[i].n_in[g];
        int m = comps[i].n_int > comps[i].n_bool ? comps[i].n_int : comps[i].n_bool;
        if (m > max_int) max_int = m;
    }
    ctx x = {r, comps, NULL, NULL, NULL, NULL, NULL, NULL};
    x.cur = calloc((size_t)r->n_cols + 1, sizeof(double));
    x.seen = calloc((size_t)r->n_cols + 1, sizeof(double));
    x.in_buf = malloc(sizeof(double) * (size_t)max_in);
    x.ibuf = malloc(sizeof(int32_t) * (size_t)max_int);
    x.bbuf = malloc(sizeof(bool) * (size_t)max_int);
    x.q = calloc((size_t)n, sizeof(queue));
    schedule *sched = calloc((size_t)n, sizeof(schedule));
    bool *active = malloc(sizeof(bool) * (size_t)n);
    int rc = 0;
    if (!x.cur || !x.seen || !x.in_buf || !x.ibuf || !x.bbuf || !x.q || !sched || !active) {
        rc = -1;
        goto done;
    }
    for (int i = 0; i < n; i++) {
        if (comps[i].delay > 0) {
            queue *q = &x.q[i];
            q->cap = comps[i].delay + 2;
            q->at = malloc(sizeof(int64_t) * (size_t)q->cap);
            q->vals = malloc(sizeof(double) * (size_t)q->cap * (size_t)(comps[i].n_out + 1));
            if (!q->at || !q->vals) {
                rc = -1;
                goto done;
            }
        }
        active[i] = true;
        comps[i].terminated = 0;
        comps[i].stopped = 0;
        comps[i].n_samples = 0;
        if (comps[i].sampled) comps[i].samples[comps[i].n_samples++] = 0;
    }
    r->n_rows = 0;
    r->n_err = 0;
    r->ended = END_TIME;
    double h = r->h, t0 = r->t0, t = t0;
    int64_t k = 0;
    int pending = 0; /* a component asked to terminate: end at the next communication point */
    r->t_err = t0;
    /* consistent inputs at t0, whatever the scheme */
    int st = r->general ? timed_exchange(&x, 0, active, 0, 1) : gauss_seidel(&x);
    /* the row at t0 after the exchange: those whose inputs were set after their outputs
       were read are read again, for the record only (Schedule.first) */
    for (int i = 0; !st && i < n; i++)
        if (comps[i].n_in[1]) st = reread(&x, i);
    if (st) {
        r->ended = END_ERROR;
        goto out;
    }
    for (int i = 0; i < n; i++) {
        sched[i].j = 0;
        sched[i].current = 0;
        sched[i].next = sample_at(&x, &comps[i], 1);
        schedule_at(&x, &comps[i], &sched[i], 0);
    }
    for (;;) {
        t = t0 + (double)k * h;
        if (k > 0) {
            if (r->general) {
                for (int i = 0; i < n; i++) active[i] = schedule_at(&x, &comps[i], &sched[i], k);
                st = timed_exchange(&x, k, active, r->scheme, 0);
                for (int i = 0; i < n; i++)
                    if (comps[i].sampled && active[i])
                        comps[i].samples[comps[i].n_samples++] = k;
            } else {
                st = r->scheme == 0 ? gauss_seidel(&x) : jacobi(&x);
            }
            if (st) {
                r->ended = END_ERROR;
                r->t_err = t;
                goto out;
            }
        }
        double *row = r->rows + (size_t)r->n_rows * (size_t)width;
        row[0] = t;
        memcpy(row + 1, x.cur, sizeof(double) * (size_t)r->n_cols);
        r->n_rows++;
        if (r->where) r->where[1] = t; /* the time of the last row, for a process watching */
        if (r->stop_col >= 0 && x.cur[r->stop_col] != 0.0) {
            r->ended = END_SIGNAL;
            break;
        }
        if (r->when_col >= 0 && stop_met(r, x.cur[r->when_col])) {
            r->ended = END_CONDITION;
            break;
        }
        if (pending) { /* the communication point after a terminating step: the end */
            r->ended = END_TERMINATED;
            break;
        }
        if (k >= r->n_max) break;
        for (int i = 0; i < n; i++) {
            if (r->general && !active[i]) continue; /* inside its sample period */
            double hi = r->general ? (double)(sched[i].next - sched[i].current) * h : h;
            int s = do_step(&x, i, t, hi);
            if (s == 1) {
                comps[i].terminated = 1;
                pending = 1;
            }
        }
        if (r->n_err) {
            r->ended = END_ERROR;
            r->t_err = t;
            break;
        }
        k++;
    }
out:
    r->k = k;
done:
    if (x.q)
        for (int i = 0; i < n; i++) {
            free(x.q[i].at);
            free(x.q[i].vals);
        }
    free(x.cur);
    free(x.seen);
    free(x.in_buf);
    free(x.ibuf);
    free(x.bbuf);
    free(x.q);
    free(sched);
    free(active);
    return rc;
}
