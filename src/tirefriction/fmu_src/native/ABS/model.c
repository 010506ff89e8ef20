/* ABS for four wheels that releases each brake past the peak of its tire torque estimate, with a
 * hydraulic modulator per wheel (tirefriction.models.abs_control, same rules and formulas): every
 * T_s the period means of omega and v and the estimate M = T(t_prev) + J*alpha decide each wheel's
 * phase (build, hold, release) for the next period; the brake torque follows the phase's target as
 * a first-order lag with rate limits, solved exactly.
 * The sample instants are origin + k*T_s, origin the time of the first step.
 * State: phase[4], torque[4], angle[4], distance, elapsed, previous[4], sample, origin, started,
 * memory[4][6] (torque, slip, peak, peak_slip, passed, passed_slip of each wheel), period (the T_s
 * the instants are laid with; a change of T_s lays them anew from the last instant). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "config.h"
#include "model.h"

#define P(name) values[VR_##name]
#define WHEELS 4
#define MAX_PERIODS 10000.0 /* sample periods in one step; beyond, the step is refused */

enum { BUILD, HOLD, RELEASE };
enum {
    PHASE = 0,
    TORQUE = 4,
    ANGLE = 8,
    DISTANCE = 12,
    ELAPSED = 13,
    PREVIOUS = 14,
    SAMPLE = 18,
    ORIGIN = 19,
    STARTED = 20,
    MEMORY = 21,
    PERIOD = 45,
    STATES = 46
};
enum { M_TORQUE, M_SLIP, M_PEAK, M_PEAK_SLIP, M_PASSED, M_PASSED_SLIP, MEMORY_SIZE };

static const int OMEGA[WHEELS] = {VR_omega_FL, VR_omega_FR, VR_omega_RL, VR_omega_RR};
static const int TORQUE_OUT[WHEELS] = {VR_T_FL, VR_T_FR, VR_T_RL, VR_T_RR};
static const int PHASE_OUT[WHEELS] = {VR_phase_FL, VR_phase_FR, VR_phase_RL, VR_phase_RR};

size_t model_state_size(const double *values) {
    (void)values;
    return STATES;
}

size_t model_work_size(const double *values) {
    (void)values;
    return 0;
}

size_t model_state_used(const double *values, const double *state) {
    (void)values, (void)state;
    return STATES;
}

void model_initial_state(const double *values, double *state) {
    (void)values;
    memset(state, 0, STATES * sizeof(double)); /* build, no torque, no measurement */
}

/* A restored state: phases 0, 1 or 2, a whole sample count, a period > 0 once started, finite values */
int model_state_valid(const double *values, const double *state) {
    (void)values;
    if (!all_finite(state, STATES) || state[SAMPLE] < 0.0 || state[SAMPLE] != floor(state[SAMPLE]) ||
        !(state[STARTED] == 0.0 || state[STARTED] == 1.0) ||
        !(state[STARTED] == 1.0 ? state[PERIOD] > 0.0 : state[PERIOD] == 0.0))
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
    limited = fabs(error) - P(tau) * rate; /* the part of the error closed at the rate limit */
    if (limited > 0.0) {
        double t_limited = limited / rate;
        if (t < t_limited) return T + copysign(rate * t, error);
        T = target - copysign(P(tau) * rate, error);
        t -= t_limited;
    }
    return P(tau) > 0.0 ? target - (target - T) * exp(-t / P(tau)) : target;
}

/* one wheel's phase for the next period and its memory (decide_wheel) */
static int decide_wheel(const double *values, int phase, double *memory, double v_mean, double omega_mean,
                        double omega_before, double torque, int measured) {
    double slip, alpha, estimate, slip_c, peak, peak_slip, passed, passed_slip, fall;
    int past_peak, decelerating, following;
    if (v_mean < P(v_min) || v_mean <= 0.0) { /* off (no slip at rest) */
        memset(memory, 0, MEMORY_SIZE * sizeof(double));
        memory[M_TORQUE] = torque;
        return BUILD;
    }
    slip = (v_mean - P(r) * omega_mean) / v_mean;
    if (!measured) {
        memset(memory, 0, MEMORY_SIZE * sizeof(double));
        memory[M_TORQUE] = torque;
        memory[M_SLIP] = slip;
        return phase;
    }
    alpha = (omega_mean - omega_before) / P(T_s);
    estimate = memory[M_TORQUE] + P(J) * alpha;
    slip_c = 0.5 * (memory[M_SLIP] + slip);
    peak = memory[M_PEAK], peak_slip = memory[M_PEAK_SLIP], passed = memory[M_PASSED];
    passed_slip = memory[M_PASSED_SLIP];
    if (phase != RELEASE && alpha <= 0.0 && estimate > peak) { /* not while the wheel spins up */
        peak = estimate;
        peak_slip = slip_c;
    }
    fall = peak > 0.0 ? 1.0 - estimate / peak : 0.0;
    past_peak = slip_c > fmax(peak_slip, P(slip_min)) && slip > memory[M_SLIP] && fall > P(peak_drop) &&
                fall > P(peak_slope) * (slip_c - peak_slip);
    decelerating = P(r) * alpha < -P(decel_hold) && slip_c > P(slip_hold_min);
    if (phase != RELEASE && past_peak) { /* the next build phase seeks its own peak */
        following = RELEASE;
        passed = 1.0;
        peak = 0.0;
        passed_slip = peak_slip;
    } else if (phase == BUILD)
        following = decelerating ? HOLD : BUILD;
    else if (phase == HOLD) {
        double reapply = fmax(P(slip_reapply), P(reapply_fraction) * passed_slip);
        following = (slip < reapply || passed == 0.0) && !decelerating ? BUILD : HOLD;
    } else
        following = alpha > 0.0 || slip < P(slip_reapply) ? HOLD : RELEASE;
    memory[M_TORQUE] = torque;
    memory[M_SLIP] = slip;
    memory[M_PEAK] = peak;
    memory[M_PEAK_SLIP] = peak_slip;
    memory[M_PASSED] = passed;
    memory[M_PASSED_SLIP] = passed_slip;
    return following;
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
        state[PHASE + i] = decide_wheel(values, (int)state[PHASE + i], state + MEMORY + i * MEMORY_SIZE, v_mean,
                                        omega_mean, state[PREVIOUS + i], state[TORQUE + i], state[SAMPLE] > 0.0);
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
