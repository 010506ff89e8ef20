/* Distributed LuGre friction over the contact patch (tirefriction.models.distributed), normalized by Fn:
 *   dz/dt + c*dz/dzeta = vr - a*z,  z(0, t) = 0,  c = |r*omega|,  a = theta*sigma0*|vr|/g(vr)
 *   F/Fn = sigma0*Z + sigma1(vr)*(vr - a*Z - c*z(L)/L) + sigma2*vr,  Z = patch mean of z,
 *   sigma1(vr) = sigma1*exp(-(vr/v_d)^2) (v_d = 0: sigma1)
 * Bristles carried with the belt: segments of material, each what entered in one held step, with
 * the profile z(y) = z_lead + slope*y*phi1(kappa*y), kappa = a/c of that step; every bristle is
 * advanced exactly, and the patch integrals, z(L) and the step means are closed forms on that shape.
 * State: the segment count, then per segment (z_lead, z_trail, length, exponent, weight) from the
 * leading edge; at most 2*N + 3 segments (material shorter than L/N is merged).  A patch lengthened
 * between steps gets undeflected bristles (z = 0) where its segments fall short of L. */
#include <math.h>
#include <string.h>

#include "config.h"
#include "friction.h"
#include "model.h"
#include "numerics.h"

#define P(name) values[VR_##name]
#define CAPACITY(values) (2 * (size_t)(values)[VR_N] + 3)
#define COUNT(state) ((size_t)(state)[0])
static const Variable DECLARED[] = VARIABLE_TABLE;
#define MAX_LENGTH (DECLARED[VR_L].highest) /* [m] no segment is longer: kappa*length stays finite */

enum { Z_LEAD, Z_TRAIL, LENGTH, EXPONENT, WEIGHT, FIELDS };

typedef struct {
    double vr, a, c, exponent;
} Rates;

/* one segment more than the capacity: a step adds one before it merges */
size_t law_state_size(const double *values) { return 1 + FIELDS * (CAPACITY(values) + 1); }

/* scratch for the states inside a step (the step mean of a non-uniform pressure) */
size_t law_work_size(const double *values) { return law_state_size(values); }

size_t law_state_used(const double *values, const double *state) {
    if (!(state[0] >= 1.0 && state[0] <= (double)CAPACITY(values))) return 0; /* not a count: no size */
    return 1 + FIELDS * COUNT(state);
}

static double *segment(double *state, size_t j) { return state + 1 + FIELDS * j; }
static const double *segment_of(const double *state, size_t j) { return state + 1 + FIELDS * j; }

static double segment_weight(double exponent, double length) { return exponential_cell_weight(exponent * length); }

void law_initial_state(const double *values, double *state) {
    double *s = segment(state, 0);
    state[0] = 1.0; /* bristles at rest: one segment over the patch, z = 0 */
    s[Z_LEAD] = s[Z_TRAIL] = s[EXPONENT] = 0.0;
    s[LENGTH] = P(L);
    s[WEIGHT] = 0.5;
}

/* A restored state (the part in use): 1..2N+3 segments, finite values, positive lengths,
 * exponents >= 0 and the cell weights of their shapes. */
