/* Helpers shared by the FMI glue of every model: logging, Python-style float formatting. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "glue.h"

void log_message(Instance *inst, int status, const char *fmt, ...) {
    char buf[2048], esc[4096];
    va_list ap;
    size_t i, j;
    if (!inst->sink) return;
    if (!inst->logging && status == ST_OK) return;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    for (i = 0, j = 0; buf[i] && j + 2 < sizeof esc; i++) {
        if (buf[i] == '%') esc[j++] = '%'; /* importers may format the message printf-style */
        esc[j++] = buf[i];
    }
    esc[j] = 0;
    inst->sink(inst, status, status >= ST_ERROR ? "logStatusError"
                             : status == ST_WARNING ? "logStatusWarning" : "logAll", esc);
}

const char *py_repr(double x, char *buf, size_t n) {
    char digits[40], tmp[64];
    int p, exp10, len, i, pos;
    const char *sign = signbit(x) ? "-" : "";
    if (isnan(x)) { snprintf(buf, n, "nan"); return buf; }
    if (isinf(x)) { snprintf(buf, n, "%sinf", sign); return buf; }
    if (x == 0.0) { snprintf(buf, n, "%s0.0", sign); return buf; }
    for (p = 1; p <= 17; p++) { /* shortest round-tripping digits */
        snprintf(tmp, sizeof tmp, "%.*e", p - 1, fabs(x));
        if (strtod(tmp, NULL) == fabs(x)) break;
    }
    /* tmp = d.ddddde[+-]XX */
    len = 0;
    for (i = 0; tmp[i] && tmp[i] != 'e'; i++)
        if (tmp[i] != '.') digits[len++] = tmp[i];
    digits[len] = 0;
    while (len > 1 && digits[len - 1] == '0') digits[--len] = 0;
    exp10 = atoi(tmp + i + 1);
    if (exp10 >= -5 + 1 && exp10 < 16) {
        char out[64];
        pos = 0;
        if (exp10 < 0) {
            out[pos++] = '0'; out[pos++] = '.';
            for (i = 0; i < -exp10 - 1; i++) out[pos++] = '0';
            for (i = 0; i < len; i++) out[pos++] = digits[i];
        } else {
            for (i = 0; i <= exp10; i++) out[pos++] = i < len ? digits[i] : '0';
            out[pos++] = '.';
            if (len > exp10 + 1) for (i = exp10 + 1; i < len; i++) out[pos++] = digits[i];
            else out[pos++] = '0';
        }
        out[pos] = 0;
        snprintf(buf, n, "%s%s", sign, out);
    } else {
        char mant[48];
        pos = 0;
        mant[pos++] = digits[0];
        if (len > 1) { mant[pos++] = '.'; for (i = 1; i < len; i++) mant[pos++] = digits[i]; }
        mant[pos] = 0;
        snprintf(buf, n, "%s%se%c%02d", sign, mant, exp10 < 0 ? '-' : '+', abs(exp10));
    }
    return buf;
}

/* ---- the instance, shared by the FMI 2.0 and 3.0 glue -------------------------------- */

static const char *const MODE_NAME[] = {
    "the instantiated state (before initialization)", "initialization mode", "step mode",
    "the step-failed state (after a discarded step: get values, restore an FMU state, "
    "terminate or reset)", "event mode", "continuous-time mode", "the terminated state",
    "error"};

char *glue_strdup(const char *s) {
    size_t n = strlen(s) + 1;
    char *out = (char *)malloc(n);
    if (out) memcpy(out, s, n);
    return out;
}

static void set_defaults(Instance *inst) {
    int i;
    for (i = 0; i < N_VARS; i++) {
        inst->real[i] = REAL_STARTS[i];
        inst->integer[i] = INTEGER_STARTS[i];
        inst->boolean[i] = BOOLEAN_STARTS[i];
        free(inst->string[i]);
        inst->string[i] = STRING_STARTS[i] ? glue_strdup(STRING_STARTS[i]) : NULL;
    }
    inst->mode = MODE_INSTANTIATED;
    inst->start_time = inst->time = 0.0;
    inst->dirty = 1;
    inst->error[0] = 0;
}

