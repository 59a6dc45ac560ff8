/*
 * LinearTransformation: y = factor * u + offset, direct feedthrough, no state: the SSP
 * LinearTransformation of a connection as a component, for masters and containers that
 * connect variables one to one (fmpy's container FMU). In the loop FMU it turns the
 * guidance's bank angle [rad] into EntryPlantC's bank_cmd_deg [deg].
 */
#include <math.h>
#include <stdio.h>

#include "glue.h"

int model_instantiate(Instance *inst) { (void)inst; return 0; }
void model_free(Instance *inst) { (void)inst; }
void model_reset(Instance *inst) { (void)inst; }

void model_update(Instance *inst) {
    double *v = inst->real;
    v[VR_Y] = v[VR_FACTOR] * v[VR_U] + v[VR_OFFSET];
}

void model_initial_outputs(Instance *inst) { model_update(inst); }

int model_exit_initialization(Instance *inst) {
    char a[40];
    if (!isfinite(inst->real[VR_FACTOR]) || !isfinite(inst->real[VR_OFFSET])) {
        snprintf(inst->error, sizeof inst->error, "invalid parameters: factor = %s, offset "
                 "= %s: must be finite", py_repr(inst->real[VR_FACTOR], a, sizeof a),
                 py_repr(inst->real[VR_OFFSET], a + 20, 20));
        log_message(inst, ST_ERROR, "%s", inst->error);
        return -1;
    }
    return 0;
}

int model_do_step(Instance *inst, double t, double h) {
    (void)t; (void)h;
    model_update(inst);
    return ST_OK;
}

void model_explain_outputs(Instance *inst, const char *fn, const char *out) {
    char a[40], b[40];
    log_message(inst, ST_ERROR, "%s: non-finite output at t = %s s: %s (input u = %s%s)", fn,
                py_repr(inst->time, a, sizeof a), out, py_repr(inst->real[VR_U], b, sizeof b),
                isfinite(inst->real[VR_U]) ? ": factor * u + offset overflows" : "");
}
