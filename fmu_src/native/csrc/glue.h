/*
 * What the FMI glue (fmi2_glue.c, fmi3_glue.c) and a model (<model>/model.c) share.
 *
 * The glue owns the instance: its mode, its time, the values of every variable (arrays
 * indexed by value reference), logging, the checks of every call against the mode and the
 * variable table; the model only computes. A model folder holds model.h (its ModelState,
 * a plain struct that the glue copies for the FMU-state functions, and ModelStatic, data
 * read once per instance) and model.c; the build generates model_vars.h (value references,
 * names, kinds, causalities, start values, the GUID) from the model's variable table.
 */
#ifndef ENTRY_COSIM_GLUE_H
#define ENTRY_COSIM_GLUE_H

#include <stddef.h>

#define K_REAL 0
#define K_INTEGER 1
#define K_BOOLEAN 2
#define K_STRING 3
#define C_PARAMETER 0
#define C_INPUT 1
#define C_OUTPUT 2
#define C_LOCAL 3 /* state derivatives and event indicators (Model Exchange) */

/* statuses, numbered as fmi2Status and fmi3Status both are */
#define ST_OK 0
#define ST_WARNING 1
#define ST_DISCARD 2
#define ST_ERROR 3
#define ST_FATAL 4

#include "model_vars.h"
#include "model.h"

/* The states of the FMI 2.0 / 3.0 state machines: MODE_STEP is co-simulation's step mode
   (FMI 2.0 stepComplete), MODE_STEP_FAILED follows a discarded step (FMI 2.0 stepFailed:
   only getters, FMU-state functions, terminate, reset and free), MODE_EVENT and MODE_CONT
   are Model Exchange's event and continuous-time modes. */
typedef enum { MODE_INSTANTIATED, MODE_INIT, MODE_STEP, MODE_STEP_FAILED, MODE_EVENT, MODE_CONT,
               MODE_TERMINATED, MODE_ERROR, N_MODES } Mode;

struct Instance;
typedef void (*LogSink)(struct Instance *inst, int status, const char *category,
                        const char *message);

typedef struct Instance {
    LogSink sink;        /* the glue's: passes a message to the importer's logger */
    void *env;           /* the glue's: the importer's callbacks / environment */
    char name[256];
    char resources[4096]; /* the FMU's resources folder, '/'-terminated ("" if unknown) */
    int logging;
    int me;              /* instantiated for Model Exchange (else co-simulation) */
    Mode mode;
    double start_time;
    double time;         /* the current communication point */
    int dirty;           /* inputs or parameters changed since the outputs were computed */
    double real[N_VARS];
    int integer[N_VARS];
    int boolean[N_VARS];
    char *string[N_VARS];
    char error[1024];    /* why the instance is in MODE_ERROR */
    ModelState state;    /* plain data: copied by get/setFMUstate */
    ModelStatic *fixed;  /* read once per instance (model_instantiate), freed by model_free */
} Instance;

/* logging, with printf formatting; '%' in the result is escaped for the importer */
void log_message(Instance *inst, int status, const char *fmt, ...)
#ifdef __GNUC__
    __attribute__((format(printf, 3, 4)))
#endif
    ;
/* Python's repr() of a float: "0.1", "1e-05", "inf", "nan", "-1.0" (messages read as the
   Python FMUs' do) */
const char *py_repr(double x, char *buf, size_t n);

/* ---- shared by the FMI 2.0 and 3.0 glue (instance.c) ------------------------------- */
#define MODE_BIT(x) (1u << (x))
/* the modes each function is allowed in (the FMI 2.0 and 3.0 state tables) */
#define M_INST MODE_BIT(MODE_INSTANTIATED)
#define M_INIT MODE_BIT(MODE_INIT)
#define M_STEP MODE_BIT(MODE_STEP)
#define M_FAILED MODE_BIT(MODE_STEP_FAILED)
#define M_EVENT MODE_BIT(MODE_EVENT)
#define M_CONT MODE_BIT(MODE_CONT)
#define M_TERM MODE_BIT(MODE_TERMINATED)
#define M_ERROR MODE_BIT(MODE_ERROR)
#define M_ANY (MODE_BIT(N_MODES) - 1u)
#define MASK_GET (M_INIT | M_EVENT | M_CONT | M_STEP | M_FAILED | M_TERM | M_ERROR)
#define MASK_SET_REAL (M_INST | M_INIT | M_EVENT | M_CONT | M_STEP)
#define MASK_SET_DISCRETE (M_INST | M_INIT | M_EVENT | M_STEP)
#define MASK_TERMINATE (M_EVENT | M_CONT | M_STEP | M_FAILED)
#define MASK_ME_STATES (M_INIT | M_EVENT | M_CONT | M_TERM | M_ERROR)
/* a new instance (start values set, model_instantiate called); NULL (logged) on failure */
Instance *glue_new(const char *name, const char *resources_dir, int logging, LogSink sink,
                   void *env);
