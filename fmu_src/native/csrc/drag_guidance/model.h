/* DragGuidanceC: the state the glue copies (FMU-state functions), the data read once, one
   sample's inputs and outputs (controller/computer.py) and the parameter table
   (controller/parameters.py). */
#ifndef DRAG_GUIDANCE_MODEL_H
#define DRAG_GUIDANCE_MODEL_H

/* controller/computer.py GuidanceInputs, field for field */
typedef struct {
    double drag_accel, lift_accel, velocity, flight_path_angle, radius, drag_rate, downrange,
        longitude, latitude, heading;
} GuidanceInputs;

/* controller/computer.py GuidanceOutputs, field for field */
typedef struct {
    double bank_angle, bank_cos, bank_cos_unsaturated, drag_ref, drag_rate_ref, drag_ddot_ref,
        drag_error, drag_rate_estimate, drag_error_estimate, drag_rate_error_estimate,
        drag_rate_used, range_scale, specific_energy, target_offset, lateral_corridor;
    int bank_reversals;
} GuidanceOutputs;

/* controller/computer.py GuidanceComputer: its settings and its state between samples */
typedef struct {
    int ready;          /* parameters accepted at exit of initialization */
    int stepped;        /* a step done since initialization */
    int measured;       /* drag_rate_source == measured */
    int method;         /* 0 exact, 1 euler, 2 rk4 */
    int energy;         /* indexing == energy */
    int update;         /* range_update */
    double eps0, a, b, l1, l2, eps, hs, mu, window, tau, freeze, target;
    double m[2][2], n[2]; /* continuous observer xh' = M xh + N x1 */
    double x1_hat, x2_hat;
    double k;           /* range-update scale (1 without the update) */
    int frozen;         /* the scale is held for the rest of the flight */
    /* the last sample, held over the next step (GuidanceComputer._held) */
    double held_t, held_x1, held_energy, held_r, held_range_to_go;
    int have_period;
    double period, coef[6]; /* Phi (row major) and Gamma of the last period */
    /* the lateral logic (controller/lateral.py LateralSettings, LateralLogic) */
    int lateral;        /* lateral: a LateralLogic samples the bank's sign */
    double cor_low, cor_high, cor_vlow, cor_vhigh, cor_p; /* the corridor d(V) */
    double rev_interval, rev_vmin, rev_swing, critical, margin;
    double target_lon, target_lat, r0; /* the target and the radius of target_offset */
    double sign;        /* LateralLogic.sign: +1 right, -1 left, 0 not yet sampled */
    double last_reversal;
    int reversals;
    int have_t;         /* LateralLogic._t is not None */
    double lat_t;       /* LateralLogic._t and _before: the state before the sample at _t */
    double before_sign, before_last;
    int before_reversals;
    /* the actuator model (controller/bank_model.py BankModel; GuidanceComputer.bank_model) */
    int aware;          /* a limit told: bank_rate_limit > 0 or bank_acceleration_limit > 0 */
    double bank_rate_limit, bank_accel_limit, feed, bm_horizon;
    double bm_angle, bm_rate, bm_direction, bm_held;
    int bm_started, bm_have_held;
    /* the sample's command and way round, and its (g0, u, nu), held for the step */
    double pend_bank, pend_direction, law_g0, law_u, law_nu;
    int have_dperiod;
    double dperiod, dcoef[2]; /* the observer's disturbance gain of the last period */
} ModelState;

typedef struct {
    int n;              /* intervals */
    double t0, dt, first[3], last;
    double *coef;       /* n x 6 quintic coefficients in time */
    double *time, *downrange; /* the nodes' time and downrange (time range to go) */
    /* the energy index (controller/modes.py EnergyReference) */
    double *e, *eh, *ecoef, *range_to_go, *velocity;
    double efirst[3], mu_over_rf;
} ModelStatic;

/* BEGIN parameter table: written by controller/parameters.py c_table(), do not edit */
typedef struct {
    int vr;             /* value reference (model_vars.h) */
    int is_word;        /* a String parameter: one of words */
    double lower;       /* a Real one: finite and > lower (>= with closed) */
    int closed;
    double upper;       /* and <= upper */
    const char *const *words;
    const char *rule;   /* what the messages say */
} ParameterRule;

