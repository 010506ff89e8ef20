/* Distributed LuGre friction over the contact patch (tirefriction.distributed), normalized by Fn.
 * Method of lines, exponentially fitted upwind, nodes zeta_j = j*L/N:
 *   dz_j/dt = vr - a0*z_j - b*(z_j - z_{j-1}),  z_0 = 0,  b = a0/(exp(lam) - 1),  lam = a0*L/(N*c)
 * with c = |r*omega| and a0 = theta*sigma0*|vr|/g(vr).  For held inputs the matrix is lower
 * bidiagonal Toeplitz: exp(A*t) is a convolution with Poisson weights, so the step is exact in
 * time.  State: z_1..z_N and lam of the step that produced them (it selects the cell rule of
 * the patch mean).  Work: 5*N doubles. */
#include <math.h>
#include <stddef.h>

#include "config.h"
#include "friction.h"
#include "numerics.h"

#define P(name) values[VR_##name]
#define CELLS(values) ((size_t)(values)[VR_N])

typedef struct { double vr, a0, b, lam; } PatchRates;

size_t law_state_size(const double *values) { return CELLS(values) + 1; }

size_t law_work_size(const double *values) { return 5 * CELLS(values); }

static PatchRates patch_rates(const double *values) {
    PatchRates rates;
    double c = fabs(P(r) * P(omega)), cell = P(L) / P(N);
    rates.vr = relative_velocity(P(v), P(omega), P(r));
    rates.a0 = bristle_decay_rate(rates.vr, P(sigma0), P(mu_c), P(mu_s), P(v_s), P(alpha), P(theta));
    if (rates.a0 == 0.0) {
        rates.b = c / cell;
        rates.lam = 0.0;
        return rates;
    }
    rates.lam = c > 0.0 ? rates.a0 / c * cell : INFINITY;  /* a0/c first: both may be subnormal */
    if (rates.lam == 0.0) {  /* lam underflowed: b takes its limit, the plain upwind c/cell */
        rates.b = c / cell;
        return rates;
    }
    /* b = a0/(exp(lam) - 1), written so that it underflows to 0 instead of overflowing */
    rates.b = rates.a0 * exp(-rates.lam) / -expm1(-rates.lam);
    return rates;
}

/* A restored state: finite deflections and a cell shape lam >= 0 (infinite for a locked wheel). */
int model_state_valid(const double *values, const double *state) {
    return all_finite(state, CELLS(values)) && state[CELLS(values)] >= 0.0;
}

/* Mean over the patch, exact for z = A + B*exp(-lam*zeta/cell) in each cell. */
static double patch_mean(const double *z, size_t n, double lam) {
    double sum = 0.0;
    for (size_t j = 0; j + 1 < n; j++) sum += z[j];
    return (sum + exponential_cell_weight(lam) * z[n - 1]) / (double)n;
}

/* P(k+1, x) for k = 0..n-1, the regularized lower incomplete gamma function at integer orders:
 * the Poisson tail sum_{j > k} x^j*exp(-x)/j!.  Where it is below 1/2 it is summed from above
 * (no cancellation), else it is 1 - the Poisson sum up to k. */
static void poisson_tails(double x, size_t n, double *tail) {
    double below = 0.0, above = 0.0;
    size_t top;
    int needs_upper = 0;
    for (size_t k = 0; k < n; k++) {
        below += poisson_pmf((double)k, x);
        tail[k] = 1.0 - below;
        needs_upper |= below > 0.5;
    }
    if (!needs_upper) return;
    /* terms beyond top are below 1e-17 of the sum: x < n here, and for j > x they fall
     * faster than geometrically */
    top = n + 60 + (size_t)(10.0 * sqrt(x + 1.0) + x);
    for (size_t j = top; j > 0; j--) {
        above += poisson_pmf((double)j, x);  /* above = sum over i >= j */
        if (j - 1 < n && tail[j - 1] < 0.5) tail[j - 1] = above;
    }
}

/* out_j = z_ss_j + sum_{i <= j} weights_i*deviation_{j-i} */
static void convolve_deviation(const double *weights, const double *deviation, const double *z_ss,
                               size_t n, double *out) {
    size_t used = n;
    while (used > 1 && weights[used - 1] == 0.0) used--;  /* weights that underflowed */
    for (size_t j = 0; j < n; j++) {
        double sum = 0.0;
        size_t last = j < used ? j : used - 1;
        for (size_t i = 0; i <= last; i++) sum += weights[i] * deviation[j - i];
        out[j] = z_ss[j] + sum;
    }
}

/* The patch-mean deflection z_mean [m] and F/Fn of a profile z with the cell rule lam;
 * rate: n doubles of scratch for dz_j/dt. */
static void patch_friction(const double *values, PatchRates rates, const double *z, double lam,
                           double *rate, double *z_mean, double *mu) {
    size_t n = CELLS(values);
    double upstream = 0.0;
    for (size_t j = 0; j < n; j++) {
        rate[j] = rates.vr - rates.a0 * z[j] - rates.b * (z[j] - upstream);
        upstream = z[j];
    }
    *z_mean = patch_mean(z, n, lam);
    *mu = P(sigma0) * *z_mean + P(sigma1) * patch_mean(rate, n, lam) + P(sigma2) * rates.vr;
}

double law_step(const double *values, double *state, double *work, double h) {
    size_t n = CELLS(values);
    PatchRates rates = patch_rates(values);
    double *z = state, *z_ss = work, *end_weights = work + n, *mean_weights = work + 2 * n;
    double *z_mean = work + 3 * n, *deviation = work + 4 * n, decay = rates.a0 + rates.b, z_mean_value, mu_mean;
    if (rates.a0 == 0.0 && rates.b == 0.0) return P(sigma0) * patch_mean(z, n, state[n]);
    for (size_t j = 0; j < n; j++) {
        z_ss[j] = rates.a0 == 0.0 ? 0.0 : (rates.vr / rates.a0) * -expm1(-rates.lam * (j + 1.0));
        deviation[j] = z[j] - z_ss[j];
    }
    if (rates.b * h > 0.0) {
        /* exp(A*h) = exp(-a0*h)*sum_k Poisson(k; b*h)*shift^k, and its mean over the step */
        double log_ratio = log(rates.b / decay), relaxation = exp(-rates.a0 * h);
        poisson_tails(decay * h, n, mean_weights);
        for (size_t k = 0; k < n; k++) {
            end_weights[k] = relaxation * poisson_pmf((double)k, rates.b * h);
            mean_weights[k] = exp(k * log_ratio) * mean_weights[k] / (decay * h);
        }
    } else {  /* (nearly) locked wheel: no transport, every node relaxes on its own */
        for (size_t k = 0; k < n; k++) end_weights[k] = mean_weights[k] = 0.0;
        end_weights[0] = exp(-decay * h);
        mean_weights[0] = phi1(decay * h);
    }
    convolve_deviation(mean_weights, deviation, z_ss, n, z_mean);
    convolve_deviation(end_weights, deviation, z_ss, n, z);
    state[n] = rates.lam;
    /* F/Fn is affine in the profile for held inputs: its step mean is its value at the mean profile */
    patch_friction(values, rates, z_mean, rates.lam, end_weights, &z_mean_value, &mu_mean);
    return mu_mean;
}

void law_friction(const double *values, const double *state, double *work, double *z, double *mu) {
    patch_friction(values, patch_rates(values), state, state[CELLS(values)], work, z, mu);
}
