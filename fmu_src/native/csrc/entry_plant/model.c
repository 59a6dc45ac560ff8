/*
 * EntryPlantC: point-mass Mars entry vehicle (the model; the FMI 2.0 / 3.0 glue is shared).
 *
 * The same model as the project's Python plant (plant/dynamics.py, plant/flight.py,
 * plant/geometry.py), written again in C the way a third-party tool would export it:
 *
 *   r'     = v sin(gamma)
 *   phi'   = v cos(gamma) sin(chi) / (r cos(theta))
 *   theta' = v cos(gamma) cos(chi) / r
 *   v'     = -D - g sin(gamma)
 *   gamma' = L cos(sigma) / v - (g / v - v / r) cos(gamma)
 *   chi'   = L sin(sigma) / (v cos(gamma)) + v cos(gamma) sin(chi) tan(theta) / r
 *
 * g = mu / r^2, rho = density_factor rho0 exp(-(r - r0) / h_s), D = rho v^2 S C_D / (2 m),
 * L = rho v^2 S C_L / (2 m). Integrator: classical RK4, each communication step split into
 * n = ceil(H / max_step) equal substeps, the bank angle held. Events (velocity trigger,
 * ground impact, skip-out) are bracketed by the cubic Hermite interpolant of the substep and
 * refined by Newton on the length of one RK4 step; once the flight has ended the outputs
 * describe the state at the event and flight_end says why (1 trigger, 2 impact, 3 skip-out).
 *
 * Integrating accelerometer (accel_average_period P > 0, as plant/flight.py): drag_acc is
 * the mean drag over the last completed window [t0 + jP, t0 + (j+1)P] (the instantaneous
 * drag at t0 before the first completes), from the exact integral of the cubic Hermite
 * interpolant of D, D' over each RK4 substep; lift_acc = drag_acc k_lift / k_drag.
 *
 * Bank-angle actuator (bank_rate_limit [rad/s], bank_acceleration_limit [rad/s^2], 0 = no
 * limit; plant/actuator.py, plant/flight.py): the flown bank follows the command held over
 * the step time-optimally (bang-coast-bang, the shorter way round), starting at rest on the
 * first command; each step builds its BankProfile and every RK4 stage evaluates the flown
 * bank at its own instant. Co-simulation only: Model Exchange refuses non-zero limits (the
 * profile is built per communication step from the held command; ME has no step).
 *
 * Interface differences from the project's contract (on purpose): the bank input is
 * bank_cmd_deg [deg]; several outputs have other names (see fmu_src/native/models.py).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "glue.h"

#define PI 3.14159265358979323846
#define MAX_SUBSTEPS 1.0e7 /* RK4 substeps in one communication step: beyond, refused */
#define TWO_PI (2.0 * PI)
#define CURVE_TOL 1e-12 /* [rad] distance to the switching curve treated as on it (rounding) */

enum { X_R, X_PHI, X_THETA, X_V, X_GAMMA, X_CHI };

/* ---- the bank actuator (mirrors plant/actuator.py, function for function) ------------ */

/* x wrapped to [-pi, pi) [rad] (actuator.py wrap_angle) */
static double wrap_angle(double x) {
    double y = fmod(x + PI, TWO_PI);
    if (y < 0.0) y += TWO_PI;
    return y - PI;
}

/* The flown bank over one step with the command held: up to three constant-acceleration
   phases from (sigma0, w0), then at rest on the command (actuator.py BankProfile). */
typedef struct {
    double sigma0, w0, command, duration;
    int n;                               /* number of phases */
    double dt[3], acc[3], w_start[3];    /* duration [s], acceleration, start rate */
} BankProfile;

static void profile_phase(BankProfile *p, double dt, double acc, double w_start) {
    p->dt[p->n] = dt;
    p->acc[p->n] = acc;
    p->w_start[p->n] = w_start;
    p->n++;
}