Instance *glue_new(const char *name, const char *resources_dir, int logging, LogSink sink,
                   void *env) {
    Instance *inst = (Instance *)calloc(1, sizeof(Instance));
    size_t n;
    if (!inst) return NULL;
    inst->sink = sink;
    inst->env = env;
    snprintf(inst->name, sizeof inst->name, "%s", name ? name : MODEL_IDENTIFIER);
    inst->logging = logging;
    snprintf(inst->resources, sizeof inst->resources, "%s", resources_dir ? resources_dir : "");
    n = strlen(inst->resources);
    if (n > 0 && n + 1 < sizeof inst->resources && inst->resources[n - 1] != '/' &&
        inst->resources[n - 1] != '\\') { /* Windows paths may end with a backslash */
        inst->resources[n] = '/';
        inst->resources[n + 1] = 0;
    }
    set_defaults(inst);
    if (model_instantiate(inst) != 0) {
        inst->env = NULL; /* the caller frees its own */
        glue_free(inst);
        return NULL;
    }
    return inst;
}

void glue_free(Instance *inst) {
    int i;
    if (!inst) return;
    model_free(inst);
    for (i = 0; i < N_VARS; i++) free(inst->string[i]);
    free(inst->env);
    free(inst);
}

void glue_reset(Instance *inst) {
    set_defaults(inst);
    model_reset(inst);
}

int glue_allowed(Instance *inst, const char *fn, unsigned modes) {
    if (modes & MODE_BIT(inst->mode)) return 1;
    if (inst->mode == MODE_ERROR)
        log_message(inst, ST_ERROR, "%s: not allowed after an error (%s); reset or free the "
                    "instance", fn, inst->error[0] ? inst->error : "unknown");
    else
        log_message(inst, ST_ERROR, "%s: not allowed in %s%s", fn, MODE_NAME[inst->mode],
                    inst->me ? " of a Model Exchange instance" : "");
    return 0;
}

int glue_check_vr(Instance *inst, const char *fn, unsigned vr, int kind, const char *kind_name) {
    if (vr >= N_VARS || VAR_KIND[vr] != kind) {
        log_message(inst, ST_ERROR, "%s: no %s variable with value reference %u", fn,
                    kind_name, vr);
        return 0;
    }
    return 1;
}

int glue_check_args(Instance *inst, const char *fn, const void *vr, size_t n, const void *v) {
    if (n > 0 && (!vr || !v)) {
        log_message(inst, ST_ERROR, "%s: NULL value-reference or value array", fn);
        return 0;
    }
    return 1;
}

int glue_settable(Instance *inst, const char *fn, unsigned vr) {
    if (VAR_CAUSALITY[vr] == C_OUTPUT || VAR_CAUSALITY[vr] == C_LOCAL) {
        log_message(inst, ST_ERROR, "%s: %s is %s, it cannot be set", fn, VAR_NAMES[vr],
                    VAR_CAUSALITY[vr] == C_OUTPUT ? "an output" : "computed by the model");
        return 0;
    }
    if (inst->mode == MODE_CONT && VAR_CAUSALITY[vr] != C_INPUT) {
        log_message(inst, ST_ERROR, "%s: %s can be set in continuous-time mode only if it is "
                    "a continuous input", fn, VAR_NAMES[vr]);
        return 0;
    }
    if (VAR_CAUSALITY[vr] == C_PARAMETER && inst->mode != MODE_INSTANTIATED &&
        inst->mode != MODE_INIT) {
        log_message(inst, ST_ERROR, "%s: parameter %s is fixed after initialization", fn,
                    VAR_NAMES[vr]);
        return 0;
    }
    return 1;
}

void glue_before_get(Instance *inst) {
    if (inst->mode == MODE_INIT) model_initial_outputs(inst);
    else if ((inst->mode == MODE_STEP || inst->mode == MODE_EVENT || inst->mode == MODE_CONT)
             && inst->dirty) {
        model_update(inst);
        inst->dirty = 0;
    }
}

void glue_touch(Instance *inst) { inst->dirty = 1; }

int glue_number_ok(const Instance *inst, unsigned vr) {
    double x = inst->real[vr];
    return isfinite(x) || (isinf(x) && VAR_INF_OK[vr]) ||
           (VAR_CAUSALITY[vr] != C_OUTPUT && VAR_CAUSALITY[vr] != C_LOCAL);
}

