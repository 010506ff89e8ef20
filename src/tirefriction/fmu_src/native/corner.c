/* The model of a corner module around a normalized friction law (tirefriction.models.corner, same
 * algorithm, same order of operations): the wheel's rotation and the tire in one FMU,
 *   J*domega/dt = T_drive - T_brake*sgn(omega) - r*F,   F = max(Fn, 0)*mu(bristle state, v, omega),
 * on substeps: the law's exact step at the midpoint wheel speed, omega1 from the momentum balance
 * (implicit midpoint, solved by the Illinois method on a bracket, the wheel locked where the brake
 * can hold it), step doubling against rtol (a half whose r*omega - v changes sign after its midpoint
 * is tried again shorter).  State: omega, the next substep, the law's state.  A
 * substep control that cannot meet the tolerance (or needs more than MAX_SUBSTEPS) refuses the step,
 * as does a law step that would take the work of the step past MAX_STEP_WORK (judged by the work of
 * the law step before it; MAX_SUBSTEPS and MAX_STEP_WORK come from config.h); the state is written
 * only when the step succeeds. */
#include <math.h>
#include <string.h>

#include "config.h"
#include "friction.h"
#include "model.h"
#include "numerics.h"

#define P(name) values[VR_##name]
#define LAW 2 /* state: omega, substep, then the law's state */

size_t model_state_size(const double *values) { return LAW + law_state_size(values); }

/* the law's work, then five law states: the solver's two points, the half and the full substep, the
 * state so far */
size_t model_work_size(const double *values) { return law_work_size(values) + 5 * law_state_size(values); }

size_t model_state_used(const double *values, const double *state) { return LAW + law_state_used(values, state + LAW); }

void model_initial_state(const double *values, double *state) {
    memset(state, 0, model_state_size(values) * sizeof(double));
    state[0] = initial_wheel_speed(P(v0), P(slip0), P(r));
    law_initial_state(values, state + LAW);
}

int model_state_valid(const double *values, const double *state) {
    if (!all_finite(state, LAW) || !(state[1] >= 0.0)) return 0;
#if LAW_STATE_CHECK
    return law_state_valid(values, state + LAW);
#else
    return all_finite(state + LAW, law_state_used(values, state + LAW));
#endif
}

typedef struct {
    double done, latest; /* the law work of the step so far, and of the last law step */
    int over; /* a law step was refused: it would have passed MAX_STEP_WORK */
} StepWork;

typedef struct {
    const double *law; /* the law state at the start of the substep */
    double omega0, delta, load;
    double *work, *scratch;
    StepWork *spent;
} Substep;

static void copy_law(const double *values, double *to, const double *from) {
    memcpy(to, from, law_state_used(values, from) * sizeof(double));
}

/* the wheel equation without the brake at omega1 = omega; into `into` the law state, *force the mean F;
 * NAN without a law step where it would pass the work budget */
static double residual(double *values, const Substep *s, double omega, double *into, double *force) {
    double mu, before = s->spent->done;
    if (s->spent->over || before + s->spent->latest > MAX_STEP_WORK) {
        s->spent->over = 1;
        return NAN;
    }
    copy_law(values, into, s->law);
    values[VR_omega] = 0.5 * (s->omega0 + omega);
    mu = contact_step(values, into, s->work, s->delta, &s->spent->done);
    s->spent->latest = s->spent->done - before;
    *force = s->load * mu;
    return P(J) * (omega - s->omega0) / s->delta - P(T_drive) + P(r) * *force;
}

/* one implicit midpoint substep: omega1, its law state in `out` and its mean force; NAN if no root */
static double midpoint_substep(double *values, const Substep *s, double *out, double *force_out) {
    double *buffers[2] = {s->scratch, s->scratch + law_state_size(values)};
    double *state_b = buffers[0], *state_c = buffers[1], force_b, force_c;
    double T_brake = P(T_brake), a, fa, b, fb, offset, q0, direction;
    int i;
    q0 = residual(values, s, 0.0, state_b, &force_b);
    if (fabs(q0) <= T_brake) {
        copy_law(values, out, state_b);
        *force_out = force_b;
        return 0.0;
    }
    direction = q0 < -T_brake ? 1.0 : -1.0;
    offset = direction * T_brake; /* f(omega) = q(omega) + offset has its root on the side of direction */
    a = 0.0;
    fa = q0 + offset;
    b = s->omega0 * direction > 0.0 ? s->omega0 : direction * 1e-3;
    fb = residual(values, s, b, state_b, &force_b) + offset;
    for (i = 0; i < MAX_ITERATIONS; i++) {
        if ((fb > 0.0) != (fa > 0.0) || fb == 0.0) break;
        a = b;
        fa = fb;
        b *= 2.0;
        fb = residual(values, s, b, state_b, &force_b) + offset;
    }
    if (i == MAX_ITERATIONS) return NAN;
    for (i = 0; i < MAX_ITERATIONS; i++) { /* Illinois; b is the newest point */
        double c, fc, *swap;
        if (fb == 0.0 || fabs(b - a) <= 4e-16 * fmax(fabs(a), fabs(b))) break;
        c = (a * fb - b * fa) / (fb - fa);
        if (!(fmin(a, b) < c && c < fmax(a, b))) c = 0.5 * (a + b);
        fc = residual(values, s, c, state_c, &force_c) + offset;
        if ((fc > 0.0) != (fb > 0.0)) {
            a = b;
            fa = fb;
        } else {
            fa *= 0.5;
        }
        swap = state_b;
        state_b = state_c;
        state_c = swap;
        if (fabs(c - b) <= 1e-14 * fmax(fabs(c), 1e-3)) {
            b = c;
            force_b = force_c;
            break;
        }
        b = c;
        fb = fc;
        force_b = force_c;
    }
    if (i == MAX_ITERATIONS) return NAN;
    copy_law(values, out, state_b);
    *force_out = force_b;
    return b;
}