/* actuator.py BankProfile.__init__ */
static void bank_profile(BankProfile *p, double sigma0, double w0, double command, double wm,
                         double am) {
    double e = wrap_angle(command - sigma0), margin, s, big_e, big_w0, wp, t1, t2, t3;
    p->sigma0 = sigma0;
    p->command = command;
    p->n = 0;
    p->duration = 0.0;
    if (am <= 0.0) { /* infinite acceleration: the rate jumps */
        p->w0 = 0.0;
        if (wm <= 0.0 || e == 0.0) { p->sigma0 = sigma0 + e; return; }
        profile_phase(p, fabs(e) / wm, 0.0, copysign(wm, e));
        p->duration = fabs(e) / wm;
        return;
    }
    if (wm > 0.0) w0 = w0 > wm ? wm : (w0 < -wm ? -wm : w0);
    p->w0 = w0;
    margin = e - w0 * fabs(w0) / (2.0 * am);
    if (fabs(margin) <= CURVE_TOL) { /* on the switching curve: brake */
        if (w0 == 0.0) { p->sigma0 = sigma0 + e; p->w0 = 0.0; return; }
        t3 = fabs(w0) / am;
        profile_phase(p, t3, -copysign(am, w0), w0);
        p->duration = t3;
        return;
    }
    s = margin > 0.0 ? 1.0 : -1.0;
    big_e = s * e;
    big_w0 = s * w0;
    wp = (2.0 * am * big_e + big_w0 * big_w0) / 2.0;
    wp = sqrt(wp > 0.0 ? wp : 0.0);
    if (wm > 0.0 && wp > wm) wp = wm;
    t1 = (wp - big_w0) / am;
    if (!(t1 > 0.0)) t1 = 0.0;
    t2 = 0.0;
    if (wp > 0.0) {
        t2 = (big_e - (2.0 * wp * wp - big_w0 * big_w0) / (2.0 * am)) / wp;
        if (!(t2 > 0.0)) t2 = 0.0;
    }
    t3 = wp / am;
    profile_phase(p, t1, s * am, w0);
    profile_phase(p, t2, 0.0, s * wp);
    profile_phase(p, t3, -s * am, s * wp);
    p->duration = t1 + t2 + t3;
}

/* (flown bank [rad], unwrapped; its rate [rad/s] in *rate unless NULL) at tau [s] into the
   step (actuator.py BankProfile.state) */
static double profile_state(const BankProfile *p, double tau, double *rate) {
    double sigma = p->sigma0, w = p->w0, left = tau;
    int i;
    for (i = 0; i < p->n; i++) {
        w = p->w_start[i];
        if (left <= p->dt[i]) {
            if (rate) *rate = w + p->acc[i] * left;
            return sigma + w * left + 0.5 * p->acc[i] * left * left;
        }
        sigma += w * p->dt[i] + 0.5 * p->acc[i] * p->dt[i] * p->dt[i];
        left -= p->dt[i];
    }
    if (rate) *rate = 0.0; /* at rest on the command (exactly) */
    return p->sigma0 + wrap_angle(p->command - p->sigma0);
}

/* The bank flown u [s] into the communication step: sigma held (prof NULL), or the profile
   (flight.py EntryFlight._bank). */
static double bank_at(const BankProfile *prof, double sigma, double u) {
    return prof ? profile_state(prof, u, NULL) : sigma;
}

/* ---- numerics (mirrors plant/dynamics.py and plant/flight.py) ---------------------- */

static void derivatives(const double *x, double sigma, const Coefficients *c, double *dx) {
    double r = x[X_R], theta = x[X_THETA], v = x[X_V], gamma = x[X_GAMMA], chi = x[X_CHI];
    double rho = c->rho0 * exp(-(r - c->r0) / c->hs);
    double q = rho * v * v;
    double drag = c->k_drag * q, lift = c->k_lift * q, g = c->mu / (r * r);
    double sg = sin(gamma), cg = cos(gamma), sc = sin(chi), cc = cos(chi);
    double vcg_r = v * cg / r;
    dx[0] = v * sg;
    dx[1] = vcg_r * sc / cos(theta);
    dx[2] = vcg_r * cc;
    dx[3] = -drag - g * sg;
    dx[4] = lift * cos(sigma) / v - (g / v - v / r) * cg;
    dx[5] = lift * sin(sigma) / (v * cg) + vcg_r * sc * tan(theta);
}

/* One RK4 step with the bank sigma_mid at the middle stages and sigma_end at the last (k1
   given, at the step's start): all three the held bank, or the actuator's flown bank at the
   stages' instants (flight.py rk4_step). */
static void rk4_step(const double *x, double sigma_mid, double sigma_end, double h,
                     const Coefficients *c, const double *k1, double *out) {
    double k2[6], k3[6], k4[6], y[6], hh = 0.5 * h, h6 = h / 6.0;
    int i;
    for (i = 0; i < 6; i++) y[i] = x[i] + hh * k1[i];
    derivatives(y, sigma_mid, c, k2);
    for (i = 0; i < 6; i++) y[i] = x[i] + hh * k2[i];
    derivatives(y, sigma_mid, c, k3);
    for (i = 0; i < 6; i++) y[i] = x[i] + h * k3[i];
    derivatives(y, sigma_end, c, k4);
    for (i = 0; i < 6; i++) out[i] = x[i] + h6 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
}

