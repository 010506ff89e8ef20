/* Distributed LuGre friction over the contact patch (tirefriction.distributed), normalized by Fn:
 *   dz/dt + c*dz/dzeta = vr - a*z,  z(0, t) = 0,  c = |r*omega|,  a = theta*sigma0*|vr|/g(vr)
 *   F/Fn = sigma0*Z + sigma1*(vr - a*Z - c*z(L)/L) + sigma2*vr,  Z = patch mean of z
 * Bristles carried with the belt: segments of material, each what entered in one held step, with
 * the profile z(y) = z_lead + slope*y*phi1(kappa*y), kappa = a/c of that step; every bristle is
 * advanced exactly, and the patch integrals, z(L) and the step means are closed forms on that shape.
 * State: the segment count, then per segment (z_lead, z_trail, length, exponent, weight) from the
 * leading edge; at most 2*N + 3 segments (material shorter than L/N is merged). */
#include <math.h>
#include <string.h>

#include "config.h"
#include "friction.h"
#include "model.h"
#include "numerics.h"

#define P(name) values[VR_##name]
#define CAPACITY(values) (2 * (size_t)(values)[VR_N] + 3)
#define COUNT(state) ((size_t)(state)[0])

enum { Z_LEAD, Z_TRAIL, LENGTH, EXPONENT, WEIGHT, FIELDS };

typedef struct { double vr, a, c, exponent; } Rates;

/* one segment more than the capacity: a step adds one before it merges */
size_t law_state_size(const double *values) { return 1 + FIELDS * (CAPACITY(values) + 1); }

size_t law_work_size(const double *values) { (void)values; return 0; }

size_t law_state_used(const double *values, const double *state) {
    if (!(state[0] >= 1.0 && state[0] <= (double)CAPACITY(values))) return 0;  /* not a count: no size */
    return 1 + FIELDS * COUNT(state);
}

static double *segment(double *state, size_t j) { return state + 1 + FIELDS * j; }
static const double *segment_of(const double *state, size_t j) { return state + 1 + FIELDS * j; }

static double segment_weight(double exponent, double length) { return exponential_cell_weight(exponent * length); }

void law_initial_state(const double *values, double *state) {
    double *s = segment(state, 0);
    state[0] = 1.0;  /* bristles at rest: one segment over the patch, z = 0 */
    s[Z_LEAD] = s[Z_TRAIL] = s[EXPONENT] = 0.0;
    s[LENGTH] = P(L);
    s[WEIGHT] = 0.5;
}

/* A restored state (the part in use): 1..2N+3 segments, finite values, positive lengths,
 * exponents >= 0 and the cell weights of their shapes. */
int model_state_valid(const double *values, const double *state) {
    size_t count;
    if (!all_finite(state, 1) || !(state[0] >= 1.0 && state[0] <= (double)CAPACITY(values))
        || state[0] != floor(state[0]))
        return 0;
    count = COUNT(state);
    if (!all_finite(state, 1 + FIELDS * count)) return 0;
    for (size_t j = 0; j < count; j++) {
        const double *s = segment_of(state, j);
        if (!(s[LENGTH] > 0.0) || !(s[EXPONENT] >= 0.0)
            || !(fabs(s[WEIGHT] - segment_weight(s[EXPONENT], s[LENGTH])) <= 1e-12 * s[WEIGHT]))
            return 0;
    }
    return 1;
}

static Rates rates_of(const double *values) {
    Rates rates;
    rates.vr = relative_velocity(P(v), P(omega), P(r));
    rates.a = bristle_decay_rate(rates.vr, P(sigma0), P(mu_c), P(mu_s), P(v_s), P(alpha), P(theta));
    rates.c = fabs(P(r) * P(omega));
    rates.exponent = rates.c > 0.0 ? rates.a / rates.c : 0.0;
    if (!isfinite(rates.exponent)) rates.c = rates.exponent = 0.0;  /* c subnormal: the belt stands */
    return rates;
}

/* dz/dy at the leading end of a segment */
static double slope_of(const double *s) {
    return (s[Z_TRAIL] - s[Z_LEAD]) / (s[LENGTH] * phi1(s[EXPONENT] * s[LENGTH]));
}

