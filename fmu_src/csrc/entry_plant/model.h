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
} ModelState;

typedef struct { int unused; } ModelStatic;

#endif