static double hermite(double s, double y0, double d0, double y1, double d1, double h) {
    double s2 = s * s, s3 = s * s * s;
    return (2 * s3 - 3 * s2 + 1) * y0 + (s3 - 2 * s2 + s) * h * d0
           + (-2 * s3 + 3 * s2) * y1 + (s3 - s2) * h * d1;
}

/* Fraction s in [0, 1] where the Hermite cubic first crosses zero: scan, then bisect. */
static double hermite_root(double y0, double d0, double y1, double d1, double h) {
    const int n = 8;
    double lo = 0.0, ylo = y0, hi = 1.0, yhi = y1, mid, ym;
    int i, found = 0;
    for (i = 1; i <= n; i++) {
        hi = (double)i / n;
        yhi = hermite(hi, y0, d0, y1, d1, h);
        if ((ylo > 0.0) != (yhi > 0.0) || yhi == 0.0) { found = 1; break; }
        lo = hi;
        ylo = yhi;
    }
    if (!found) { hi = 1.0; yhi = y1; }
    for (i = 0; i < 60; i++) {
        mid = 0.5 * (lo + hi);
        ym = hermite(mid, y0, d0, y1, d1, h);
        if ((ylo > 0.0) != (ym > 0.0) || ym == 0.0) { hi = mid; yhi = ym; }
        else { lo = mid; ylo = ym; }
        if (hi - lo < 1e-13) break;
    }
    return hi;
}

/* One RK4 step of length tau from the substep's start, u [s] into the communication step,
   with the bank flown at the stages' instants (flight.py EntryFlight._rk4). */
static void rk4_from(const ModelState *p, const double *x, double sigma, double tau,
                     const double *k1, const BankProfile *prof, double u, double *out) {
    rk4_step(x, bank_at(prof, sigma, u + 0.5 * tau), bank_at(prof, sigma, u + tau), tau, &p->c,
             k1, out);
}

/* Newton on the RK4 step length tau so that component idx reaches level. */
static double refine(const ModelState *p, const double *x, const double *k1, double sigma, int idx,
                     double level, double tau, const BankProfile *prof, double u) {
    double xt[6], rate[6], dtau;
    int i;
    for (i = 0; i < 8; i++) {
        rk4_from(p, x, sigma, tau, k1, prof, u, xt);
        derivatives(xt, bank_at(prof, sigma, u + tau), &p->c, rate);
        if (rate[idx] == 0.0) break;
        dtau = -(xt[idx] - level) / rate[idx];
        tau += dtau;
        if (fabs(dtau) < 1e-10) break;
    }
    return tau > 0.0 ? tau : 0.0;
}

/* Earliest event inside the substep [t, t + h]: returns its code (0: none) and tau. */
static int first_event(const ModelState *p, const double *x, const double *k1, const double *x_new,
                       double sigma, double h, const BankProfile *prof, double u,
                       double *tau_out) {
    double k_new[6], y0, y1, s, tau, best_tau = 0.0;
    int e, idx, dir, have_k_new = 0, best = 0;
    for (e = 0; e < 3; e++) {
        idx = p->ev_idx[e];
        dir = p->ev_dir[e];
        y0 = dir * (x[idx] - p->ev_level[e]);
        y1 = dir * (x_new[idx] - p->ev_level[e]);
        if (!(y0 < 0.0 && 0.0 <= y1)) continue;
        if (!have_k_new) {
            derivatives(x_new, bank_at(prof, sigma, u + h), &p->c, k_new);
            have_k_new = 1;
        }
        s = hermite_root(y0, dir * k1[idx], y1, dir * k_new[idx], h);
        tau = refine(p, x, k1, sigma, idx, p->ev_level[e], s * h, prof, u);
        if (!best || tau < best_tau) { best = e + 1; best_tau = tau; }
    }
    *tau_out = best_tau;
    return best;
}

/* h times the integral from 0 to s of the cubic Hermite interpolant (y0, d0)-(y1, d1), the
   slopes d0, d1 already times h (flight.py _accumulate's integral(s)) */
