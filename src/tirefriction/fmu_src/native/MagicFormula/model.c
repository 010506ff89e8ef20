/* Magic Formula longitudinal pure-slip force with a relaxation-length transient
 * (tirefriction.models.magic_formula), normalized by the load:
 *   du/dt = vr - |v|*u/sigma,  kappa' = u/sigma,  F/Fn = Fx(kappa', Fz)/Fz*share,  Fz = Fn clamped to [0, FZMAX],
 *   share = FZMAX/Fn above FZMAX (the force stays at FZMAX's), else 1
 *   Fx/Fz = mux*sin(Cx*atan(Bx*kx - Ex*(Bx*kx - atan(Bx*kx)))) + PVX1 + PVX2*dfz,
 *   kx = kappa' clamped to [KPUMIN, KPUMAX] + SHx, the pressure factors of Kx and mux at
 *   dpi = (INFLPRES clamped to [PRESMIN, PRESMAX] - NOMPRES)/NOMPRES
 * For held inputs u(h) = u0*exp(-a*h) + vr*h*phi1(a*h), a = |v|/sigma, exactly; the step mean of F
 * is 12-point Gauss-Legendre in time on pieces spanning at most 0.5 of asinh(Bx*kx), kx = kappa' + SHx,
 * growing from 1/a by doubling, and cut where kappa' reaches KPUMIN or KPUMAX. */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "config.h"
#include "friction.h"
#include "numerics.h"

#define P(name) values[VR_##name]
#define XI_PIECE 0.5
#define MAX_OFFSETS 1100 /* graded offsets width*(2^i - 1) below h/2: < 1100 for any finite doubles */
/* 0, the graded cuts (2*MAX_OFFSETS + 1), the slip cuts (<= 2*asinh(DBL_MAX)/XI_PIECE + 1 = 2843),
 * the two slip limits and h */
#define MAX_CUTS (2 * MAX_OFFSETS + 2852)

size_t law_state_size(const double *values) {
    (void)values;
    return 1;
}

size_t law_work_size(const double *values) {
    (void)values;
    return MAX_CUTS;
}

size_t law_state_used(const double *values, const double *state) {
    (void)values, (void)state;
    return 1;
}

void law_initial_state(const double *values, double *state) { (void)values, (void)state; } /* u = 0 */

static double load_change(const double *values, double Fz) { return Fz / P(FNOMIN) - 1.0; }

/* dpi = (p - NOMPRES)/NOMPRES at p = INFLPRES clamped to [PRESMIN, PRESMAX] */
static double pressure_change(const double *values) {
    return (fmin(fmax(P(INFLPRES), P(PRESMIN)), P(PRESMAX)) - P(NOMPRES)) / P(NOMPRES);
}

/* the pressure factors of Kx (1 + PPX1*dpi + PPX2*dpi^2) and of mux (1 + PPX3*dpi + PPX4*dpi^2) */
static void pressure_factors(const double *values, double *stiffness, double *friction) {
    double dpi = pressure_change(values);
    *stiffness = 1.0 + P(PPX1) * dpi + P(PPX2) * dpi * dpi;
    *friction = 1.0 + P(PPX3) * dpi + P(PPX4) * dpi * dpi;
}

/* Bx at the load Fz (Cx = PCX1, mux = (PDX1 + PDX2*dfz)*the pressure factor) */
static double shape_B(const double *values, double Fz, double *mux) {
    double dfz = load_change(values, Fz), stiffness, friction;
    pressure_factors(values, &stiffness, &friction);
    *mux = (P(PDX1) + P(PDX2) * dfz) * friction;
    return (P(PKX1) + P(PKX2) * dfz) * exp(P(PKX3) * dfz) * stiffness / (P(PCX1) * *mux);
}

static double magic_formula_mu(const double *values, double kappa, double Fz) {
    double dfz = load_change(values, Fz), mux, B = shape_B(values, Fz, &mux);
    double kx = fmin(fmax(kappa, P(KPUMIN)), P(KPUMAX)) + P(PHX1) + P(PHX2) * dfz;
    double sign = (double)((kx > 0.0) - (kx < 0.0));
    double E = fmin((P(PEX1) + P(PEX2) * dfz + P(PEX3) * dfz * dfz) * (1.0 - P(PEX4) * sign), 1.0);
    double Bk = B * kx;
    /* Bk - E*(Bk - atan(Bk)), written so that it has its limit at kappa = +-inf */
    double inner = (E != 1.0 ? (1.0 - E) * Bk : 0.0) + E * atan(Bk);
    return mux * sin(P(PCX1) * atan(inner)) + P(PVX1) + P(PVX2) * dfz;
}

static double coefficient_load(const double *values) { return fmin(fmax(P(Fn), 0.0), P(FZMAX)); }

/* magic_formula.load_share: Fz/Fn above FZMAX, else 1 */
static double load_share(const double *values) { return P(Fn) > P(FZMAX) ? P(FZMAX) / P(Fn) : 1.0; }

/* u(t) on the step */
static double deflection_at(double u0, double vr, double a, double t) {
    double weights[3];
    if (a == 0.0) return u0 + vr * t;
    relaxation_integrals(a, t, weights);
    return u0 * exp(-a * t) + vr * weights[0];
}

