/* Magic Formula longitudinal pure-slip force with a relaxation-length transient
 * (tirefriction.models.magic_formula), normalized by the load:
 *   du/dt = vr - |v|*u/sigma,  kappa' = u/sigma,  F/Fn = Fx(kappa', Fz)/Fz,  Fz = Fn clamped to [0, FZMAX]
 *   Fx/Fz = mux*sin(Cx*atan(Bx*kx - Ex*(Bx*kx - atan(Bx*kx)))) + PVX1 + PVX2*dfz,  kx = kappa' + SHx
 * For held inputs u(h) = u0*exp(-a*h) + vr*h*phi1(a*h), a = |v|/sigma, exactly; the step mean of F
 * is 12-point Gauss-Legendre in time on pieces spanning at most 0.5 of asinh(Bx*kx), kx = kappa' + SHx,
 * and growing from 1/a by doubling. */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "config.h"
#include "friction.h"
#include "numerics.h"

#define P(name) values[VR_##name]
#define XI_PIECE 0.5
#define MAX_OFFSETS 1100  /* graded offsets width*(2^i - 1) below h/2: < 1100 for any finite doubles */
/* 0, the graded cuts (2*MAX_OFFSETS + 1), the slip cuts (<= 2*asinh(DBL_MAX)/XI_PIECE + 1 = 2843) and h */
#define MAX_CUTS (2 * MAX_OFFSETS + 2850)

size_t law_state_size(const double *values) { (void)values; return 1; }

size_t law_work_size(const double *values) { (void)values; return MAX_CUTS; }

size_t law_state_used(const double *values, const double *state) { (void)values, (void)state; return 1; }

void law_initial_state(const double *values, double *state) { (void)values, (void)state; }  /* u = 0 */

static double load_change(const double *values, double Fz) { return Fz / P(FNOMIN) - 1.0; }

/* Bx at the load Fz (Cx = PCX1, mux = PDX1 + PDX2*dfz) */
static double shape_B(const double *values, double Fz, double *mux) {
    double dfz = load_change(values, Fz);
    *mux = P(PDX1) + P(PDX2) * dfz;
    return (P(PKX1) + P(PKX2) * dfz) * exp(P(PKX3) * dfz) / (P(PCX1) * *mux);
}

static double magic_formula_mu(const double *values, double kappa, double Fz) {
    double dfz = load_change(values, Fz), mux, B = shape_B(values, Fz, &mux);
    double kx = kappa + P(PHX1) + P(PHX2) * dfz;
    double sign = (double)((kx > 0.0) - (kx < 0.0));
    double E = fmin((P(PEX1) + P(PEX2) * dfz + P(PEX3) * dfz * dfz) * (1.0 - P(PEX4) * sign), 1.0);
    double Bk = B * kx;
    /* Bk - E*(Bk - atan(Bk)), written so that it has its limit at kappa = +-inf */
    double inner = (E != 1.0 ? (1.0 - E) * Bk : 0.0) + E * atan(Bk);
    return mux * sin(P(PCX1) * atan(inner)) + P(PVX1) + P(PVX2) * dfz;
}

static double coefficient_load(const double *values) { return fmin(fmax(P(Fn), 0.0), P(FZMAX)); }