static double integral_hermite(double s, double h, double y0, double d0, double y1,
                               double d1) {
    double s2 = s * s, s3 = s2 * s, s4 = s2 * s2;
    return h * ((0.5 * s4 - s3 + s) * y0 + (0.25 * s4 - 2.0 * s3 / 3.0 + 0.5 * s2) * d0
                + (s3 - 0.5 * s4) * y1 + (0.25 * s4 - s3 / 3.0) * d1);
}

/* Drag and its rate at a state (plant/dynamics.py aerodynamics, drag_rate_at). */
static double drag_at(const ModelState *p, const double *x, double *rate) {
    double r = x[X_R], vel = x[X_V], sg = sin(x[X_GAMMA]);
    double rho = p->c.rho0 * exp(-(r - p->c.r0) / p->c.hs);
    double drag = p->c.k_drag * (rho * vel * vel), g = p->c.mu / (r * r);
    *rate = drag * (-vel * sg / p->c.hs + 2.0 * (-drag - g * sg) / vel);
    return drag;
}

/* The integrating accelerometer (plant/flight.py EntryFlight._accumulate): add the drag
   integral over the substep [t, t + h] to the current window, completing every window that
   ends inside it. D over the substep is the cubic Hermite interpolant of D and D' at its
   ends, integrated from 0 to s h exactly; window ends are t0 + j P from the integer j. */
static void accumulate(ModelState *p, double t, double h, const double *x0, const double *x1) {
    double y0, y1, d0, d1, f_lo = 0.0;
    y0 = drag_at(p, x0, &d0);
    y1 = drag_at(p, x1, &d1);
    d0 = h * d0;
    d1 = h * d1;
    for (;;) {
        double s = (p->avg_t0 + p->avg_j * p->avg_period - t) / h, f;
        if (s > 1.0 + 1e-9) {
            p->avg_integral += integral_hermite(1.0, h, y0, d0, y1, d1) - f_lo;
            return;
        }
        if (s > 1.0) s = 1.0;
        f = integral_hermite(s, h, y0, d0, y1, d1);
        p->avg_integral += f - f_lo;
        p->avg_mean = p->avg_integral / p->avg_period;
        p->avg_j += 1.0;
        p->avg_integral = 0.0;
        f_lo = f;
        if (s >= 1.0) return;
    }
}

/* The actuator's state (and bank_flown) u [s] into the communication step
   (flight.py EntryFlight._end_bank). */
static void end_bank(ModelState *p, double sigma, const BankProfile *prof, double u) {
    double angle;
    if (!prof) { p->bank_flown = wrap_angle(sigma); return; }
    angle = profile_state(prof, u, &p->act_rate);
    p->act_angle = wrap_angle(angle);
    p->bank_flown = p->act_angle;
}

static void advance(Instance *inst, double t_end, double sigma) {
    ModelState *p = &inst->state;
    double span, h, t0, u, k1[6], x[6], x_new[6], tau;
    BankProfile profile, *prof = NULL;
    int n, i, hit;
    if (inst->integer[VR_FLIGHT_END]) return;
    span = t_end - p->t;
    if (span <= 0.0) return;
    n = (int)ceil(span / p->max_step - 1e-9);
    if (n < 1) n = 1;
    h = span / n;
    t0 = p->t;
    memcpy(x, p->x, sizeof x);
    if (p->act_on) {
        if (!p->started) { /* at rest on the first command */
            p->act_angle = wrap_angle(sigma);
            p->act_rate = 0.0;
        }
        bank_profile(&profile, p->act_angle, p->act_rate, sigma, p->act_rate_limit,
                     p->act_acc_limit);
        prof = &profile;
    }
    p->started = 1;
    for (i = 0; i < n; i++) {
        u = i * h;
        derivatives(x, bank_at(prof, sigma, u), &p->c, k1);
        rk4_from(p, x, sigma, h, k1, prof, u, x_new);
        hit = first_event(p, x, k1, x_new, sigma, h, prof, u, &tau);
        if (hit) {
            if (tau > 0.0) rk4_from(p, x, sigma, tau, k1, prof, u, p->x);
            else memcpy(p->x, x, sizeof x);
            if (p->averaging && tau > 0.0) accumulate(p, t0 + i * h, tau, x, p->x);
            p->t = (t0 + i * h) + tau;
            inst->integer[VR_FLIGHT_END] = hit;
            end_bank(p, sigma, prof, u + tau);
            return;
        }
        if (p->averaging) accumulate(p, t0 + i * h, h, x, x_new);
        memcpy(x, x_new, sizeof x);
    }
    memcpy(p->x, x, sizeof x);
    p->t = t_end;
    end_bank(p, sigma, prof, span);
}