static double piece_integral(double z_lead, double slope, double exponent, double y) {
    return z_lead * y + slope * y * y * phi2(exponent * y);
}

static double segment_integral(const double *s) {
    return s[LENGTH] * (s[Z_LEAD] + (s[Z_TRAIL] - s[Z_LEAD]) * s[WEIGHT]);
}

/* The index of the segment that holds zeta = L (the last one if they fall short of it), and the
 * position of its leading end. */
static size_t exit_segment(const double *state, double L, double *start) {
    size_t count = COUNT(state), j = 0;
    double end = segment_of(state, 0)[LENGTH];
    *start = 0.0;
    while (j + 1 < count && end < L) {
        j++;
        *start = end;
        end += segment_of(state, j)[LENGTH];
    }
    return j;
}

/* A piece [0, Y] of leaving material (tirefriction.distributed._leaving_piece): adds c times its
 * integral of z over its time in the patch to *mean and its outflow integral to *flux. */
static void leaving_piece(double z1, double slope1, double exponent, double Y, double s1, double lam,
                          double *mean, double *flux) {
    double rest = s1 - Y, e = exp(-lam * rest), before = rest * phi1(lam * rest);
    double x = exponent * Y, q = lam * Y, triangle, tetrahedron, flat, shaped;
    simplex_integrals(x, q, &triangle, &tetrahedron);
    flat = Y * before + e * Y * Y * phi2(q);
    shaped = Y * Y * phi2(x) * before + e * Y * Y * Y * tetrahedron;
    *mean += z1 * flat + slope1 * shaped;
    *flux += z1 * e * Y * phi1(q) + slope1 * e * Y * Y * triangle;
}

/* The means over the step of the patch integral of z and of the outflow c*z(L, t)
 * (tirefriction.distributed._step_means). */
static void step_means(const double *state, Rates rates, double h, double L, double *mean, double *flux) {
    double travel = rates.c * h, stay_end = L - travel, staying = 0.0, leaving_mean = 0.0, leaving_flux = 0.0;
    double start, weights[3];
    size_t last = exit_segment(state, L, &start);
    start = 0.0;
    for (size_t j = 0; j <= last; j++) {
        const double *s = segment_of(state, j);
        double end = j == last ? L - start : s[LENGTH], slope, y_stay;
        if (j < last && start + s[LENGTH] <= stay_end) {
            staying += segment_integral(s);
        } else {
            slope = slope_of(s);
            y_stay = fmin(fmax(stay_end - start, 0.0), end);
            staying += piece_integral(s[Z_LEAD], slope, s[EXPONENT], y_stay);
            if (end > y_stay) {
                double z1 = s[Z_LEAD] + slope * y_stay * phi1(s[EXPONENT] * y_stay);
                double slope1 = slope * exp(-s[EXPONENT] * y_stay), piece_mean = 0.0;
                leaving_piece(z1, slope1, s[EXPONENT], end - y_stay, L - start - y_stay, rates.exponent,
                              &piece_mean, &leaving_flux);
                leaving_mean += piece_mean / rates.c;
            }
        }
        start += s[LENGTH];
    }
    relaxation_integrals(rates.a, h, weights);
    *mean = phi1(rates.a * h) * staying + leaving_mean / h + rates.vr * fmax(stay_end, 0.0) * weights[1];
    *flux = leaving_flux / h;
    if (travel > 0.0) {  /* bristles that leave and enter; outflow of entered ones for h > L/c */
        double T = fmin(h, L / rates.c), share = T / h, entered = fmin(travel, L);
        relaxation_integrals(rates.a, T, weights);
        *mean += entered * rates.vr * (2.0 * share * weights[2] + (1.0 - share) * weights[1]);
        *flux += entered * rates.vr * weights[1] / h + (1.0 - share) * rates.vr * L * phi1(rates.exponent * L);
    }
}

