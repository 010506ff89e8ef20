/* Rule-based ABS for four wheels with a hydraulic modulator per wheel (tirefriction.models.abs_control,
 * same rules and formulas): every T_s the period means of omega and v decide each wheel's phase
 * (build, hold, release) for the next period; the brake torque follows the phase's target as a
 * first-order lag with rate limits, solved exactly.
 * The sample instants are origin + k*T_s, origin the time of the first step.
 * State: phase[4], torque[4], angle[4], distance, elapsed, previous[4], sample, origin, started,
 * period (the T_s the instants are laid with; a change of T_s lays them anew from the last instant). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "config.h"
#include "model.h"

#define P(name) values[VR_##name]
#define WHEELS 4
#define MAX_PERIODS 10000.0  /* sample periods in one step; beyond, the step is refused */

enum { BUILD, HOLD, RELEASE };
enum { PHASE = 0, TORQUE = 4, ANGLE = 8, DISTANCE = 12, ELAPSED = 13, PREVIOUS = 14, SAMPLE = 18, ORIGIN = 19,
       STARTED = 20, PERIOD = 21, STATES = 22 };

static const int OMEGA[WHEELS] = {VR_omega_FL, VR_omega_FR, VR_omega_RL, VR_omega_RR};
static const int TORQUE_OUT[WHEELS] = {VR_T_FL, VR_T_FR, VR_T_RL, VR_T_RR};
static const int PHASE_OUT[WHEELS] = {VR_phase_FL, VR_phase_FR, VR_phase_RL, VR_phase_RR};

size_t model_state_size(const double *values) { (void)values; return STATES; }

size_t model_work_size(const double *values) { (void)values; return 0; }

size_t model_state_used(const double *values, const double *state) { (void)values, (void)state; return STATES; }

void model_initial_state(const double *values, double *state) {
    (void)values;
    memset(state, 0, STATES * sizeof(double));  /* build, no torque, no measurement */
}

int model_cross_check(const double *values, char *message, size_t size) {
    char reapply[32], release[32];
    if (P(slip_reapply) <= P(slip_release)) return 0;
    snprintf(message, size, "slip_reapply = %s must be <= slip_release = %s", format_number(P(slip_reapply), reapply),
             format_number(P(slip_release), release));
    return 1;
}

/* A restored state: phases 0, 1 or 2, a whole sample count, a period > 0 once started, finite values */
int model_state_valid(const double *values, const double *state) {
    (void)values;
    if (!all_finite(state, STATES) || state[SAMPLE] < 0.0 || state[SAMPLE] != floor(state[SAMPLE])
        || !(state[STARTED] == 0.0 || state[STARTED] == 1.0)
        || !(state[STARTED] == 1.0 ? state[PERIOD] > 0.0 : state[PERIOD] == 0.0))
        return 0;
    for (int i = 0; i < WHEELS; i++)
        if (!(state[PHASE + i] == BUILD || state[PHASE + i] == HOLD || state[PHASE + i] == RELEASE)) return 0;
    return 1;
}

/* T after t of dT/dt = clip((target - T)/tau, -rate_release, rate_build) */
static double modulate(const double *values, double T, double target, double t) {
    double error = target - T, rate, limited;
    if (error == 0.0 || t <= 0.0) return T;
    rate = error > 0.0 ? P(rate_build) : P(rate_release);
    limited = fabs(error) - P(tau) * rate;  /* the part of the error closed at the rate limit */
    if (limited > 0.0) {
        double t_limited = limited / rate;
        if (t < t_limited) return T + copysign(rate * t, error);
        T = target - copysign(P(tau) * rate, error);
        t -= t_limited;
    }
    return P(tau) > 0.0 ? target - (target - T) * exp(-t / P(tau)) : target;
}

static int next_phase(const double *values, int phase, double slip, double acceleration) {
    if (phase != RELEASE && slip > P(slip_release)) return RELEASE;
    if (phase == BUILD) return acceleration < -P(decel_hold) ? HOLD : BUILD;
    if (phase == HOLD) return slip < P(slip_reapply) && acceleration > -P(decel_hold) ? BUILD : HOLD;
    return acceleration > 0.0 || slip < P(slip_reapply) ? HOLD : RELEASE;
}

/* at a sample instant: the period's means decide the phases of the next period */
static void decide(const double *values, double *state) {
    double period = state[ELAPSED], v_mean;
    if (!(period > 0.0)) {
        state[SAMPLE] += 1.0;
        return;
    }
    v_mean = state[DISTANCE] / period;
    for (int i = 0; i < WHEELS; i++) {
        double omega_mean = state[ANGLE + i] / period;
        if (v_mean < P(v_min)) {
            state[PHASE + i] = BUILD;
        } else {
            double slip = (v_mean - P(r) * omega_mean) / v_mean;
            double acceleration = state[SAMPLE] > 0.0 ? P(r) * (omega_mean - state[PREVIOUS + i]) / period : 0.0;
            state[PHASE + i] = next_phase(values, (int)state[PHASE + i], slip, acceleration);
        }
        state[PREVIOUS + i] = omega_mean;
        state[ANGLE + i] = 0.0;
    }
    state[DISTANCE] = state[ELAPSED] = 0.0;
    state[SAMPLE] += 1.0;
}

/* t within one sample period: the measurements accumulate, the modulators follow their targets */
static void advance(const double *values, double *state, double t) {
    for (int i = 0; i < WHEELS; i++) {
        double demand = i < 2 ? P(T_front) : P(T_rear), T = state[TORQUE + i];
        int phase = (int)state[PHASE + i];
        double target = phase == BUILD ? demand : phase == RELEASE ? 0.0 : T;
        state[TORQUE + i] = modulate(values, T, target, t);
        state[ANGLE + i] += values[OMEGA[i]] * t;
    }
    state[DISTANCE] += P(v) * t;
    state[ELAPSED] += t;
}

void model_outputs(double *values, const double *state, double *work, double t) {
    (void)work, (void)t;
    for (int i = 0; i < WHEELS; i++) {
        values[TORQUE_OUT[i]] = state[TORQUE + i];
        values[PHASE_OUT[i]] = state[PHASE + i];
    }
}

/* after a change of T_s before the step at t: the period under way ends T_s after the last sample
 * instant, or at t if that has passed; the instants go on every T_s from there */
static void reanchor(const double *values, double *state, double t) {
    double anchor = fmax(state[ORIGIN] + state[SAMPLE] * state[PERIOD], t - P(T_s));
    state[ORIGIN] = anchor - state[SAMPLE] * P(T_s);
    state[PERIOD] = P(T_s);
}

const char *model_step(double *values, double *state, double *work, double t, double h) {
    double end = t + h;
    long periods;
    if (!(h <= MAX_PERIODS * P(T_s))) return "the step spans more than 10000 sample periods T_s";
    if (state[STARTED] == 0.0) {
        state[ORIGIN] = t;
        state[STARTED] = 1.0;
        state[PERIOD] = P(T_s);
    } else if (state[PERIOD] != P(T_s)) {
        reanchor(values, state, t);
    }
    for (periods = 0;; periods++) {
        double instant = state[ORIGIN] + (state[SAMPLE] + 1.0) * P(T_s), piece;
        if (periods > MAX_PERIODS + 1) return "the sample instants of T_s cannot be told apart at this time";
        if (instant > end + 1e-9 * P(T_s)) {
            advance(values, state, end - t);
            break;
        }
        piece = fmax(fmin(instant, end) - t, 0.0);
        advance(values, state, piece);
        decide(values, state);
        t += piece;
        if (t >= end) break;
    }
    model_outputs(values, state, work, end);
    return NULL;
}
