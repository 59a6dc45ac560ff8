/* DragGuidanceC: the state the glue copies (FMU-state functions) and the data read once. */
#ifndef DRAG_GUIDANCE_MODEL_H
#define DRAG_GUIDANCE_MODEL_H

typedef struct {
    int ready;          /* parameters accepted at exit of initialization */
    int measured;       /* drag_rate_source == measured */
    int method;         /* 0 exact, 1 euler, 2 rk4 */
    double eps0, a, b, l1, l2, eps, hs, mu;
    double m[2][2], n[2]; /* continuous observer xh' = M xh + N x1 */
    double x1_hat, x2_hat;
    int have_period;
    double period, coef[6]; /* Phi (row major) and Gamma of the last period */
} ModelState;

typedef struct {
    int n;              /* intervals */
    double t0, dt, first[3], last;
    double *coef;       /* n x 6 quintic coefficients */
} ModelStatic;

#endif