static const char *const WORDS_DRAG_RATE_SOURCE[] MAYBE_UNUSED = {"observer", "measured", NULL};
static const char *const WORDS_OBSERVER_DISCRETIZATION[] MAYBE_UNUSED = {"exact", "euler", "rk4", NULL};
static const char *const WORDS_INDEXING[] MAYBE_UNUSED = {"time", "energy", NULL};
#define N_PARAMETER_RULES 30
static const ParameterRule PARAMETER_RULES[N_PARAMETER_RULES] MAYBE_UNUSED = {
    {VR_EPS0, 0, 0.0, 0, INFINITY, NULL,
     "must be a finite number > 0"},
    {VR_A, 0, 0.0, 0, INFINITY, NULL,
     "must be a finite number > 0"},
    {VR_B, 0, 0.0, 0, INFINITY, NULL,
     "must be a finite number > 0"},
    {VR_L1, 0, 0.0, 0, INFINITY, NULL,
     "must be a finite number > 0"},
    {VR_L2, 0, 0.0, 0, INFINITY, NULL,
     "must be a finite number > 0"},
    {VR_EPS, 0, 0.0, 0, INFINITY, NULL,
     "must be a finite number > 0"},
    {VR_SCALE_HEIGHT, 0, 0.0, 0, INFINITY, NULL,
     "must be a finite number > 0"},
    {VR_MU, 0, 0.0, 0, INFINITY, NULL,
     "must be a finite number > 0"},
    {VR_DRAG_AVERAGE_PERIOD, 0, 0.0, 1, INFINITY, NULL,
     "must be a finite number >= 0"},
    {VR_DRAG_RATE_SOURCE, 1, 0.0, 0, INFINITY, WORDS_DRAG_RATE_SOURCE,
     "must be one of observer, measured"},
    {VR_OBSERVER_DISCRETIZATION, 1, 0.0, 0, INFINITY, WORDS_OBSERVER_DISCRETIZATION,
     "must be one of exact, euler, rk4"},
    {VR_INDEXING, 1, 0.0, 0, INFINITY, WORDS_INDEXING,
     "must be one of time, energy"},
    {VR_RANGE_UPDATE_TIME_CONSTANT, 0, 0.0, 0, INFINITY, NULL,
     "must be a finite number > 0 s"},
    {VR_RANGE_UPDATE_FREEZE_RANGE, 0, 0.0, 1, INFINITY, NULL,
     "must be a finite number >= 0 m"},
    {VR_LATERAL_CORRIDOR_LOW, 0, 0.0, 1, 100000.0, NULL,
     "must be a finite number in [0, 100000] m"},
    {VR_LATERAL_CORRIDOR_HIGH, 0, 0.0, 1, 1000000.0, NULL,
     "must be a finite number in [0, 1e+06] m"},
    {VR_LATERAL_CORRIDOR_VELOCITY_LOW, 0, 0.0, 1, 10000.0, NULL,
     "must be a finite number in [0, 10000] m/s"},
    {VR_LATERAL_CORRIDOR_VELOCITY_HIGH, 0, 0.0, 1, 10000.0, NULL,
     "must be a finite number in [0, 10000] m/s"},
    {VR_LATERAL_CORRIDOR_EXPONENT, 0, 0.1, 1, 10.0, NULL,
     "must be a finite number in [0.1, 10]"},
    {VR_LATERAL_REVERSAL_MIN_INTERVAL, 0, 0.0, 1, 1000.0, NULL,
     "must be a finite number in [0, 1000] s"},
    {VR_LATERAL_REVERSAL_MIN_VELOCITY, 0, 0.0, 1, 10000.0, NULL,
     "must be a finite number in [0, 10000] m/s"},
    {VR_LATERAL_REVERSAL_MAX_SWING, 0, 0.0, 1, 3.141592653589793, NULL,
     "must be a finite number in [0, 3.14159] rad"},
    {VR_LATERAL_CRITICAL_CORRIDOR_FACTOR, 0, 1.0, 1, 100.0, NULL,
     "must be a finite number in [1, 100]"},
    {VR_LATERAL_BANK_MARGIN, 0, 0.0, 1, 1.5707963267948966, NULL,
     "must be a finite number in [0, 1.5708] rad"},
    {VR_TARGET_LONGITUDE, 0, -6.283185307179586, 1, 6.283185307179586, NULL,
     "must be a finite number in [-6.28319, 6.28319] rad"},
    {VR_TARGET_LATITUDE, 0, -1.5707963267948966, 1, 1.5707963267948966, NULL,
     "must be a finite number in [-1.5708, 1.5708] rad"},
    {VR_PLANET_RADIUS, 0, 0.0, 0, INFINITY, NULL,
     "must be a finite number > 0"},
    {VR_BANK_RATE_LIMIT, 0, 0.0, 1, INFINITY, NULL,
     "must be a finite number >= 0 rad/s"},
    {VR_BANK_ACCELERATION_LIMIT, 0, 0.0, 1, INFINITY, NULL,
     "must be a finite number >= 0 rad/s2"},
    {VR_BANK_MODEL_FEED, 0, 0.0, 1, 1.0, NULL,
     "must be a finite number in [0, 1]"},
};
/* END parameter table */

#endif