/* u(t) on the step */
static double deflection_at(double u0, double vr, double a, double t) {
    double weights[3];
    if (a == 0.0) return u0 + vr * t;
    relaxation_integrals(a, t, weights);
    return u0 * exp(-a * t) + vr * weights[0];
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
    B = shape_B(values, Fz, &mux);  /* within [1e-100, 1e100]: law_cross_check */
    work[n++] = 0.0;
    if (a > 0.0) {  /* numerics.graded_cuts(0, h, 1/a) without its end h */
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
        /* the times where asinh(B*kx), kx = kappa' + SHx, passes a multiple of XI_PIECE */
        double shift = P(PHX1) + P(PHX2) * load_change(values, Fz), limit = asinh(DBL_MAX), ends[2];
        for (int i = 0; i < 2; i++) {
            double xi = asinh(B * (deflection_at(u, vr, a, i == 0 ? 0.0 : h) / sigma + shift));
            ends[i] = isnan(xi) ? 0.0 : fmin(fmax(xi, -limit), limit);
        }
        for (double k = floor(fmin(ends[0], ends[1]) / XI_PIECE) + 1.0;
             k < ceil(fmax(ends[0], ends[1]) / XI_PIECE) && n < MAX_CUTS - 1; k += 1.0) {
            double target = (sinh(k * XI_PIECE) / B - shift) * sigma, t = -1.0;  /* the deflection at that slip */
            if (a == 0.0) {
                t = (target - u) / vr;
            } else if (u != vr / a) {
                double ratio = (target - vr / a) / (u - vr / a);  /* exp(-a*t), in (0, 1) but for rounding */
                if (ratio > 0.0 && ratio < 1.0) t = -log(ratio) / a;
            }
            if (t > 0.0 && t < h) work[n++] = t;
        }
    }
    qsort(work, n, sizeof(double), ascending);
    work[n++] = h;
    for (size_t i = 0; i + 1 < n; i++) {
        double left = work[i], right = work[i + 1], share = (right - left) / h;  /* a sum of shares does not overflow */
        if (right == left) continue;  /* a cut listed twice (the Python set holds it once) */
        *cost += 12.0;  /* the formula's evaluations */
        for (int k = 0; k < 12; k++) {
            double t = left + GAUSS_LEGENDRE_12_NODES[k] * (right - left);
            mean += GAUSS_LEGENDRE_12_WEIGHTS[k] * share * magic_formula_mu(values, deflection_at(u, vr, a, t) / sigma, Fz);
        }
    }
    state[0] = u * exp(-a * h) + vr * weights[0];
    return mean;
}

void law_friction(const double *values, const double *state, double *work, double *z, double *mu) {
    (void)work;
    *z = state[0];
    *mu = magic_formula_mu(values, state[0] / P(relaxation_length), coefficient_load(values));
}

int law_cross_check(const double *values, char *message, size_t size) {
    double ends[2] = {-1.0, P(FZMAX) / P(FNOMIN) - 1.0}, stiffness[2], friction[2], growth[2], lowest, highest;
    char number[32], load[32], other[32];
    for (int i = 0; i < 2; i++) {
        const char *where = i == 0 ? "Fz = 0" : "Fz = FZMAX = ";
        const char *value = i == 0 ? "" : format_number(P(FZMAX), load);
        const char *unit = i == 0 ? "" : " N";
        friction[i] = P(PDX1) + P(PDX2) * ends[i];
        stiffness[i] = P(PKX1) + P(PKX2) * ends[i];
        growth[i] = P(PKX3) * ends[i];
        if (!(friction[i] > 0.0)) {
            snprintf(message, size, "mux = PDX1 + PDX2*dfz = %s must be > 0 at %s%s%s",
                     format_number(friction[i], number), where, value, unit);
            return 1;
        }
        if (!(stiffness[i] > 0.0)) {
            snprintf(message, size, "Kx/Fz = (PKX1 + PKX2*dfz)*exp(PKX3*dfz) must be > 0 at %s%s%s "
                     "(PKX1 + PKX2*dfz = %s)", where, value, unit, format_number(stiffness[i], number));
            return 1;
        }
        if (!(fabs(growth[i]) <= 230.0)) {
            snprintf(message, size, "PKX3*dfz = %s must be within [-230, 230] at %s%s%s",
                     format_number(growth[i], number), where, value, unit);
            return 1;
        }
    }
    highest = fmax(stiffness[0], stiffness[1]) * exp(fmax(growth[0], growth[1])) / (P(PCX1) * fmin(friction[0], friction[1]));
    lowest = fmin(stiffness[0], stiffness[1]) * exp(fmin(growth[0], growth[1])) / (P(PCX1) * fmax(friction[0], friction[1]));
    if (!(lowest >= 1e-100 && highest <= 1e100)) {
        snprintf(message, size, "Bx = Kx/(Cx*Dx) must stay within [1e-100, 1e+100] over the load range [0, FZMAX]: "
                 "it may reach %s to %s", format_number(lowest, number), format_number(highest, other));
        return 1;
    }
    return 0;
}

int law_input_warning(const double *values, char *message, size_t size) {
    char Fn[32], FZMAX[32];
    if (!(P(Fn) > P(FZMAX))) return 0;
    snprintf(message, size, "Fn = %s > FZMAX = %s: the coefficients are those at FZMAX (beyond the tire data)",
             format_number(P(Fn), Fn), format_number(P(FZMAX), FZMAX));
    return 1;
}
