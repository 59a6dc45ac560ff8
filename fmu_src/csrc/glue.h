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

/* statuses, numbered as fmi2Status and fmi3Status both are */
#define ST_OK 0
#define ST_WARNING 1
#define ST_DISCARD 2
#define ST_ERROR 3
#define ST_FATAL 4

#include "model_vars.h"
#include "model.h"

typedef enum { MODE_INSTANTIATED, MODE_INIT, MODE_STEP, MODE_TERMINATED, MODE_ERROR } Mode;

struct Instance;
typedef void (*LogSink)(struct Instance *inst, int status, const char *category,
                        const char *message);

typedef struct Instance {
    LogSink sink;        /* the glue's: passes a message to the importer's logger */
    void *env;           /* the glue's: the importer's callbacks / environment */
    char name[256];
    char resources[4096]; /* the FMU's resources folder, '/'-terminated ("" if unknown) */
    int logging;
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
#define MODES_ANY_BUT_ERROR (MODE_BIT(MODE_INSTANTIATED) | MODE_BIT(MODE_INIT) | \
                             MODE_BIT(MODE_STEP) | MODE_BIT(MODE_TERMINATED))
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

#endif