int law_state_valid(const double *values, const double *state) {
    size_t count;
    if (!all_finite(state, 1) || !(state[0] >= 1.0 && state[0] <= (double)CAPACITY(values)) ||
        state[0] != floor(state[0]))
        return 0;
    count = COUNT(state);
    if (!all_finite(state, 1 + FIELDS * count)) return 0;
    for (size_t j = 0; j < count; j++) {
        const double *s = segment_of(state, j);
        if (!(s[LENGTH] > 0.0) || !(s[EXPONENT] >= 0.0) ||
            !(fabs(s[WEIGHT] - segment_weight(s[EXPONENT], s[LENGTH])) <= 1e-12 * s[WEIGHT]))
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
    if (!isfinite(rates.exponent * MAX_LENGTH)) rates.c = rates.exponent = 0.0; /* c ~ 1e-300: the belt stands */
    return rates;
}

/* dz/dy at the leading end of a segment */
static double slope_of(const double *s) {
    return (s[Z_TRAIL] - s[Z_LEAD]) / (s[LENGTH] * phi1(s[EXPONENT] * s[LENGTH]));
}

/* z and dz/dy at y into segment s: the leading end of the piece of it that starts there */
static void shifted(const double *s, double slope, double y, double *z, double *slope_there) {
    *z = s[Z_LEAD] + slope * y * phi1(s[EXPONENT] * y);
    *slope_there = slope * exp(-s[EXPONENT] * y);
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

/* A piece [0, Y] of leaving material (tirefriction.models.distributed._leaving_piece): adds share times
 * c times its integral of z over its time in the patch, per length Y, to *mean, and share times
 * its outflow integral per length Y to *flux. */
static void leaving_piece(double z1, double slope1, double exponent, double Y, double rest, double lam, double share,
                          double *mean, double *flux) {
    double e = exp(-lam * rest), before = rest * phi1(lam * rest);
    double x = exponent * Y, q = lam * Y, triangle, tetrahedron, flat, shaped;
    simplex_integrals(x, q, &triangle, &tetrahedron);
    flat = before + e * Y * phi2(q);
    shaped = Y * phi2(x) * before + e * Y * Y * tetrahedron;
    *mean += (z1 * flat + slope1 * shaped) * share;
    *flux += (z1 * e * phi1(q) + slope1 * e * Y * triangle) * share;
}

/* A compensated sum (Neumaier): the Python model sums these with math.fsum. */
typedef struct {
    double sum, compensation;
} Sum;

static void add(Sum *total, double x) {
    double t = total->sum + x;
    total->compensation += fabs(total->sum) >= fabs(x) ? (total->sum - t) + x : (x - t) + total->sum;
    total->sum = t;
}

/* The means over the step of the patch integral of z and of the outflow c*z(L, t)
 * (tirefriction.models.distributed._step_means). */
static void step_means(const double *state, Rates rates, double h, double L, double *mean, double *flux) {
    double travel = rates.c * h, stay_end = L - travel, leaving_mean = 0.0, leaving_flux = 0.0;
    Sum staying = {0.0, 0.0};
    double start = 0.0, leading, weights[3];
    size_t last = exit_segment(state, L, &leading);
    for (size_t j = 0; j <= last; j++) {
        const double *s = segment_of(state, j);
        double end = j == last ? L - start : s[LENGTH], slope, y_stay, rest, leaving;
        if (j < last && start + s[LENGTH] <= stay_end) {
            add(&staying, segment_integral(s));
        } else {
            rest = j == last ? 0.0 : L - (start + s[LENGTH]); /* from its trailing end to the edge */
            leaving = fmin(fmax(travel - rest, 0.0), end); /* its part within c*h of the edge */
            y_stay = end - leaving;
            slope = slope_of(s);
            add(&staying, piece_integral(s[Z_LEAD], slope, s[EXPONENT], y_stay));
            if (leaving > 0.0) {
                double z1, slope1;
                shifted(s, slope, y_stay, &z1, &slope1);
                leaving_piece(z1, slope1, s[EXPONENT], leaving, rest, rates.exponent, leaving / travel, &leaving_mean,
                              &leaving_flux);
            }
        }
        start += s[LENGTH];
    }
    relaxation_integrals(rates.a, h, weights);
    /* summed with compensation: near steady state the sigma1 term cancels to 1e-3 of its parts */
    *mean = phi1(rates.a * h) * (staying.sum + staying.compensation) + rates.vr * fmax(stay_end, 0.0) * weights[1] +
            leaving_mean;
    *flux = rates.c * leaving_flux;
    if (travel > 0.0) { /* bristles that leave and enter; outflow of entered ones for h > L/c */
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
    return fmin(x / length, 1e300 / MAX_LENGTH); /* material shorter than 1e-290 m: kappa*length finite */
}

/* The two leading segments as one, with the exponent that keeps their integral (their common
 * one if they have the same). */
static void merge_front(double *state) {
    double *first = segment(state, 0), *second = segment(state, 1);
    double length = first[LENGTH] + second[LENGTH], z_lead = first[Z_LEAD], z_trail = second[Z_TRAIL];
    double mean = (segment_integral(first) + segment_integral(second)) / length, exponent = first[EXPONENT];
    size_t count = COUNT(state);
    if (first[EXPONENT] != second[EXPONENT]) /* else held inputs: one shape across both */
        exponent = shape_exponent(z_trail != z_lead ? (mean - z_lead) / (z_trail - z_lead) : 0.5, length);
    first[Z_TRAIL] = z_trail;
    first[LENGTH] = length;
    first[EXPONENT] = exponent;
    first[WEIGHT] = segment_weight(exponent, length);
    memmove(second, second + FIELDS, FIELDS * (count - 2) * sizeof(double));
    state[0] = (double)(count - 1);
}

/* The patch over [0, L] where its segments fall short of L (L raised between steps) by more than the
 * rounding of their ends: the rest as one segment of undeflected bristles, the two leading segments
 * merged if that exceeds the capacity (tirefriction.models.distributed._lengthened). */
static void lengthen(const double *values, double *state) {
    double end = 0.0, L = P(L), *rest;
    size_t count = COUNT(state);
    for (size_t j = 0; j < count; j++) end += segment_of(state, j)[LENGTH];
    if (!(end < L * (1.0 - 1e-12))) return;
    rest = segment(state, count); /* the state has room for one segment beyond the capacity */
    rest[Z_LEAD] = rest[Z_TRAIL] = rest[EXPONENT] = 0.0;
    rest[LENGTH] = L - end;
    rest[WEIGHT] = segment_weight(0.0, L - end);
    state[0] = (double)(count + 1);
    if (count + 1 > CAPACITY(values)) merge_front(state);
}

/* The normal pressure q over the patch (tirefriction.models.pressure): pieces of
 * (a0 + a1*u + a2*u^2)*exp(-rate*u), u = zeta - start, on [start, end]. */
typedef struct {
    double start, end, a0, a1, a2, rate;
} Piece;
enum { UNIFORM, PARABOLIC, TRAPEZOIDAL, EXPONENTIAL, MAX_PIECES = 3 };

static Piece piece(double start, double end, double a0, double a1, double a2, double rate) {
    Piece p;
    p.start = start, p.end = end, p.a0 = a0, p.a1 = a1, p.a2 = a2, p.rate = rate;
    return p;
}

static int pressure_pieces(const double *values, Piece pieces[MAX_PIECES]) {
    double L = P(L), flat = P(flat), rate = P(pressure_rate);
    int kind = (int)P(pressure), count = 0;
    if (kind == PARABOLIC) {
        pieces[0] = piece(0.0, L, 0.0, 6.0 / (L * L), -6.0 / (L * L * L), 0.0);
        return 1;
    }
    if (kind == TRAPEZOIDAL && flat < 1.0) {
        double ramp = 0.5 * (1.0 - flat) * L, height = 1.0 / (L - ramp);
        pieces[count++] = piece(0.0, ramp, 0.0, height / ramp, 0.0, 0.0);
        if (L - 2.0 * ramp > 0.0) pieces[count++] = piece(ramp, L - ramp, height, 0.0, 0.0, 0.0);
        pieces[count++] = piece(L - ramp, L, height, -height / (L - (L - ramp)), 0.0, 0.0); /* q(L) = 0 */
        return count;
    }
    if (kind == EXPONENTIAL && rate > 0.0) {
        pieces[0] = piece(0.0, L, 1.0 / (L * phi1(rate)), 0.0, 0.0, rate / L);
        return 1;
    }
    pieces[0] = piece(0.0, L, 1.0 / L, 0.0, 0.0, 0.0);
    return 1;
}

static double piece_at(const Piece *p, double zeta) {
    double u = zeta - p->start;
    return (p->a0 + (p->a1 + p->a2 * u) * u) * exp(-p->rate * u);
}

static Piece piece_derivative(const Piece *p) {
    if (p->rate > 0.0) return piece(p->start, p->end, -p->rate * p->a0, 0.0, 0.0, p->rate);
    return piece(p->start, p->end, p->a1, 2.0 * p->a2, 0.0, 0.0);
}

/* z(L) from the segment that holds zeta = L (the last one, continued, if they fall short) */
static double exit_value(const double *state, double L) {
    double start;
    const double *s = segment_of(state, exit_segment(state, L, &start));
    double y = L - start;
    return s[Z_LEAD] + slope_of(s) * y * phi1(s[EXPONENT] * y);
}

/* Integral over [0, L] of the weight of the pieces times z (tirefriction.models.distributed._weighted_integral). */
static double weighted_integral(const double *state, double L, const Piece *pieces, int count) {
    double total = 0.0, start = 0.0;
    size_t segments = COUNT(state);
    for (size_t j = 0; j < segments && start < L; j++) {
        const double *s = segment_of(state, j);
        double end = j + 1 == segments ? L : fmin(start + s[LENGTH], L);
        for (int i = 0; i < count; i++) {
            const Piece *q = &pieces[i];
            double left = fmax(start, q->start), right = fmin(end, q->end), slope, y1, Y, z1, slope1, x;
            if (!(right > left)) continue;
            if (q->rate == 0.0 && q->a1 == 0.0 && q->a2 == 0.0 && left == start && right - left == s[LENGTH]) {
                total += q->a0 * segment_integral(s); /* a whole segment, constant weight */
                continue;
            }
            slope = slope_of(s);
            y1 = left - start, Y = right - left;
            shifted(s, slope, y1, &z1, &slope1);
            x = s[EXPONENT] * Y;
            if (q->rate > 0.0) {
                double triangle, tetrahedron;
                simplex_integrals((q->rate + s[EXPONENT]) * Y, q->rate * Y, &triangle, &tetrahedron);
                total += piece_at(q, left) * (z1 * Y * phi1(q->rate * Y) + slope1 * Y * Y * triangle);
            } else {
                double g0 = piece_at(q, left), g1 = q->a1 + 2.0 * q->a2 * (left - q->start), g2 = q->a2;
                double p1 = phi1(x), m[3];
                power_moments(x, m);
                total += g0 * (z1 * Y + slope1 * Y * Y * phi2(x));
                total += g1 * Y * (z1 * Y / 2.0 + slope1 * Y * Y * (p1 - m[1]) / 2.0);
                total += g2 * Y * Y * (z1 * Y / 3.0 + slope1 * Y * Y * (p1 - m[2]) / 3.0);
            }
        }
        start = end;
    }
    return total;
}

/* Z = integral of q*z and F/Fn = sigma0*Z + sigma1*(vr - a*Z - c*(q(L)*z(L) - integral of q'*z)) + sigma2*vr */
static void friction_of(const double *values, Rates rates, const double *state, const Piece *pieces, int count,
                        double *z, double *mu) {
    double L = P(L), outflow = 0.0;
    *z = weighted_integral(state, L, pieces, count);
    if (rates.c > 0.0) {
        Piece derivative[MAX_PIECES];
        int used = 0;
        for (int i = 0; i < count; i++) {
            Piece d = piece_derivative(&pieces[i]);
            if (d.a0 != 0.0 || d.a1 != 0.0 || d.a2 != 0.0) derivative[used++] = d;
        }
        outflow = rates.c * (piece_at(&pieces[count - 1], L) * exit_value(state, L) -
                             weighted_integral(state, L, derivative, used));
    }
    *mu = P(sigma0) * *z + bristle_damping(rates.vr, P(sigma1), P(v_d)) * (rates.vr - rates.a * *z - outflow) +
          P(sigma2) * rates.vr;
}

/* The patch after h with the inputs held, every bristle exactly, the material of the step as one
 * new segment, in place (tirefriction.models.distributed._advanced). */
static void advance(const double *values, Rates rates, double *state, double h) {
    double L = P(L), decay = exp(-rates.a * h), weights[3], gain, start = 0.0, travel = rates.c * h;
    size_t count = COUNT(state), kept = 0;
    relaxation_integrals(rates.a, h, weights);
    gain = rates.vr * weights[0];
    for (size_t j = 0; j < count; j++) {
        double *s = segment(state, j);
        s[Z_LEAD] = s[Z_LEAD] * decay + gain;
        s[Z_TRAIL] = s[Z_TRAIL] * decay + gain;
        if (start < L - travel) kept = j + 1; /* the leading end is still in the patch */
        start += s[LENGTH];
    }
    if (travel > 0.0) {
        double length = fmin(travel, L), *s = segment(state, 0);
        relaxation_integrals(rates.a, fmin(h, L / rates.c), weights); /* the age of the oldest new bristle */
        memmove(segment(state, 1), s, FIELDS * kept * sizeof(double));
        s[Z_LEAD] = 0.0;
        s[Z_TRAIL] = rates.vr * weights[0];
        s[LENGTH] = length;
        s[EXPONENT] = rates.exponent;
        s[WEIGHT] = segment_weight(rates.exponent, length);
        state[0] = (double)(kept + 1);
    }
}

/* The first moment after t at which a segment end crosses the end of a pressure piece (a kink of
 * F in time), or h. */
static double next_kink(const double *state, Rates rates, const Piece *pieces, int count, double t, double h) {
    double next = h, start = 0.0;
    if (!(rates.c > 0.0)) return h;
    for (size_t j = 0; j < COUNT(state); j++) {
        for (int i = 0; i < count; i++) {
            double kink = (pieces[i].end - start) / rates.c;
            if (pieces[i].end > start && kink > t && kink < next) next = kink;
        }
        start += segment_of(state, j)[LENGTH];
    }
    return next;
}

/* 12-point Gauss-Legendre integral of F/Fn over [left, right] (scaled by the width). */
static double gauss_piece(const double *values, Rates rates, const double *state, double *work, double left,
                          double right, const Piece *pieces, int count) {
    double total = 0.0, z, mu;
    for (int k = 0; k < 12; k++) {
        memcpy(work, state, law_state_used(values, state) * sizeof(double));
        advance(values, rates, work, left + GAUSS_LEGENDRE_12_NODES[k] * (right - left));
        friction_of(values, rates, work, pieces, count, &z, &mu);
        total += GAUSS_LEGENDRE_12_WEIGHTS[k] * (right - left) * mu;
    }
    return total;
}

/* The mean of F/Fn over the step for a non-uniform pressure (tirefriction.models.distributed._quadrature_mean:
 * each interval between kinks cut at t0 + width*(2^i - 1) and t1 - width*(2^i - 1) up to its middle);
 * work: a state's worth of scratch; *used: the number of quadrature pieces. */
static double quadrature_mean(const double *values, Rates rates, const double *state, double *work, double h,
                              const Piece *pieces, int count, double *used) {
    double total = 0.0, t0 = 0.0, steepest = 0.0, rate = 0.0, scale, width, start = 0.0;
    for (size_t j = 0; j < COUNT(state); j++) { /* the steepest shape in the patch */
        if (start < P(L)) steepest = fmax(steepest, segment_of(state, j)[EXPONENT]);
        start += segment_of(state, j)[LENGTH];
    }
    for (int i = 0; i < count; i++) rate = fmax(rate, pieces[i].rate);
    scale = rates.a + rates.c * (rate + steepest);
    width = scale > 0.0 ? 1.0 / scale : INFINITY;
    while (t0 < h) {
        double t1 = next_kink(state, rates, pieces, count, t0, h), middle = 0.5 * (t0 + t1), offsets[1100];
        int n = 0; /* offsets width*(2^i - 1), i >= 1, below the middle: < 1100 for any finite doubles */
        for (double offset = width; t0 + offset < middle && n < 1100; offset = 2.0 * offset + width)
            offsets[n++] = offset;
        *used += n == 0 ? 1.0 : 2.0 * n + 2.0;
        if (n == 0) {
            total += gauss_piece(values, rates, state, work, t0, t1, pieces, count);
        } else { /* left to right, as the Python model sums them */
            total += gauss_piece(values, rates, state, work, t0, t0 + offsets[0], pieces, count);
            for (int i = 1; i < n; i++)
                total += gauss_piece(values, rates, state, work, t0 + offsets[i - 1], t0 + offsets[i], pieces, count);
            total += gauss_piece(values, rates, state, work, t0 + offsets[n - 1], middle, pieces, count);
            total += gauss_piece(values, rates, state, work, middle, t1 - offsets[n - 1], pieces, count);
            for (int i = n - 1; i > 0; i--)
                total += gauss_piece(values, rates, state, work, t1 - offsets[i], t1 - offsets[i - 1], pieces, count);
            total += gauss_piece(values, rates, state, work, t1 - offsets[0], t1, pieces, count);
        }
        t0 = t1;
    }
    return total / h;
}

double law_step(const double *values, double *state, double *work, double h, double *cost) {
    Rates rates = rates_of(values);
    double L = P(L), mu_mean, quadrature_pieces = 0.0;
    Piece pieces[MAX_PIECES];
    int count = pressure_pieces(values, pieces);
    lengthen(values, state);
    if ((int)P(pressure) == UNIFORM) {
        double integral, flux, z_mean;
        step_means(state, rates, h, L, &integral, &flux);
        z_mean = integral / L;
        mu_mean = P(sigma0) * z_mean +
                  bristle_damping(rates.vr, P(sigma1), P(v_d)) * (rates.vr - rates.a * z_mean - flux / L) +
                  P(sigma2) * rates.vr;
    } else {
        mu_mean = quadrature_mean(values, rates, state, work, h, pieces, count, &quadrature_pieces);
    }
    /* the segments visited: once, and at each quadrature node to advance them and in two weighted integrals */
    *cost += (double)COUNT(state) * (1.0 + 12.0 * quadrature_pieces * (1.0 + 2.0 * count));
    advance(values, rates, state, h);
    if (rates.c * h > 0.0 && COUNT(state) > 1 &&
        (segment(state, 0)[LENGTH] + segment(state, 1)[LENGTH] <= L / P(N) || COUNT(state) > CAPACITY(values)))
        merge_front(state);
    return mu_mean;
}

void law_friction(const double *values, const double *state, double *work, double *z, double *mu) {
    Piece pieces[MAX_PIECES];
    int count = pressure_pieces(values, pieces);
    (void)work;
    friction_of(values, rates_of(values), state, pieces, count, z, mu);
}