static void publish(Instance *inst) {
    ModelState *p = &inst->state;
    double *v = inst->real, *x = p->x;
    double r = x[X_R], vel = x[X_V], gamma = x[X_GAMMA];
    double rho = p->c.rho0 * exp(-(r - p->c.r0) / p->c.hs);
    double q = rho * vel * vel, drag = p->c.k_drag * q, lift = p->c.k_lift * q;
    double g = p->c.mu / (r * r), sg = sin(gamma);
    double ct = cos(x[X_THETA]);
    double pt[3] = {ct * cos(x[X_PHI]), ct * sin(x[X_PHI]), sin(x[X_THETA])};
    double d1 = pt[0] * p->e1[0] + pt[1] * p->e1[1] + pt[2] * p->e1[2];
    double d2 = pt[0] * p->e2[0] + pt[1] * p->e2[1] + pt[2] * p->e2[2];
    double dn = pt[0] * p->n[0] + pt[1] * p->n[1] + pt[2] * p->n[2];
    if (dn > 1.0) dn = 1.0;
    if (dn < -1.0) dn = -1.0;
    v[VR_T_STATE] = p->t;
    v[VR_R] = r;
    v[VR_ALTITUDE] = r - v[VR_PLANET_RADIUS];
    v[VR_LONGITUDE] = x[X_PHI];
    v[VR_LATITUDE] = x[X_THETA];
    v[VR_SPEED] = vel;
    v[VR_GAMMA] = gamma;
    v[VR_CHI] = x[X_CHI];
    v[VR_DOWNRANGE] = p->frame_radius * atan2(d2, d1);
    v[VR_CROSSRANGE] = p->frame_radius * asin(dn);
    v[VR_DENSITY] = rho;
    if (p->averaging) { /* L / D = k_lift / k_drag at every instant, so also on average */
        v[VR_DRAG_ACC] = p->avg_mean;
        v[VR_LIFT_ACC] = p->avg_mean * (p->c.k_lift / p->c.k_drag);
    } else {
        v[VR_DRAG_ACC] = drag;
        v[VR_LIFT_ACC] = lift;
    }
    v[VR_GRAVITY] = g;
    v[VR_DRAG_ACC_RATE] = drag * (-vel * sg / p->c.hs + 2.0 * (-drag - g * sg) / vel);
    /* Model Exchange has no actuator (refused): the bank flown is the input itself */
    v[VR_BANK_ANGLE_FLOWN] = inst->me ? wrap_angle(v[VR_BANK_CMD_DEG] * (PI / 180.0))
                                      : p->bank_flown;
}

/* The Model Exchange locals at the state: der(x) with the bank input held, the event
   indicators (positive in flight; each falls through 0 at its event). */
static void publish_locals(Instance *inst) {
    double dx[6], z[3];
    int i;
    model_derivatives(inst, dx);
    model_event_indicators(inst, z);
    for (i = 0; i < 6; i++) inst->real[DERIVATIVE_VRS[i]] = dx[i];
    for (i = 0; i < 3; i++) inst->real[INDICATOR_VRS[i]] = z[i];
}