/* x = kappa*length >= 0 with exponential_cell_weight(x) = target (Newton); 0 for target <= 1/2 */
static double shape_exponent(double target, double length) {
    double x;
    if (!(target > 0.5)) return 0.0;
    target = fmin(target, 1.0 - 1e-15);
    x = target < 0.75 ? 12.0 * (target - 0.5) : 1.0 / (1.0 - target);
    for (int i = 0; i < 30; i++) {
        double p1 = phi1(x), p2 = phi2(x), derivative_p1 = p2 - p1, derivative_p2, slope, step;
        derivative_p2 = x > 1e-3 ? (p1 - 2.0 * p2) / x : -1.0 / 6.0 + x / 12.0;
        slope = (derivative_p2 * p1 - p2 * derivative_p1) / (p1 * p1);
        step = (p2 / p1 - target) / slope;
        x = fmax(x - step, 0.5 * x);
        if (fabs(step) <= 1e-15 * x) break;
    }
    return x / length;
}

/* The two leading segments as one, with the exponent that keeps their integral (their common
 * one if they have the same). */
static void merge_front(double *state) {
    double *first = segment(state, 0), *second = segment(state, 1);
    double length = first[LENGTH] + second[LENGTH], z_lead = first[Z_LEAD], z_trail = second[Z_TRAIL];
    double mean = (segment_integral(first) + segment_integral(second)) / length, exponent = first[EXPONENT];
    size_t count = COUNT(state);
    if (first[EXPONENT] != second[EXPONENT])  /* else held inputs: one shape across both */
        exponent = shape_exponent(z_trail != z_lead ? (mean - z_lead) / (z_trail - z_lead) : 0.5, length);
    first[Z_TRAIL] = z_trail;
    first[LENGTH] = length;
    first[EXPONENT] = exponent;
    first[WEIGHT] = segment_weight(exponent, length);
    memmove(second, second + FIELDS, FIELDS * (count - 2) * sizeof(double));
    state[0] = (double)(count - 1);
}

double law_step(const double *values, double *state, double *work, double h) {
    Rates rates = rates_of(values);
    double L = P(L), integral, flux, z_mean, decay = exp(-rates.a * h), weights[3], gain, mu_mean, start = 0.0;
    double travel = rates.c * h;
    size_t count = COUNT(state), kept = 0;
    (void)work;
    step_means(state, rates, h, L, &integral, &flux);
    z_mean = integral / L;
    mu_mean = P(sigma0) * z_mean + P(sigma1) * (rates.vr - rates.a * z_mean - flux / L) + P(sigma2) * rates.vr;
    relaxation_integrals(rates.a, h, weights);
    gain = rates.vr * weights[0];
    for (size_t j = 0; j < count; j++) {
        double *s = segment(state, j);
        s[Z_LEAD] = s[Z_LEAD] * decay + gain;
        s[Z_TRAIL] = s[Z_TRAIL] * decay + gain;
        if (start + travel < L) kept = j + 1;  /* the leading end is still in the patch */
        start += s[LENGTH];
    }
    if (travel > 0.0) {
        double length = fmin(travel, L), *s = segment(state, 0);
        relaxation_integrals(rates.a, fmin(h, L / rates.c), weights);  /* the age of the oldest new bristle */
        memmove(segment(state, 1), s, FIELDS * kept * sizeof(double));
        s[Z_LEAD] = 0.0;
        s[Z_TRAIL] = rates.vr * weights[0];
        s[LENGTH] = length;
        s[EXPONENT] = rates.exponent;
        s[WEIGHT] = segment_weight(rates.exponent, length);
        state[0] = (double)(kept + 1);
        if (kept + 1 > 1 && (s[LENGTH] + segment(state, 1)[LENGTH] <= L / P(N) || kept + 1 > CAPACITY(values)))
            merge_front(state);
    }
    return mu_mean;
}

void law_friction(const double *values, const double *state, double *work, double *z, double *mu) {
    Rates rates = rates_of(values);
    double L = P(L), start, integral = 0.0, y, slope, z_exit;
    size_t last = exit_segment(state, L, &start);
    const double *s = segment_of(state, last);
    (void)work;
    for (size_t j = 0; j < last; j++) integral += segment_integral(segment_of(state, j));
    y = L - start;
    slope = slope_of(s);
    integral += piece_integral(s[Z_LEAD], slope, s[EXPONENT], y);
    z_exit = s[Z_LEAD] + slope * y * phi1(s[EXPONENT] * y);
    *z = integral / L;
    *mu = P(sigma0) * *z + P(sigma1) * (rates.vr - rates.a * *z - rates.c * z_exit / L) + P(sigma2) * rates.vr;
}
