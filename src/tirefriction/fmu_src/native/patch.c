/* The distributed contact patch of material segments (patch.h; tirefriction.models.distributed).
 * Each segment holds what entered in one held step, with the profile z(y) = z_lead + slope*y*phi1(kappa*y),
 * kappa = a/c of that step; every bristle is advanced exactly, and the patch integrals, z(L) and the
 * step means are closed forms on that shape. */
#include <math.h>
#include <string.h>

#include "config.h"
#include "model.h"
#include "numerics.h"
#include "patch.h"

#define P(name) values[VR_##name]
#define CAPACITY(values) (2 * (size_t)(values)[VR_N] + 3)
#define COUNT(patch) ((size_t)(patch)[0])
static const Variable DECLARED[] = VARIABLE_TABLE;
#define MAX_LENGTH (DECLARED[VR_L].highest) /* [m] no segment is longer: kappa*length stays finite */

double patch_max_length(void) { return MAX_LENGTH; }

size_t patch_size(const double *values) { return 1 + FIELDS * (CAPACITY(values) + 1); }

size_t patch_used(const double *values, const double *patch) {
    if (!(patch[0] >= 1.0 && patch[0] <= (double)CAPACITY(values))) return 0; /* not a count: no size */
    return 1 + FIELDS * COUNT(patch);
}

static double *segment(double *patch, size_t j) { return patch + 1 + FIELDS * j; }
static const double *segment_of(const double *patch, size_t j) { return patch + 1 + FIELDS * j; }

static double segment_weight(double exponent, double length) { return exponential_cell_weight(exponent * length); }

void patch_at_rest(const double *values, double *patch) {
    double *s = segment(patch, 0);
    patch[0] = 1.0;
    s[Z_LEAD] = s[Z_TRAIL] = s[EXPONENT] = 0.0;
    s[LENGTH] = P(L);
    s[WEIGHT] = 0.5;
}

int patch_valid(const double *values, const double *patch) {
    size_t count;
    if (!all_finite(patch, 1) || !(patch[0] >= 1.0 && patch[0] <= (double)CAPACITY(values)) ||
        patch[0] != floor(patch[0]))
        return 0;
    count = COUNT(patch);
    if (!all_finite(patch, 1 + FIELDS * count)) return 0;
    for (size_t j = 0; j < count; j++) {
        const double *s = segment_of(patch, j);
        if (!(s[LENGTH] > 0.0) || !(s[EXPONENT] >= 0.0) ||
            !(fabs(s[WEIGHT] - segment_weight(s[EXPONENT], s[LENGTH])) <= 1e-12 * s[WEIGHT]))
            return 0;
    }
    return 1;
}