/* the time the deflection reaches target, or -1 where it does not (u is monotone in t) */
static double crossing_time(double target, double u0, double vr, double a) {
    double ratio;
    if (a == 0.0) return vr != 0.0 ? (target - u0) / vr : -1.0;
    if (u0 == vr / a) return -1.0;
    ratio = (target - vr / a) / (u0 - vr / a); /* exp(-a*t), in (0, 1) but for rounding */
    return ratio > 0.0 && ratio < 1.0 ? -log(ratio) / a : -1.0;
}

static int ascending(const void *x, const void *y) {
    double a = *(const double *)x, b = *(const double *)y;
    return (a > b) - (a < b);
}

double law_step(const double *values, double *state, double *work, double h, double *cost) {
    double sigma = P(relaxation_length), Fz = coefficient_load(values), u = state[0];
    double vr = relative_velocity(P(v), P(omega), P(r)), a = fabs(P(v)) / sigma, weights[3], mux, B, mean = 0.0;
    size_t n = 0;
    relaxation_integrals(a, h, weights);
    B = shape_B(values, Fz, &mux); /* within [B_RANGE_LOW, B_RANGE_HIGH]: law_cross_check */
    work[n++] = 0.0;
    if (a > 0.0) { /* numerics.graded_cuts(0, h, 1/a) without its end h */
        double width = 1.0 / a, middle = 0.5 * h, offsets[MAX_OFFSETS];
        size_t count = 0;
        for (double offset = width; offset < middle && count < MAX_OFFSETS; offset = 2.0 * offset + width)
            offsets[count++] = offset;
        if (count > 0) {
            for (size_t i = 0; i < count; i++) work[n++] = offsets[i];
            work[n++] = middle;
            for (size_t i = count; i-- > 0;) work[n++] = h - offsets[i];
        }
    }
    if (vr != 0.0 || (a > 0.0 && u != 0.0)) {
        /* the times where asinh(B*kx), kx = kappa' + SHx, passes a multiple of XI_PIECE, and where
         * kappa' reaches KPUMIN or KPUMAX */
        double shift = P(PHX1) + P(PHX2) * load_change(values, Fz), limit = asinh(DBL_MAX), ends[2];
        for (int i = 0; i < 2; i++) {
            double xi = asinh(B * (deflection_at(u, vr, a, i == 0 ? 0.0 : h) / sigma + shift));
            ends[i] = isnan(xi) ? 0.0 : fmin(fmax(xi, -limit), limit);
        }
        for (double k = floor(fmin(ends[0], ends[1]) / XI_PIECE) + 1.0;
             k < ceil(fmax(ends[0], ends[1]) / XI_PIECE) && n < MAX_CUTS - 3; k += 1.0) {
            double t =
                crossing_time((sinh(k * XI_PIECE) / B - shift) * sigma, u, vr, a); /* the deflection at that slip */
            if (t > 0.0 && t < h) work[n++] = t;
        }
        for (int i = 0; i < 2; i++) {
            double t = crossing_time((i == 0 ? P(KPUMIN) : P(KPUMAX)) * sigma, u, vr, a);
            if (t > 0.0 && t < h) work[n++] = t;
        }
    }
    qsort(work, n, sizeof(double), ascending);
    work[n++] = h;
    for (size_t i = 0; i + 1 < n; i++) {
        double left = work[i], right = work[i + 1], share = (right - left) / h; /* a sum of shares does not overflow */
        if (right == left) continue; /* a cut listed twice (the Python set holds it once) */
        *cost += 12.0; /* the formula's evaluations */
        for (int k = 0; k < 12; k++) {
            double t = left + GAUSS_LEGENDRE_12_NODES[k] * (right - left);
            mean +=
                GAUSS_LEGENDRE_12_WEIGHTS[k] * share * magic_formula_mu(values, deflection_at(u, vr, a, t) / sigma, Fz);
        }
    }
    state[0] = u * exp(-a * h) + vr * weights[0];
    return mean * load_share(values);
}

void law_friction(const double *values, const double *state, double *work, double *z, double *mu) {
    (void)work;
    *z = state[0];
    *mu = magic_formula_mu(values, state[0] / P(relaxation_length), coefficient_load(values)) * load_share(values);
}

/* each range of the data must be a range */
static int range_check(const double *values, char *message, size_t size) {
    static const char *names[3][2] = {{"FZMIN", "FZMAX"}, {"KPUMIN", "KPUMAX"}, {"PRESMIN", "PRESMAX"}};
    double ranges[3][2] = {{P(FZMIN), P(FZMAX)}, {P(KPUMIN), P(KPUMAX)}, {P(PRESMIN), P(PRESMAX)}};
    char low[32], high[32];
    for (int i = 0; i < 3; i++) {
        if (!(ranges[i][0] < ranges[i][1])) {
            snprintf(message, size, CHECK_DATA_RANGE, names[i][0], format_number(ranges[i][0], low), names[i][1],
                     format_number(ranges[i][1], high));
            return 1;
        }
    }
    return 0;
}

