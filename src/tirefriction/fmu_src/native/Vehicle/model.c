/* Longitudinal two-axle car with pitch and heave (tirefriction.models.vehicle, same formulas, same
 * order of the sums):
 *   m*dv/dt = sum F_i - f_roll*m*g*sgn(v) - c_air*v*|v|,   heave and pitch linear on four spring/damper
 *   units, forced by the pitch moment -h_cg*(sum F_i - rolling resistance) of the road forces.
 * For held tire forces v and x follow in closed form (Riccati), heave and pitch by the matrix
 * exponential, split where the car stops; a car at rest is held if every wheel is locked
 * (|omega_i| <= REST_SPEED), else while |sum F_i| <= f_roll*m*g.
 * a_x: the mean acceleration over the last step (at the start, the one the inputs give).
 * State: x, v, heave, pitch, heave_rate, pitch_rate.  Work: the propagators of the last step size. */
#include <math.h>
#include <string.h>
#include <stdio.h>

#include "config.h"
#include "model.h"
#include "numerics.h"

#define P(name) values[VR_##name]
#define KEYS 7 /* h and the parameters the propagators depend on */

enum { X, V, HEAVE, PITCH, HEAVE_RATE, PITCH_RATE, STATES };

size_t model_state_size(const double *values) {
    (void)values;
    return STATES;
}

size_t model_work_size(const double *values) {
    (void)values;
    return KEYS + 32;
}

size_t model_state_used(const double *values, const double *state) {
    (void)values, (void)state;
    return STATES;
}

void model_initial_state(const double *values, double *state) {
    memset(state, 0, STATES * sizeof(double));
    state[V] = P(v0);
}

int model_cross_check(const double *values, char *message, size_t size) {
    char a[32], l[32];
    if (P(a) < P(wheelbase)) return 0;
    snprintf(message, size, "a = %s must be < wheelbase = %s (the CG between the axles)", format_number(P(a), a),
             format_number(P(wheelbase), l));
    return 1;
}

static double force_sum(const double *values) { return ((P(F_FL) + P(F_FR)) + P(F_RL)) + P(F_RR); }

/* a car at v = 0 is held: every wheel locked (|omega_i| <= REST_SPEED), or the tire forces within the
 * rolling resistance (tirefriction.models.vehicle.held_at_rest) */
static int held_at_rest(const double *values, double v, double total) {
    int locked = fabs(P(omega_FL)) <= REST_SPEED && fabs(P(omega_FR)) <= REST_SPEED &&
                 fabs(P(omega_RL)) <= REST_SPEED && fabs(P(omega_RR)) <= REST_SPEED;
    return v == 0.0 && (locked || fabs(total) <= P(f_roll) * P(m) * P(g));
}

/* A of d/dt [heave, pitch, heave_rate, pitch_rate] = A*y + forcing (row major 4 x 4) */
static void body_matrix(const double *values, double A[16]) {
    double m = P(m), I = P(I_pitch), k = P(k), d = P(d), a = P(a), b = P(wheelbase) - P(a);
    double K[4] = {4 * k, 2 * k * (b - a), 2 * k * (b - a), 2 * k * (a * a + b * b)};
    double D[4] = {4 * d, 2 * d * (b - a), 2 * d * (b - a), 2 * d * (a * a + b * b)};
    double rows[16] = {0.0,       0.0,       1.0,       0.0,       0.0,       0.0,       0.0,       1.0,
                       -K[0] / m, -K[1] / m, -D[0] / m, -D[1] / m, -K[2] / I, -K[3] / I, -D[2] / I, -D[3] / I};
    memcpy(A, rows, sizeof rows);
}

/* E = exp(A*h) and G = integral_0^h exp(A*s) ds from the exponential of [[A*h, I*h], [0, 0]] */
static void propagators(const double *values, double h, double *E, double *G) {
    double A[16], augmented[64], exponential[64];
    body_matrix(values, A);
    memset(augmented, 0, sizeof augmented);
    for (int i = 0; i < 4; i++) {
        for (int j = 0; j < 4; j++) augmented[i * 8 + j] = A[i * 4 + j] * h;
        augmented[i * 8 + 4 + i] = h;
    }
    matrix_exponential(augmented, 8, exponential);
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            E[i * 4 + j] = exponential[i * 8 + j];
            G[i * 4 + j] = exponential[i * 8 + 4 + j];
        }
}

/* the propagators of a full step h, kept in work while h and the parameters stay */
static void cached_propagators(const double *values, double *work, double h, double **E, double **G) {
    double keys[KEYS] = {h, P(m), P(I_pitch), P(k), P(d), P(a), P(wheelbase)};
    if (memcmp(keys, work, sizeof keys) != 0) {
        propagators(values, h, work + KEYS, work + KEYS + 16);
        memcpy(work, keys, sizeof keys);
    }
    *E = work + KEYS;
    *G = work + KEYS + 16;
}

