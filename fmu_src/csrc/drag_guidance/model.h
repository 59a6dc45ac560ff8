/* DragGuidanceC: the state the glue copies (FMU-state functions) and the data read once. */
#ifndef DRAG_GUIDANCE_MODEL_H
#define DRAG_GUIDANCE_MODEL_H

typedef struct {
    int ready;          /* parameters accepted at exit of initialization */
    int measured;       /* drag_rate_source == measured */
    int method;         /* 0 exact, 1 euler, 2 rk4 */
    int energy;         /* indexing == energy */
    int update;         /* range_update */
    double eps0, a, b, l1, l2, eps, hs, mu, window, tau, freeze;
    double m[2][2], n[2]; /* continuous observer xh' = M xh + N x1 */
    double x1_hat, x2_hat;
    double k;           /* range-update scale (1 without the update) */
    int frozen;         /* the scale is held for the rest of the flight */
    double energy_now;  /* specific energy of the last output evaluation */
    int have_period;
    double period, coef[6]; /* Phi (row major) and Gamma of the last period */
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

#endif
