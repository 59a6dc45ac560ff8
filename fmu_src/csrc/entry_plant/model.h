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
} ModelState;

typedef struct { int unused; } ModelStatic;

#endif