int glue_check_outputs(Instance *inst, const char *fn, const unsigned *vr, size_t n) {
    char out[600] = "", a[40];
    size_t i, len;
    int bad = 0;
    for (i = 0; i < n; i++) /* isfinite first: the common case without a call */
        if (!isfinite(inst->real[vr[i]]) && !glue_number_ok(inst, vr[i])) bad = 1;
    if (!bad || inst->mode == MODE_ERROR || inst->mode == MODE_TERMINATED) return ST_OK;
    for (i = 0; i < N_VARS; i++) { /* every output that is not a number it may take */
        if (VAR_KIND[i] != K_REAL || glue_number_ok(inst, (unsigned)i)) continue;
        len = strlen(out);
        snprintf(out + len, sizeof out - len, "%s%s = %s", len ? ", " : "", VAR_NAMES[i],
                 py_repr(inst->real[i], a, sizeof a));
    }
    model_explain_outputs(inst, fn, out);
    return ST_DISCARD;
}

int glue_set_string(Instance *inst, const char *fn, unsigned vr, const char *value) {
    char *copy;
    if (!value) {
        log_message(inst, ST_ERROR, "%s: NULL string for %s", fn, VAR_NAMES[vr]);
        return 0;
    }
    copy = glue_strdup(value);
    if (!copy) { log_message(inst, ST_ERROR, "%s: out of memory", fn); return 0; }
    free(inst->string[vr]);
    inst->string[vr] = copy;
    inst->dirty = 1;
    return 1;
}

int glue_exit_initialization(Instance *inst) {
    inst->time = inst->start_time;
    if (model_exit_initialization(inst) != 0) {
        inst->mode = MODE_ERROR;
        return ST_ERROR;
    }
    inst->mode = inst->me ? MODE_EVENT : MODE_STEP;
    inst->dirty = 1;
    return ST_OK;
}

int glue_do_step(Instance *inst, const char *fn, double t, double h) {
    int status;
    char a[32], b[32];
    if (!glue_allowed(inst, fn, MODE_BIT(MODE_STEP))) return ST_ERROR;
    if (!isfinite(t) || !isfinite(h) || !(h > 0.0)) {
        log_message(inst, ST_ERROR, "%s: t = %s s, h = %s s: the time must be finite and the "
                    "step size finite and > 0", fn, py_repr(t, a, sizeof a),
                    py_repr(h, b, sizeof b));
        return ST_ERROR;
    }
    if (fabs(t - inst->time) > 1e-9 * fmax(1.0, fabs(inst->time))) {
        log_message(inst, ST_ERROR, "%s: communication point t = %s s is not the instance's "
                    "time %s s (no rollback or skip: restore a state with the FMU-state "
                    "functions first)", fn, py_repr(t, a, sizeof a),
                    py_repr(inst->time, b, sizeof b));
        return ST_ERROR;
    }
    status = model_do_step(inst, t, h);
    if (status == ST_ERROR) { inst->mode = MODE_ERROR; return ST_ERROR; }
    if (status == ST_DISCARD) { inst->mode = MODE_STEP_FAILED; return status; }
    if (status != ST_OK) return status;
    inst->time = t + h;
    inst->dirty = 1;
    return ST_OK;
}

typedef struct {
    Mode mode;
    double start_time, time;
    int dirty;
    double real[N_VARS];
    int integer[N_VARS];
    int boolean[N_VARS];
    char *string[N_VARS];
    char error[1024];
    ModelState state;
} Snapshot;

void glue_free_state(void *state) {
    Snapshot *s = (Snapshot *)state;
    int i;
    if (!s) return;
    for (i = 0; i < N_VARS; i++) free(s->string[i]);
    free(s);
}

void *glue_get_state(Instance *inst, const char *fn, void *reuse) {
    Snapshot *s;
    int i;
    if (!glue_allowed(inst, fn, M_ANY)) return NULL;
    s = reuse ? (Snapshot *)reuse : (Snapshot *)calloc(1, sizeof(Snapshot));
    if (!s) { log_message(inst, ST_ERROR, "%s: out of memory", fn); return NULL; }
    for (i = 0; i < N_VARS; i++) { free(s->string[i]); s->string[i] = NULL; }
    s->mode = inst->mode; s->start_time = inst->start_time; s->time = inst->time;
    s->dirty = inst->dirty;
    memcpy(s->real, inst->real, sizeof s->real);
    memcpy(s->integer, inst->integer, sizeof s->integer);
    memcpy(s->boolean, inst->boolean, sizeof s->boolean);
    memcpy(s->error, inst->error, sizeof s->error);
    s->state = inst->state;
    for (i = 0; i < N_VARS; i++)
        if (inst->string[i]) s->string[i] = glue_strdup(inst->string[i]);
    return s;
}