/* Every non-physical parameter value, logged; returns the number of problems. */
static int check_parameters(Instance *inst) {
    static const int positive[] = {VR_PLANET_RADIUS, VR_MU, VR_DENSITY_SURFACE, VR_SCALE_HEIGHT,
                                   VR_MASS, VR_REFERENCE_AREA, VR_BALLISTIC_COEFFICIENT,
                                   VR_MASS_FACTOR, VR_DENSITY_FACTOR, VR_CD_FACTOR,
                                   VR_INITIAL_VELOCITY, VR_TRIGGER_VELOCITY, VR_MAX_STEP};
    const double *v = inst->real;
    int i, bad = 0;
    for (i = 0; i < N_PARAMETERS; i++) {
        if (!isfinite(v[i])) {
            log_message(inst, ST_ERROR, "invalid parameter %s = %g: must be finite",
                  VAR_NAMES[i], v[i]);
            bad++;
        }
    }
    if (bad) return bad;
    for (i = 0; i < (int)(sizeof positive / sizeof positive[0]); i++) {
        if (v[positive[i]] <= 0.0) {
            log_message(inst, ST_ERROR, "invalid parameter %s = %g: must be > 0",
                  VAR_NAMES[positive[i]], v[positive[i]]);
            bad++;
        }
    }
    if (v[VR_LIFT_TO_DRAG] < 0.0 || v[VR_CL_FACTOR] < 0.0) {
        log_message(inst, ST_ERROR, "lift_to_drag and cl_factor must be >= 0");
        bad++;
    }
    if (!(fabs(v[VR_INITIAL_FLIGHT_PATH_ANGLE]) < PI / 2) || !(fabs(v[VR_INITIAL_LATITUDE]) < PI / 2)) {
        log_message(inst, ST_ERROR, "initial_flight_path_angle and initial_latitude must lie in (-pi/2, pi/2) rad");
        bad++;
    }
    if (v[VR_INITIAL_ALTITUDE] <= 0.0) {
        log_message(inst, ST_ERROR, "invalid parameter initial_altitude = %g: must be > 0",
              v[VR_INITIAL_ALTITUDE]);
        bad++;
    }
    if (v[VR_TRIGGER_VELOCITY] >= v[VR_INITIAL_VELOCITY]) {
        log_message(inst, ST_ERROR, "invalid parameter trigger_velocity = %g: must be below initial_velocity = %g",
              v[VR_TRIGGER_VELOCITY], v[VR_INITIAL_VELOCITY]);
        bad++;
    }
    for (i = 0; i < 2; i++) { /* actuator.py limits_problems */
        int vr = i ? VR_BANK_ACCELERATION_LIMIT : VR_BANK_RATE_LIMIT;
        if (v[vr] < 0.0) {
            log_message(inst, ST_ERROR, "invalid parameter %s = %g: must be a finite number "
                        ">= 0 (0: no limit)", VAR_NAMES[vr], v[vr]);
            bad++;
        }
    }
    if (v[VR_ACCEL_AVERAGE_PERIOD] < 0.0) {
        log_message(inst, ST_ERROR, "invalid parameter accel_average_period = %g: must be >= 0",
              v[VR_ACCEL_AVERAGE_PERIOD]);
        bad++;
    }
    if (v[VR_SKIP_OUT_ALTITUDE] <= v[VR_INITIAL_ALTITUDE]) {
        log_message(inst, ST_ERROR, "invalid parameter skip_out_altitude = %g: must be above initial_altitude = %g",
              v[VR_SKIP_OUT_ALTITUDE], v[VR_INITIAL_ALTITUDE]);
        bad++;
    }
    return bad;
}

