/* EntryPlantC: the state the glue copies (FMU-state functions). */
#ifndef ENTRY_PLANT_MODEL_H
#define ENTRY_PLANT_MODEL_H

typedef struct {
    double r0, mu, rho0, hs, k_drag, k_lift;
} Coefficients;

typedef struct {
    Coefficients c;
    double t, x[6], max_step;
    double e1[3], e2[3], n[3], frame_radius;
    int ev_idx[3], ev_dir[3];
    double ev_level[3];
    /* integrating accelerometer (accel_average_period P > 0): window index j (the window
       ending at t0 + j P), the drag integral of the current window, the last mean */
    int averaging;
    double avg_period, avg_t0, avg_j, avg_integral, avg_mean;
    /* bank actuator (bank_rate_limit, bank_acceleration_limit; off when both are 0): the
       flown bank and its rate, at rest on the first command (plant/flight.py) */
    int act_on, started; /* started: stepped at least once */
    double act_rate_limit, act_acc_limit, act_angle, act_rate, bank_flown;
} ModelState;

typedef struct { int unused; } ModelStatic;

#endif