void glue_free(Instance *inst);
void glue_reset(Instance *inst);
/* is fn allowed in the instance's mode? (logs why not) */
int glue_allowed(Instance *inst, const char *fn, unsigned modes);
/* does vr name a variable of this kind? kind_name is the FMI version's type name */
int glue_check_vr(Instance *inst, const char *fn, unsigned vr, int kind, const char *kind_name);
int glue_settable(Instance *inst, const char *fn, unsigned vr);
int glue_check_args(Instance *inst, const char *fn, const void *vr, size_t n, const void *v);
void glue_before_get(Instance *inst);
int glue_set_string(Instance *inst, const char *fn, unsigned vr, const char *value);
int glue_exit_initialization(Instance *inst);
/* checks, then model_do_step; ST_* */
int glue_do_step(Instance *inst, const char *fn, double t, double h);
/* a set of a value reference after init */
void glue_touch(Instance *inst);
/* an output the importer reads is never a non-finite number returned with OK: ST_OK, or
   ST_DISCARD logged (the model's model_explain_outputs names the input at fault) */
int glue_check_outputs(Instance *inst, const char *fn, const unsigned *vr, size_t n);
/* is variable vr's value a number it may take? (finite, or infinite where VAR_INF_OK) */
int glue_number_ok(const Instance *inst, unsigned vr);
/* Model Exchange (N_STATES > 0): ST_* */
int glue_me_set_time(Instance *inst, const char *fn, double t);
int glue_me_states(Instance *inst, const char *fn, double *x, size_t n, int set);
int glue_me_derivatives(Instance *inst, const char *fn, double *dx, size_t n);
int glue_me_event_indicators(Instance *inst, const char *fn, double *z, size_t n);
int glue_me_nominals(Instance *inst, const char *fn, double *x, size_t n);
int glue_me_update(Instance *inst, const char *fn, int *terminate);
/* FMU state: a snapshot (reuse: an earlier snapshot to overwrite, or NULL); NULL logged */
void *glue_get_state(Instance *inst, const char *fn, void *reuse);
int glue_set_state(Instance *inst, const char *fn, void *state);
void glue_free_state(void *state);
char *glue_strdup(const char *s);

/* ---- implemented by the model ---------------------------------------------------- */
/* once per instance, after the glue set the start values; 0: ok, else logged and failed */
int model_instantiate(Instance *inst);
void model_free(Instance *inst);
/* back to the state after instantiation (the glue restored the start values) */
void model_reset(Instance *inst);
/* in initialization mode, before outputs are read: the initial unknowns (may be a no-op) */
void model_initial_outputs(Instance *inst);
/* check parameters and start; 0: ok, else the reason is in inst->error (and logged) */
int model_exit_initialization(Instance *inst);
/* the outputs at the current time and inputs (called when dirty, before a get) */
void model_update(Instance *inst);
/* advance from t to t + h; ST_OK, ST_DISCARD (nothing changed) or ST_ERROR, logged */
int model_do_step(Instance *inst, double t, double h);
/* the outputs just computed are non-finite (out names them): log why, naming the input at
   fault, at time t; the glue returns ST_DISCARD */
void model_explain_outputs(Instance *inst, const char *fn, const char *out);
#if N_STATES > 0
/* Model Exchange: the continuous states (model_vars.h STATE_NOMINALS for their order) */
void model_get_states(const Instance *inst, double *x);
void model_set_states(Instance *inst, const double *x);
/* state derivatives and event indicators at inst->time, the states and the inputs */
void model_derivatives(Instance *inst, double *dx);
void model_event_indicators(Instance *inst, double *z);
/* event mode: the discrete states after the event; *terminate if the simulation ends */
int model_event_update(Instance *inst, int *terminate);
#endif

#endif