/* whether r*omega - v has strictly opposite signs at the midpoint and at the end of a substep */
static int changes_sign_late(double v, double r, double omega0, double omega1) {
    double middle = r * 0.5 * (omega0 + omega1) - v, end = r * omega1 - v;
    return (middle > 0.0 && end < 0.0) || (middle < 0.0 && end > 0.0);
}

void model_outputs(double *values, const double *state, double *work, double t) {
    double load = fmax(P(Fn), 0.0), z, mu;
    (void)t;
    values[VR_omega] = state[0];
    contact_friction(values, state + LAW, work, &z, &mu);
    values[VR_F] = load * mu;
    values[VR_F_mean] = load * mu;
    values[VR_mu] = load > 0.0 ? mu : 0.0;
    values[VR_slip] = slip_ratio(P(v), state[0], P(r));
}

const char *model_step(double *values, double *state, double *work, double t, double h) {
    size_t size = law_state_size(values);
    double *law_work = work, *scratch = work + law_work_size(values);
    double *half = scratch + 2 * size, *fine = scratch + 3 * size, *current = scratch + 4 * size, *swap;
    double omega = state[0], elapsed = 0.0, impulse = 0.0, delta = state[1] > 0.0 ? state[1] : h;
    double load = fmax(P(Fn), 0.0), v = P(v);
    StepWork spent = {0.0, 0.0, 0};
    long tried;
    copy_law(values, current, state + LAW); /* the state changes only when the step succeeds */
    for (tried = 0; tried < MAX_SUBSTEPS && elapsed < h; tried++) {
        int last = delta >= (h - elapsed) * (1.0 - LAST_SUBSTEP_SLACK);
        Substep s = {current, omega, 0.0, load, law_work, scratch, &spent};
        double coarse_omega, half_omega, fine_omega, half_force, fine_force, coarse_force, error;
        if (last) delta = h - elapsed;
        s.delta = delta;
        coarse_omega = midpoint_substep(values, &s, fine, &coarse_force); /* fine: scratch here */
        s.delta = delta / 2;
        half_omega = midpoint_substep(values, &s, half, &half_force);
        s.law = half;
        s.omega0 = half_omega;
        fine_omega = midpoint_substep(values, &s, fine, &fine_force);
        if (spent.over)
            return "the step needs more than " MAX_STEP_WORK_TEXT " units of the friction law's work: a shorter "
                   "communication step is needed";
        error = P(r) * fabs(coarse_omega - fine_omega) / (P(rtol) * fmax(fmax(fabs(v), fabs(P(r) * fine_omega)), 1.0));
        if (changes_sign_late(v, P(r), omega, half_omega) || changes_sign_late(v, P(r), half_omega, fine_omega))
            error = fmax(error, SIGN_CHANGE_ERROR);
        if (!isfinite(error)) return "non-finite wheel state in the substeps";
        if (error <= 1.0) {
            swap = current;
            current = fine;
            fine = swap;
            omega = fine_omega;
            elapsed = last ? h : elapsed + delta;
            impulse += 0.5 * delta * (half_force + fine_force);
        } else if (delta <= SMALLEST_SUBSTEP) {
            return "the substep control needs substeps below " SMALLEST_SUBSTEP_TEXT " s for rtol";
        }
        delta *= fmin(4.0, fmax(0.1, 0.9 / pow(fmax(error, 1e-16), 1.0 / 3.0)));
    }
    if (elapsed < h)
        return "more than " MAX_SUBSTEPS_TEXT " substeps in the step: a shorter communication step is needed";
    if (!all_finite(current, law_state_used(values, current))) return "the tire's state would not be finite";
    copy_law(values, state + LAW, current);
    state[0] = omega;
    state[1] = fmin(delta, h);
    model_outputs(values, state, law_work, t + h);
    values[VR_F_mean] = impulse / h;
    return NULL;
}