BeltRates belt_rates(double vr, double a, double c) {
    BeltRates rates;
    rates.vr = vr, rates.a = a, rates.c = c;
    rates.exponent = c > 0.0 ? a / c : 0.0;
    if (!isfinite(rates.exponent * MAX_LENGTH)) rates.c = rates.exponent = 0.0;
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
static size_t exit_segment(const double *patch, double L, double *start) {
    size_t count = COUNT(patch), j = 0;
    double end = segment_of(patch, 0)[LENGTH];
    *start = 0.0;
    while (j + 1 < count && end < L) {
        j++;
        *start = end;
        end += segment_of(patch, j)[LENGTH];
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

void patch_step_means(const double *patch, BeltRates rates, double h, double L, double *mean, double *flux) {
    double travel = rates.c * h, stay_end = L - travel, leaving_mean = 0.0, leaving_flux = 0.0;
    Sum staying = {0.0, 0.0};
    double start = 0.0, leading, weights[3];
    size_t last = exit_segment(patch, L, &leading);
    for (size_t j = 0; j <= last; j++) {
        const double *s = segment_of(patch, j);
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

double patch_uniform_mean(const double *patch, BeltRates rates, double h, double L, double sigma0, double sigma1,
                          double sigma2, double *integral, double *flux) {
    double z_mean;
    patch_step_means(patch, rates, h, L, integral, flux);
    z_mean = *integral / L;
    return sigma0 * z_mean + sigma1 * (rates.vr - rates.a * z_mean - *flux / L) + sigma2 * rates.vr;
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
void patch_merge_front(double *patch) {
    double *first = segment(patch, 0), *second = segment(patch, 1);
    double length = first[LENGTH] + second[LENGTH], z_lead = first[Z_LEAD], z_trail = second[Z_TRAIL];
    double mean = (segment_integral(first) + segment_integral(second)) / length, exponent = first[EXPONENT];
    size_t count = COUNT(patch);
    if (first[EXPONENT] != second[EXPONENT]) /* else held inputs: one shape across both */
        exponent = shape_exponent(z_trail != z_lead ? (mean - z_lead) / (z_trail - z_lead) : 0.5, length);
    first[Z_TRAIL] = z_trail;
    first[LENGTH] = length;
    first[EXPONENT] = exponent;
    first[WEIGHT] = segment_weight(exponent, length);
    memmove(second, second + FIELDS, FIELDS * (count - 2) * sizeof(double));
    patch[0] = (double)(count - 1);
}

int patch_front_merges(const double *values, const double *patch, double travel) {
    return travel > 0.0 && COUNT(patch) > 1 &&
           (segment_of(patch, 0)[LENGTH] + segment_of(patch, 1)[LENGTH] <= P(L) / P(N) ||
            COUNT(patch) > CAPACITY(values));
}

/* tirefriction.models.distributed._lengthened: the rest as one segment of undeflected bristles, the
 * two leading segments merged if that exceeds the capacity */
void patch_lengthen(const double *values, double *patch) {
    double end = 0.0, L = P(L), *rest;
    size_t count = COUNT(patch);
    for (size_t j = 0; j < count; j++) end += segment_of(patch, j)[LENGTH];
    if (!(end < L * (1.0 - 1e-12))) return;
    rest = segment(patch, count); /* the patch has room for one segment beyond the capacity */
    rest[Z_LEAD] = rest[Z_TRAIL] = rest[EXPONENT] = 0.0;
    rest[LENGTH] = L - end;
    rest[WEIGHT] = segment_weight(0.0, L - end);
    patch[0] = (double)(count + 1);
    if (count + 1 > CAPACITY(values)) patch_merge_front(patch);
}

static Piece piece(double start, double end, double a0, double a1, double a2, double a3, double rate) {
    Piece p;
    p.start = start, p.end = end, p.a0 = a0, p.a1 = a1, p.a2 = a2, p.a3 = a3, p.rate = rate;
    return p;
}

int pressure_pieces(const double *values, Piece pieces[MAX_PIECES]) {
    double L = P(L), flat = P(flat), rate = P(pressure_rate);
    int kind = (int)P(pressure), count = 0;
    if (kind == PARABOLIC) {
        pieces[0] = piece(0.0, L, 0.0, 6.0 / (L * L), -6.0 / (L * L * L), 0.0, 0.0);
        return 1;
    }
    if (kind == TRAPEZOIDAL && flat < 1.0) {
        double ramp = 0.5 * (1.0 - flat) * L, height = 1.0 / (L - ramp);
        pieces[count++] = piece(0.0, ramp, 0.0, height / ramp, 0.0, 0.0, 0.0);
        if (L - 2.0 * ramp > 0.0) pieces[count++] = piece(ramp, L - ramp, height, 0.0, 0.0, 0.0, 0.0);
        pieces[count++] = piece(L - ramp, L, height, -height / (L - (L - ramp)), 0.0, 0.0, 0.0); /* q(L) = 0 */
        return count;
    }
    if (kind == EXPONENTIAL && rate > 0.0) {
        pieces[0] = piece(0.0, L, 1.0 / (L * phi1(rate)), 0.0, 0.0, 0.0, rate / L);
        return 1;
    }
    pieces[0] = piece(0.0, L, 1.0 / L, 0.0, 0.0, 0.0, 0.0);
    return 1;
}

/* (c - u)*q on each piece, c = L/2 - start (tirefriction.models.pressure.moment_pieces) */
int moment_pieces(const Piece *pieces, int count, double L, Piece moments[MAX_PIECES]) {
    for (int i = 0; i < count; i++) {
        const Piece *q = &pieces[i];
        double c = 0.5 * L - q->start;
        if (q->rate > 0.0)
            moments[i] = piece(q->start, q->end, c * q->a0, c * q->a1 - q->a0, -q->a1, 0.0, q->rate);
        else
            moments[i] =
                piece(q->start, q->end, c * q->a0, c * q->a1 - q->a0, c * q->a2 - q->a1, c * q->a3 - q->a2, 0.0);
    }
    return count;
}

/* the weight at u = zeta - start */
static double piece_at_u(const Piece *p, double u) {
    return (p->a0 + (p->a1 + (p->a2 + p->a3 * u) * u) * u) * exp(-p->rate * u);
}

static double piece_at(const Piece *p, double zeta) { return piece_at_u(p, zeta - p->start); }

static Piece piece_derivative(const Piece *p) {
    if (p->rate > 0.0) return piece(p->start, p->end, p->a1 - p->rate * p->a0, -p->rate * p->a1, 0.0, 0.0, p->rate);
    return piece(p->start, p->end, p->a1, 2.0 * p->a2, 3.0 * p->a3, 0.0, 0.0);
}

static int piece_is_zero(const Piece *p) { return p->a0 == 0.0 && p->a1 == 0.0 && p->a2 == 0.0 && p->a3 == 0.0; }

/* z(L) from the segment that holds zeta = L (the last one, continued, if they fall short) */
static double exit_value(const double *patch, double L) {
    double start;
    const double *s = segment_of(patch, exit_segment(patch, L, &start));
    double y = L - start;
    return s[Z_LEAD] + slope_of(s) * y * phi1(s[EXPONENT] * y);
}

/* total plus the integral of one piece of weight over [0, Y] of a segment's profile
 * z1 + slope1*u*phi1(kappa*u), term by term as tirefriction.models.distributed._weighted_integral
 * adds them; d: the piece's u at the overlap's start. */
static double add_overlap_integral(double total, const Piece *q, double d, double z1, double slope1, double x,
                                   double Y) {
    if (q->rate > 0.0) {
        double b = q->rate * Y, triangle, tetrahedron;
        simplex_integrals(b + x, b, &triangle, &tetrahedron);
        total += piece_at_u(q, d) * (z1 * Y * phi1(b) + slope1 * Y * Y * triangle);
        if (q->a1 != 0.0) {
            double g1 = q->a1 * exp(-q->rate * d), m[4], one[4] = {0.0, -b, -b, -b - x},
                   two[4] = {0.0, -b, -b - x, -b - x};
            power_moments(b, m);
            total += g1 * Y * Y *
                     (z1 * m[0] + slope1 * Y * (exp_divided_difference(one, 4) + exp_divided_difference(two, 4)));
        }
    } else {
        double g[4], p2 = phi2(x);
        g[0] = piece_at_u(q, d); /* the Taylor coefficients at the overlap's start */
        g[1] = q->a1 + (2.0 * q->a2 + 3.0 * q->a3 * d) * d;
        g[2] = q->a2 + 3.0 * q->a3 * d;
        g[3] = q->a3;
        total += g[0] * (z1 * Y + slope1 * Y * Y * p2);
        if (g[1] != 0.0) total += g[1] * Y * (z1 * Y / 2.0 + slope1 * Y * Y * (p2 - phi3(x))); /* j_1 = phi2 - phi3 */
        if (g[2] != 0.0 || g[3] != 0.0) {
            double p1 = phi1(x), m[4], power = Y * Y;
            power_moments(x, m);
            for (int k = 2; k <= 3; k++) {
                total += g[k] * power * (z1 * Y / (k + 1) + slope1 * Y * Y * (p1 - m[k]) / (k + 1));
                power *= Y;
            }
        }
    }
    return total;
}

double weighted_integral(const double *patch, double L, const Piece *pieces, int count) {
    double total = 0.0, start = 0.0;
    size_t segments = COUNT(patch);
    for (size_t j = 0; j < segments && start < L; j++) {
        const double *s = segment_of(patch, j);
        double end = j + 1 == segments ? L : fmin(start + s[LENGTH], L);
        for (int i = 0; i < count; i++) {
            const Piece *q = &pieces[i];
            double left = fmax(start, q->start), right = fmin(end, q->end), slope, z1, slope1;
            if (!(right > left)) continue;
            if (q->rate == 0.0 && q->a1 == 0.0 && q->a2 == 0.0 && q->a3 == 0.0 && left == start &&
                right - left == s[LENGTH]) {
                total += q->a0 * segment_integral(s); /* a whole segment, constant weight */
                continue;
            }
            slope = slope_of(s);
            shifted(s, slope, left - start, &z1, &slope1);
            total =
                add_overlap_integral(total, q, left - q->start, z1, slope1, s[EXPONENT] * (right - left), right - left);
        }
        start = end;
    }
    return total;
}

double weight_total(const Piece *pieces, int count, double L) {
    double flat[1 + FIELDS] = {1.0, 1.0, 1.0, L, 0.0, 0.5}; /* one segment, z = 1 */
    return weighted_integral(flat, L, pieces, count);
}

double patch_force(const double *patch, BeltRates rates, double L, const Piece *pieces, int count, double sigma0,
                   double sigma1, double sigma2, double total, double *z) {
    double outflow = 0.0;
    *z = weighted_integral(patch, L, pieces, count);
    if (rates.c > 0.0) {
        Piece derivative[MAX_PIECES];
        int used = 0;
        for (int i = 0; i < count; i++) {
            Piece d = piece_derivative(&pieces[i]);
            if (!piece_is_zero(&d)) derivative[used++] = d;
        }
        outflow = rates.c * (piece_at(&pieces[count - 1], L) * exit_value(patch, L) -
                             weighted_integral(patch, L, derivative, used));
    }
    return sigma0 * *z + sigma1 * (rates.vr * total - rates.a * *z - outflow) + sigma2 * rates.vr * total;
}

void patch_advance(double L, BeltRates rates, double *patch, double h) {
    double decay = exp(-rates.a * h), weights[3], gain, start = 0.0, travel = rates.c * h;
    size_t count = COUNT(patch), kept = 0;
    relaxation_integrals(rates.a, h, weights);
    gain = rates.vr * weights[0];
    for (size_t j = 0; j < count; j++) {
        double *s = segment(patch, j);
        s[Z_LEAD] = s[Z_LEAD] * decay + gain;
        s[Z_TRAIL] = s[Z_TRAIL] * decay + gain;
        if (start < L - travel) kept = j + 1; /* the leading end is still in the patch */
        start += s[LENGTH];
    }
    if (travel > 0.0) {
        double length = fmin(travel, L), *s = segment(patch, 0);
        relaxation_integrals(rates.a, fmin(h, L / rates.c), weights); /* the age of the oldest new bristle */
        memmove(segment(patch, 1), s, FIELDS * kept * sizeof(double));
        s[Z_LEAD] = 0.0;
        s[Z_TRAIL] = rates.vr * weights[0];
        s[LENGTH] = length;
        s[EXPONENT] = rates.exponent;
        s[WEIGHT] = segment_weight(rates.exponent, length);
        patch[0] = (double)(kept + 1);
    }
}

double patch_steepest_rate(const double *patch, BeltRates rates, double L, const Piece *pieces, int count) {
    double steepest = 0.0, rate = 0.0, start = 0.0;
    for (size_t j = 0; j < COUNT(patch); j++) {
        if (start < L) steepest = fmax(steepest, segment_of(patch, j)[EXPONENT]);
        start += segment_of(patch, j)[LENGTH];
    }
    for (int i = 0; i < count; i++) rate = fmax(rate, pieces[i].rate);
    return rates.a + rates.c * (rate + steepest);
}

/* The first moment after t at which a segment end crosses the end of a piece (a kink in time), or h. */
static double next_kink(const double *patch, double c, const Piece *pieces, int count, double t, double h) {
    double next = h, start = 0.0;
    if (!(c > 0.0)) return h;
    for (size_t j = 0; j < COUNT(patch); j++) {
        for (int i = 0; i < count; i++) {
            double kink = (pieces[i].end - start) / c;
            if (pieces[i].end > start && kink > t && kink < next) next = kink;
        }
        start += segment_of(patch, j)[LENGTH];
    }
    return next;
}

/* adds the 12-point Gauss-Legendre integral over [left, right] of the values to totals */
static void gauss_piece(TimeValues evaluate, void *context, int outputs, double left, double right, double *totals) {
    double values[4];
    for (int k = 0; k < 12; k++) {
        evaluate(context, left + GAUSS_LEGENDRE_12_NODES[k] * (right - left), values);
        for (int i = 0; i < outputs; i++) totals[i] += GAUSS_LEGENDRE_12_WEIGHTS[k] * (right - left) * values[i];
    }
}

void time_quadrature(const double *patch, double c, const Piece *pieces, int count, double h, double scale,
                     TimeValues evaluate, void *context, int outputs, double *means, double *used) {
    double t0 = 0.0, width = scale > 0.0 ? 1.0 / scale : INFINITY;
    for (int i = 0; i < outputs; i++) means[i] = 0.0;
    while (t0 < h) {
        double t1 = next_kink(patch, c, pieces, count, t0, h), middle = 0.5 * (t0 + t1), offsets[1100];
        int n = 0; /* offsets width*(2^i - 1), i >= 1, below the middle: < 1100 for any finite doubles */
        for (double offset = width; t0 + offset < middle && n < 1100; offset = 2.0 * offset + width)
            offsets[n++] = offset;
        *used += n == 0 ? 1.0 : 2.0 * n + 2.0;
        if (n == 0) {
            gauss_piece(evaluate, context, outputs, t0, t1, means);
        } else { /* left to right, as the Python model sums them */
            gauss_piece(evaluate, context, outputs, t0, t0 + offsets[0], means);
            for (int i = 1; i < n; i++)
                gauss_piece(evaluate, context, outputs, t0 + offsets[i - 1], t0 + offsets[i], means);
            gauss_piece(evaluate, context, outputs, t0 + offsets[n - 1], middle, means);
            gauss_piece(evaluate, context, outputs, middle, t1 - offsets[n - 1], means);
            for (int i = n - 1; i > 0; i--)
                gauss_piece(evaluate, context, outputs, t1 - offsets[i], t1 - offsets[i - 1], means);
            gauss_piece(evaluate, context, outputs, t1 - offsets[0], t1, means);
        }
        t0 = t1;
    }
    for (int i = 0; i < outputs; i++) means[i] /= h;
}