int glue_set_state(Instance *inst, const char *fn, void *state) {
    Snapshot *s = (Snapshot *)state;
    int i;
    if (!s) { log_message(inst, ST_ERROR, "%s: NULL state", fn); return 0; }
    if (!glue_allowed(inst, fn, M_ANY)) return 0;
    inst->mode = s->mode; inst->start_time = s->start_time; inst->time = s->time;
    inst->dirty = s->dirty;
    memcpy(inst->real, s->real, sizeof s->real);
    memcpy(inst->integer, s->integer, sizeof s->integer);
    memcpy(inst->boolean, s->boolean, sizeof s->boolean);
    memcpy(inst->error, s->error, sizeof s->error);
    inst->state = s->state;
    for (i = 0; i < N_VARS; i++) {
        free(inst->string[i]);
        inst->string[i] = s->string[i] ? glue_strdup(s->string[i]) : NULL;
    }
    return 1;
}

/* ---- Model Exchange ---------------------------------------------------------------- */

#if N_STATES > 0
static int check_n(Instance *inst, const char *fn, const void *p, size_t n, size_t want,
                   const char *what) {
    if (n != want || (n > 0 && !p)) {
        log_message(inst, ST_ERROR, "%s: %u %s expected (got %u%s)", fn, (unsigned)want, what,
                    (unsigned)n, p ? "" : ", NULL array");
        return 0;
    }
    return 1;
}

int glue_me_set_time(Instance *inst, const char *fn, double t) {
    char a[40];
    if (!isfinite(t)) {
        log_message(inst, ST_ERROR, "%s: t = %s s: the time must be finite", fn,
                    py_repr(t, a, sizeof a));
        return ST_ERROR;
    }
    inst->time = t;
    inst->dirty = 1;
    return ST_OK;
}

int glue_me_states(Instance *inst, const char *fn, double *x, size_t n, int set) {
    size_t i;
    char a[40], b[40];
    if (!check_n(inst, fn, x, n, N_STATES, "continuous states")) return ST_ERROR;
    if (!set) {
        if (inst->mode == MODE_INIT) model_initial_outputs(inst);
        model_get_states(inst, x);
        return ST_OK;
    }
    for (i = 0; i < N_STATES; i++) {
        if (!isfinite(x[i])) {
            log_message(inst, ST_ERROR, "%s: state %s = %s at t = %s s: must be finite", fn,
                        VAR_NAMES[STATE_VRS[i]], py_repr(x[i], a, sizeof a),
                        py_repr(inst->time, b, sizeof b));
            return ST_DISCARD;
        }
    }
    model_set_states(inst, x);
    inst->dirty = 1;
    return ST_OK;
}

int glue_me_derivatives(Instance *inst, const char *fn, double *dx, size_t n) {
    unsigned vr[N_STATES];
    size_t i;
    if (!check_n(inst, fn, dx, n, N_STATES, "state derivatives")) return ST_ERROR;
    if (inst->mode != MODE_CONT) glue_before_get(inst); /* the outputs wait for a getter */
    model_derivatives(inst, dx);
    for (i = 0; i < N_STATES; i++) { inst->real[DERIVATIVE_VRS[i]] = dx[i]; vr[i] = DERIVATIVE_VRS[i]; }
    return glue_check_outputs(inst, fn, vr, N_STATES);
}

int glue_me_event_indicators(Instance *inst, const char *fn, double *z, size_t n) {
    if (!check_n(inst, fn, z, n, N_EVENT_INDICATORS, "event indicators")) return ST_ERROR;
    if (inst->mode == MODE_INIT) model_initial_outputs(inst);
    model_event_indicators(inst, z);
    return ST_OK;
}

int glue_me_nominals(Instance *inst, const char *fn, double *x, size_t n) {
    size_t i;
    if (!check_n(inst, fn, x, n, N_STATES, "nominals")) return ST_ERROR;
    for (i = 0; i < N_STATES; i++) x[i] = STATE_NOMINALS[i];
    return ST_OK;
}

int glue_me_update(Instance *inst, const char *fn, int *terminate) {
    int status;
    (void)fn;
    *terminate = 0;
    status = model_event_update(inst, terminate);
    inst->dirty = 1;
    if (status == ST_ERROR) inst->mode = MODE_ERROR;
    return status;
}
#endif