static void start_flight(Instance *inst) {
    ModelState *p = &inst->state;
    const double *v = inst->real;
    double nominal_cd = v[VR_MASS] / (v[VR_BALLISTIC_COEFFICIENT] * v[VR_REFERENCE_AREA]);
    double cd = nominal_cd * v[VR_CD_FACTOR];
    double cl = v[VR_LIFT_TO_DRAG] * nominal_cd * v[VR_CL_FACTOR];
    double m = v[VR_MASS] * v[VR_MASS_FACTOR];
    double lon0 = v[VR_INITIAL_LONGITUDE], lat0 = v[VR_INITIAL_LATITUDE];
    double head0 = v[VR_INITIAL_HEADING];
    double cp = cos(lon0), sp = sin(lon0), ct = cos(lat0), st = sin(lat0);
    double ch = cos(head0), sh = sin(head0);
    double east[3] = {-sp, cp, 0.0}, north[3] = {-st * cp, -st * sp, ct};
    double *a = p->e1, *b = p->e2;
    int i;
    p->c.r0 = v[VR_PLANET_RADIUS];
    p->c.mu = v[VR_MU];
    p->c.rho0 = v[VR_DENSITY_SURFACE] * v[VR_DENSITY_FACTOR];
    p->c.hs = v[VR_SCALE_HEIGHT];
    p->c.k_drag = v[VR_REFERENCE_AREA] * cd / (2.0 * m);
    p->c.k_lift = v[VR_REFERENCE_AREA] * cl / (2.0 * m);
    p->max_step = v[VR_MAX_STEP];
    a[0] = ct * cp; a[1] = ct * sp; a[2] = st;
    for (i = 0; i < 3; i++) b[i] = ch * north[i] + sh * east[i];
    p->n[0] = a[1] * b[2] - a[2] * b[1];
    p->n[1] = a[2] * b[0] - a[0] * b[2];
    p->n[2] = a[0] * b[1] - a[1] * b[0];
    p->frame_radius = v[VR_PLANET_RADIUS];
    p->t = inst->start_time;
    p->x[X_R] = v[VR_PLANET_RADIUS] + v[VR_INITIAL_ALTITUDE];
    p->x[X_PHI] = lon0;
    p->x[X_THETA] = lat0;
    p->x[X_V] = v[VR_INITIAL_VELOCITY];
    p->x[X_GAMMA] = v[VR_INITIAL_FLIGHT_PATH_ANGLE];
    p->x[X_CHI] = head0;
    p->ev_idx[0] = X_V; p->ev_level[0] = v[VR_TRIGGER_VELOCITY]; p->ev_dir[0] = -1;
    p->ev_idx[1] = X_R; p->ev_level[1] = v[VR_PLANET_RADIUS]; p->ev_dir[1] = -1;
    p->ev_idx[2] = X_R; p->ev_level[2] = v[VR_PLANET_RADIUS] + v[VR_SKIP_OUT_ALTITUDE];
    p->ev_dir[2] = +1;
    inst->integer[VR_FLIGHT_END] = 0;
    p->averaging = v[VR_ACCEL_AVERAGE_PERIOD] > 0.0 && !inst->me;
    if (p->averaging) {
        double unused;
        p->avg_period = v[VR_ACCEL_AVERAGE_PERIOD];
        p->avg_t0 = p->t;
        p->avg_j = 1.0;
        p->avg_integral = 0.0;
        p->avg_mean = drag_at(p, p->x, &unused);
    }
    p->act_rate_limit = v[VR_BANK_RATE_LIMIT];
    p->act_acc_limit = v[VR_BANK_ACCELERATION_LIMIT];
    p->act_on = !inst->me && (p->act_rate_limit > 0.0 || p->act_acc_limit > 0.0);
    p->started = 0;
    p->act_angle = p->act_rate = 0.0;
    p->bank_flown = 0.0; /* the (finite) input, until the first step */
    if (isfinite(v[VR_BANK_CMD_DEG])) p->bank_flown = wrap_angle(v[VR_BANK_CMD_DEG] * (PI / 180.0));
    publish(inst);
    publish_locals(inst);
}

/* ---- the model interface (glue.h) ---------------------------------------------------- */

int model_instantiate(Instance *inst) { model_reset(inst); return 0; }

void model_free(Instance *inst) { (void)inst; }

void model_reset(Instance *inst) {
    memset(&inst->state, 0, sizeof inst->state);
    inst->integer[VR_FLIGHT_END] = 0;
}

/* Outputs are "calculated" initial unknowns: in initialization mode they describe the entry
   state of the parameters set so far (a master may propagate them before
   fmi2ExitInitializationMode, as libcosim does). */
void model_initial_outputs(Instance *inst) {
    LogSink sink = inst->sink;
    inst->sink = NULL; /* quiet: the parameters may not be complete yet */
    if (check_parameters(inst) == 0) start_flight(inst);
    inst->sink = sink;
}

int model_exit_initialization(Instance *inst) {
    int bad = check_parameters(inst);
    if (!bad && inst->me && inst->real[VR_ACCEL_AVERAGE_PERIOD] > 0.0) {
        /* the window means are sampled: no continuous-time equivalent */
        log_message(inst, ST_ERROR, "invalid parameter accel_average_period = %g: the "
                    "integrating accelerometer is co-simulation only (Model Exchange needs 0)",
                    inst->real[VR_ACCEL_AVERAGE_PERIOD]);
        bad = 1;
    }
    if (!bad && inst->me) {
        int k;
        for (k = 0; k < 2; k++) {
            int vr = k ? VR_BANK_ACCELERATION_LIMIT : VR_BANK_RATE_LIMIT;
            if (inst->real[vr] > 0.0) {
                /* the profile is built per communication step from the held command */
                log_message(inst, ST_ERROR, "invalid parameter %s = %g: the bank actuator is "
                            "co-simulation only (Model Exchange needs 0)", VAR_NAMES[vr],
                            inst->real[vr]);
                bad++;
            }
        }
    }
    if (bad) {
        snprintf(inst->error, sizeof inst->error, "%d invalid parameter%s (see the log)", bad,
                 bad == 1 ? "" : "s");
        return -1;
    }
    start_flight(inst);
    return 0;
}

/* No direct feedthrough in co-simulation; in Model Exchange the outputs at the time and
   states the importer set. */