/* v(t) and the distance of dv/dt = B - c*v*v from v >= 0 while v stays > 0 (tirefriction.models.vehicle._riccati) */
static void riccati(double v, double B, double c, double t, double *v_end, double *distance) {
    double s, kt, T;
    if (c == 0.0) {
        *v_end = v + B * t;
        *distance = v * t + 0.5 * B * t * t;
        return;
    }
    if (B == 0.0) {
        *v_end = v / (1.0 + c * v * t);
        *distance = log1p(c * v * t) / c;
        return;
    }
    s = sqrt(fabs(B) / c);
    kt = sqrt(fabs(B) * c) * t;
    if (B > 0.0) {
        T = tanh(kt);
        *v_end = s * (v + s * T) / (s + v * T);
        if (kt > 20.0) { /* log(cosh(kt) + v/s*sinh(kt)) without overflow */
            double ratio = v / s;
            *distance = (kt + log(0.5 * (1.0 + ratio)) + log1p(exp(-2.0 * kt) * (1.0 - ratio) / (1.0 + ratio))) / c;
        } else {
            double half = sinh(0.5 * kt);
            *distance = log1p(2.0 * half * half + v / s * sinh(kt)) / c;
        }
    } else {
        double half = sin(0.5 * kt);
        T = tan(kt);
        *v_end = s * (v - s * T) / (s + v * T);
        *distance = log1p(v / s * sin(kt) - 2.0 * half * half) / c;
    }
}

static double stop_time(double v, double B, double c) {
    return c == 0.0 ? -v / B : atan(v / sqrt(-B / c)) / sqrt(-B * c);
}

static void propagate_body(const double *values, double *state, const double *E, const double *G, double road) {
    double y[4], pitching = -P(h_cg) * road / P(I_pitch);
    for (int i = 0; i < 4; i++) {
        double sum = 0.0;
        for (int j = 0; j < 4; j++) sum += E[i * 4 + j] * state[HEAVE + j];
        y[i] = sum + G[i * 4 + 3] * pitching;
    }
    memcpy(state + HEAVE, y, sizeof y);
}

const char *model_step(double *values, double *state, double *work, double t, double h) {
    double total = force_sum(values), rolling = P(f_roll) * P(m) * P(g), c = P(c_air) / P(m), left = h;
    double v_start = state[V];
    while (left > 0.0) {
        double direction, road, B, speed = fabs(state[V]), duration = left, v_end, distance, *E, *G, e[16], g[16];
        int stopped = 0;
        if (state[V] == 0.0) {
            if (held_at_rest(values, 0.0, total)) { /* held: the body moves alone */
                duration = left;
                road = 0.0;
                v_end = distance = 0.0;
                goto body;
            }
            direction = copysign(1.0, total);
        } else {
            direction = copysign(1.0, state[V]);
        }
        road = total - direction * rolling;
        B = direction * road / P(m);
        if (B < 0.0 && speed > 0.0) {
            double stop = stop_time(speed, B, c);
            if (stop < left) {
                duration = stop;
                stopped = 1;
            }
        }
        riccati(speed, B, c, duration, &v_end, &distance);
        v_end = stopped ? 0.0 : direction * fmax(v_end, 0.0);
        distance *= direction;
    body:
        if (duration == h) {
            cached_propagators(values, work, h, &E, &G);
        } else {
            propagators(values, duration, e, g);
            E = e;
            G = g;
        }
        propagate_body(values, state, E, G, road);
        state[X] += distance;
        state[V] = v_end;
        left = (duration == left) ? 0.0 : left - duration;
    }
    if (h >= 1e-9) { /* the step mean; below 1 ns the difference quotient loses its digits */
        model_outputs(values, state, work, t + h);
        values[VR_a_x] = (state[V] - v_start) / h;
    } else {
        double a_start, end[STATES];
        memcpy(end, state, sizeof end);
        state[V] = v_start; /* the acceleration at the start of the step */
        model_outputs(values, state, work, t);
        a_start = values[VR_a_x];
        memcpy(state, end, sizeof end);
        model_outputs(values, state, work, t + h);
        values[VR_a_x] = a_start;
    }
    return NULL;
}

void model_outputs(double *values, const double *state, double *work, double t) {
    double m = P(m), g = P(g), l = P(wheelbase), a = P(a), b = l - a, total = force_sum(values);
    double front = m * g * b / (2.0 * l) + P(k) * (-state[HEAVE] + a * state[PITCH]) +
                   P(d) * (-state[HEAVE_RATE] + a * state[PITCH_RATE]);
    double rear = m * g * a / (2.0 * l) + P(k) * (-state[HEAVE] - b * state[PITCH]) +
                  P(d) * (-state[HEAVE_RATE] - b * state[PITCH_RATE]);
    (void)work, (void)t;
    values[VR_x] = state[X];
    values[VR_v] = state[V];
    if (held_at_rest(values, state[V], total)) {
        values[VR_a_x] = 0.0;
    } else {
        double direction = copysign(1.0, state[V] != 0.0 ? state[V] : total);
        values[VR_a_x] = (total - direction * P(f_roll) * m * g - P(c_air) * state[V] * fabs(state[V])) / m;
    }
    values[VR_pitch] = state[PITCH];
    values[VR_heave] = state[HEAVE];
    values[VR_Fn_FL] = values[VR_Fn_FR] = fmax(front, 0.0);
    values[VR_Fn_RL] = values[VR_Fn_RR] = fmax(rear, 0.0);
}