int law_cross_check(const double *values, char *message, size_t size) {
    double ends[2] = {-1.0, P(FZMAX) / P(FNOMIN) - 1.0}, stiffness[2], friction[2], growth[2], lowest, highest;
    double pressure[2], dpi = pressure_change(values);
    char number[32], load[32], other[32], at_fzmax[64];
    if (range_check(values, message, size)) return 1;
    pressure_factors(values, &pressure[0], &pressure[1]);
    for (int i = 0; i < 2; i++) {
        if (!(pressure[i] > 0.0)) {
            snprintf(message, size, CHECK_PRESSURE_FACTOR, i == 0 ? "Kx" : "mux",
                     i == 0 ? "PPX1*dpi + PPX2" : "PPX3*dpi + PPX4", format_number(pressure[i], number),
                     format_number(dpi, other), format_number(P(INFLPRES), load));
            return 1;
        }
    }
    for (int i = 0; i < 2; i++) {
        const char *where = i == 0 ? CHECK_AT_NO_LOAD : at_fzmax;
        if (i == 1) snprintf(at_fzmax, sizeof(at_fzmax), CHECK_AT_FZMAX, format_number(P(FZMAX), load));
        friction[i] = P(PDX1) + P(PDX2) * ends[i];
        stiffness[i] = P(PKX1) + P(PKX2) * ends[i];
        growth[i] = P(PKX3) * ends[i];
        if (!(friction[i] > 0.0)) {
            snprintf(message, size, CHECK_FRICTION_POSITIVE, format_number(friction[i], number), where);
            return 1;
        }
        if (!(stiffness[i] > 0.0)) {
            snprintf(message, size, CHECK_STIFFNESS_POSITIVE, where, format_number(stiffness[i], number));
            return 1;
        }
        if (!(fabs(growth[i]) <= GROWTH_LIMIT)) {
            snprintf(message, size, CHECK_GROWTH_RANGE, format_number(growth[i], number), where);
            return 1;
        }
    }
    for (int i = 0; i < 2; i++) stiffness[i] *= pressure[0], friction[i] *= pressure[1];
    highest =
        fmax(stiffness[0], stiffness[1]) * exp(fmax(growth[0], growth[1])) / (P(PCX1) * fmin(friction[0], friction[1]));
    lowest =
        fmin(stiffness[0], stiffness[1]) * exp(fmin(growth[0], growth[1])) / (P(PCX1) * fmax(friction[0], friction[1]));
    if (!(lowest >= B_RANGE_LOW && highest <= B_RANGE_HIGH)) {
        snprintf(message, size, CHECK_SHAPE_RANGE, format_number(lowest, number), format_number(highest, other));
        return 1;
    }
    return 0;
}

/* the first of: Fn above FZMAX or below FZMIN, the pressure outside its range, off rest the slip
 * outside [KPUMIN, KPUMAX] where omega is an input (the lifted wheel is friction_checks.c's, between
 * the load and the pressure) */
int law_input_warning(const double *values, char *message, size_t size) {
    char first[32], second[32], third[32];
    double v = P(v), vr, kappa;
    if (P(Fn) > P(FZMAX)) {
        snprintf(message, size, "Fn = %s > FZMAX = %s: the force is that at FZMAX (beyond the tire data)",
                 format_number(P(Fn), first), format_number(P(FZMAX), second));
        return 1;
    }
    if (P(Fn) > 0.0 && P(Fn) < P(FZMIN)) {
        snprintf(message, size, "Fn = %s < FZMIN = %s: the formula is extrapolated below the tire data's loads",
                 format_number(P(Fn), first), format_number(P(FZMIN), second));
        return 1;
    }
    if (P(Fn) < 0.0) return 0;
    if (!(P(INFLPRES) >= P(PRESMIN) && P(INFLPRES) <= P(PRESMAX))) {
        snprintf(
            message, size, "INFLPRES = %s Pa is outside [PRESMIN, PRESMAX] = [%s, %s]: the pressure is clamped to it",
            format_number(P(INFLPRES), first), format_number(P(PRESMIN), second), format_number(P(PRESMAX), third));
        return 1;
    }
    /* the corner module's omega is its state, not an input: no slip warning there; at rest F = 0 */
    if (VR_omega >= N_INPUTS || (fabs(v) <= REST_SPEED && fabs(P(omega)) <= REST_SPEED)) return 0;
    vr = relative_velocity(v, P(omega), P(r));
    kappa = v != 0.0 ? vr / fabs(v) : copysign(INFINITY, vr);
    if (kappa < P(KPUMIN) || kappa > P(KPUMAX)) {
        int low = kappa < P(KPUMIN);
        char limit[32];
        snprintf(message, size,
                 "the slip kappa = vr/|v| = %s is outside [KPUMIN, KPUMAX] = [%s, %s]: "
                 "the force is that at %s = %s",
                 format_number(kappa, first), format_number(P(KPUMIN), second), format_number(P(KPUMAX), third),
                 low ? "KPUMIN" : "KPUMAX", format_number(low ? P(KPUMIN) : P(KPUMAX), limit));
        return 1;
    }
    return 0;
}
