/* A Model Exchange FMU (FMI 2.0 or 3.0) integrated in C between two communication points:
 * the do_step of cosim/components/model_exchange.py (ModelExchange), call for call, for
 * the compiled exchange loop (compiled_loop.c), through the FMI function pointers fmpy
 * resolved. The integrator is scipy's RK45 written again (Dormand-Prince 5(4), the same
 * tableau, error norm, step-size control, initial step and quartic dense output), so the
 * same steps as the Python path; see me_integrator.c. */
#ifndef ENTRY_COSIM_ME_INTEGRATOR_H
#define ENTRY_COSIM_ME_INTEGRATOR_H

#include <stdint.h>

/* where a failure happened (eme_plant.err_where); the status is in err_status */
enum {
    EME_OK = 0,
    EME_ERR_RHS = 1,         /* SetTime/SetContinuousStates/Get(Derivatives) in f(t, x) */
    EME_ERR_SET_TIME = 2,
    EME_ERR_SET_STATES = 3,
    EME_ERR_INDICATORS = 4,
    EME_ERR_GET_STATES = 5,
    EME_ERR_NOMINALS = 6,
    EME_ERR_ENTER_EVENT = 7,
    EME_ERR_UPDATE = 8,      /* fmi2NewDiscreteStates / fmi3UpdateDiscreteStates */
    EME_ERR_CONTINUOUS = 9,  /* EnterContinuousTimeMode */
    EME_ERR_COMPLETED = 10,  /* CompletedIntegratorStep */
    EME_ERR_SETTLE = 11,     /* the discrete states did not settle in 1000 iterations */
    EME_ERR_EVENTS = 12,     /* more than 10000 events in one communication step */
    EME_ERR_STEP = 13,       /* the step size became too small (RK45's failure) */
    EME_ERR_MEMORY = 14,
    EME_ERR_WATCH = 15       /* reading a watched output (the master's stop) */
};

/* why the flight stopped inside the FMU (eme_plant.stopped_by) */
enum { EME_BY_NONE = 0, EME_BY_TERMINATE = 1, EME_BY_WATCH = 2 };

/* a watched output's type (eme_plant.watch_type) and test (watch_op: -1 non-zero, the stop
   signal; 0 <=, 1 <, 2 >=, 3 > watch_x, the stop condition, as the loop's when_op) */
enum { EME_FLOAT64 = 0, EME_INT32 = 1, EME_BOOL = 2, EME_FLOAT32 = 3 };
#define EME_MAX_WATCH 4

typedef struct {
    int32_t fmi;             /* 2 or 3 */
    int32_t nx, nz;
    int32_t completed_needed; /* call CompletedIntegratorStep after every accepted step */
    void *instance;
    /* the FMU's functions (fmi2... or fmi3...) */
    void *set_time, *set_x, *get_dx, *get_z, *get_x, *get_nominal;
    void *enter_event, *update, *enter_continuous, *completed;
    double rtol, event_tol, max_step; /* max_step: inf for none */
    /* the integration's state, in and out (Python sets it after initialization, reads it
       back after the run): x, atol (rtol x nominals), z: nx, nx, nz doubles */
    double *x, *atol, *z;
    double time, next_event, h_try; /* h_try 0: none yet (RK45 picks the first step) */
    int32_t has_next_event, stopped;
    /* statistics of the flight, out */
    int64_t rhs, steps, state_events, time_events;
    /* the failure, out */
    int32_t err_where, err_status;
    double err_t;
    double *work; /* eme_work_size(nx, nz) doubles */
    /* the master's stops on this FMU's outputs, located inside a step (ModelExchange.watch):
       n_watch of them, read with get_real / get_int / get_bool / get_float32 */
    int32_t n_watch, stopped_by;
    void *get_real, *get_int, *get_bool, *get_float32;
    uint32_t watch_vr[EME_MAX_WATCH];
    int32_t watch_type[EME_MAX_WATCH], watch_op[EME_MAX_WATCH];
    double watch_x[EME_MAX_WATCH];
    int64_t completed_steps, step_events; /* statistics, out */
} eme_plant;

int64_t eme_work_size(int32_t nx, int32_t nz);

/* integrate from t to t + h with the inputs as set: 0 done, 1 the FMU asked to terminate
   (*reached: the time its state reached), -1 failed (err_where, err_status, err_t) */
int eme_do_step(eme_plant *p, double t, double h, double *reached);

#endif