void model_update(Instance *inst) {
    if (!inst->me) { /* before the first step the bank flown is the input (flight.py hold_bank) */
        ModelState *p = &inst->state;
        if (!p->started && isfinite(inst->real[VR_BANK_CMD_DEG])) { /* else do_step says */
            p->bank_flown = wrap_angle(inst->real[VR_BANK_CMD_DEG] * (PI / 180.0));
            inst->real[VR_BANK_ANGLE_FLOWN] = p->bank_flown;
        }
        return;
    }
    inst->state.t = inst->time;
    publish(inst);
    publish_locals(inst);
}

int model_do_step(Instance *inst, double t, double h) {
    double deg = inst->real[VR_BANK_CMD_DEG];
    char a[40], b[40], c[40];
    int i;
    if (!isfinite(deg)) {
        log_message(inst, ST_ERROR, "non-finite input at t = %s s: bank_cmd_deg = %s",
                    py_repr(t, a, sizeof a), py_repr(deg, b, sizeof b));
        return ST_DISCARD;
    }
    if (!inst->integer[VR_FLIGHT_END]) {
        double substeps = ceil((t + h - inst->state.t) / inst->state.max_step - 1e-9);
        if (!(substeps <= MAX_SUBSTEPS)) {
            log_message(inst, ST_ERROR, "communication step h = %s s at t = %s s would take "
                        "%.3g RK4 substeps of max_step = %s s (at most %g per step): use a "
                        "shorter step or a longer max_step", py_repr(h, a, sizeof a),
                        py_repr(t, b, sizeof b), substeps,
                        py_repr(inst->state.max_step, c, sizeof c), MAX_SUBSTEPS);
            return ST_DISCARD;
        }
    }
    advance(inst, t + h, deg * (PI / 180.0));
    publish(inst);
    publish_locals(inst);
    for (i = 0; i < 6; i++) {
        if (!isfinite(inst->state.x[i])) {
            snprintf(inst->error, sizeof inst->error, "the state became non-finite in the step "
                     "from t = %s s (parameters or input outside the model's range)",
                     py_repr(t, a, sizeof a));
            log_message(inst, ST_ERROR, "%s", inst->error);
            return ST_ERROR;
        }
    }
    return ST_OK;
}

void model_explain_outputs(Instance *inst, const char *fn, const char *out) {
    char a[40], xs[400] = "";
    size_t len;
    int i;
    for (i = 0; i < N_STATES; i++) {
        len = strlen(xs);
        snprintf(xs + len, sizeof xs - len, "%s%s = %s", i ? ", " : "", VAR_NAMES[STATE_VRS[i]],
                 py_repr(inst->state.x[i], a, sizeof a));
    }
    log_message(inst, ST_ERROR, "%s: non-finite output at t = %s s: %s (at the state %s; "
                "bank_cmd_deg = %s): parameters or state outside the model's range", fn,
                py_repr(inst->time, a, sizeof a), out, xs,
                py_repr(inst->real[VR_BANK_CMD_DEG], a + 20, 20));
}

/* ---- Model Exchange: the same dynamics as the RK4 above, for the importer's solver ---- */

void model_get_states(const Instance *inst, double *x) { memcpy(x, inst->state.x, 6 * sizeof *x); }

void model_set_states(Instance *inst, const double *x) { memcpy(inst->state.x, x, 6 * sizeof *x); }

void model_derivatives(Instance *inst, double *dx) {
    derivatives(inst->state.x, inst->real[VR_BANK_CMD_DEG] * (PI / 180.0), &inst->state.c, dx);
}

void model_event_indicators(Instance *inst, double *z) {
    const ModelState *p = &inst->state;
    int e;
    for (e = 0; e < 3; e++) z[e] = -p->ev_dir[e] * (p->x[p->ev_idx[e]] - p->ev_level[e]);
}

/* An event: the first indicator at or below 0 ends the flight (flight_end, the discrete
   state, says which: 1 trigger, 2 impact, 3 skip-out) and the simulation. */
int model_event_update(Instance *inst, int *terminate) {
    double z[3];
    int e;
    if (inst->integer[VR_FLIGHT_END]) { *terminate = 1; return ST_OK; }
    model_event_indicators(inst, z);
    for (e = 0; e < 3; e++) {
        if (z[e] <= 0.0) {
            inst->integer[VR_FLIGHT_END] = e + 1;
            *terminate = 1;
            break;
        }
    }
    return ST_OK;
}
