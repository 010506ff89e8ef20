/* The distributed contact patch of material segments (tirefriction.models.distributed), shared by the
 * distributed models (LuGreDistributed, LuGreDistributed2D): a deflection field z(zeta) on [0, L],
 * leading edge zeta = 0, carried with the belt at c and relaxing as dz/dt = vr - a*z for held inputs.
 * A patch is the segment count, then per segment (z_lead, z_trail, length, exponent, weight) from the
 * leading edge, at most 2*N + 3 segments (material shorter than L/N is merged); its models declare
 * L, N, pressure, flat and pressure_rate. */
#ifndef TIREFRICTION_PATCH_H
#define TIREFRICTION_PATCH_H

#include <stddef.h>

enum { Z_LEAD, Z_TRAIL, LENGTH, EXPONENT, WEIGHT, FIELDS };

/* the relative velocity vr [m/s], the decay rate a [1/s], the belt speed c [m/s] and a/c [1/m] */
typedef struct {
    double vr, a, c, exponent;
} BeltRates;

/* A weight over [start, end]: (a0 + a1*u + a2*u^2 + a3*u^3)*exp(-rate*u), u = zeta - start (rate > 0
 * only with a2 = a3 = 0; tirefriction.models.pressure.Piece). */
typedef struct {
    double start, end, a0, a1, a2, a3, rate;
} Piece;
enum { UNIFORM, PARABOLIC, TRAPEZOIDAL, EXPONENTIAL, MAX_PIECES = 3 };

/* The doubles of a patch (one segment more than the capacity: a step adds one before it merges),
 * and those in use. */
size_t patch_size(const double *values);
size_t patch_used(const double *values, const double *patch);
/* Bristles at rest: one segment over the patch, z = 0. */
void patch_at_rest(const double *values, double *patch);
/* A restored patch: 1..2N+3 segments, finite values, positive lengths, exponents >= 0 and the cell
 * weights of their shapes. */
int patch_valid(const double *values, const double *patch);
/* The rates of vr, a and c; c = 0 where a/c overflows (the belt moves less than 1e-290 m/s). */
BeltRates belt_rates(double vr, double a, double c);
/* The longest segment [m] (the upper bound of L): kappa*length stays finite. */
double patch_max_length(void);

/* The pieces of the normal pressure q [1/m], and of q*(L/2 - zeta) (the weight of the first
 * moment about the patch centre); their number. */
int pressure_pieces(const double *values, Piece pieces[MAX_PIECES]);
int moment_pieces(const Piece *pieces, int count, double L, Piece moments[MAX_PIECES]);
/* The integral over [0, L] of a weight. */
double weight_total(const Piece *pieces, int count, double L);

/* Integral over [0, L] of the weight times z, in closed form. */
double weighted_integral(const double *patch, double L, const Piece *pieces, int count);
/* sigma0*Z + sigma1*(vr*total - a*Z - c*(w(L)*z(L) - integral of w'*z)) + sigma2*vr*total, Z = the
 * integral of w*z (*z), for a weight w of integral `total` (the pressure: 1). */
double patch_force(const double *patch, BeltRates rates, double L, const Piece *pieces, int count, double sigma0,
                   double sigma1, double sigma2, double total, double *z);

/* Before a step: undeflected bristles where the segments fall short of L (L raised). */
void patch_lengthen(const double *values, double *patch);
/* The means over a step h of the patch integral of z and of the outflow c*z(L, t) (uniform pressure). */
void patch_step_means(const double *patch, BeltRates rates, double h, double L, double *mean, double *flux);
/* The mean of F/Fn over the step, uniform pressure: sigma0*I/L + sigma1*(vr - a*I/L - c*z(L)/L) + sigma2*vr
 * from those means (*integral, *flux). */
double patch_uniform_mean(const double *patch, BeltRates rates, double h, double L, double sigma0, double sigma1,
                          double sigma2, double *integral, double *flux);
/* The patch after h with the inputs held, in place; the material of the step as one new segment. */
void patch_advance(double L, BeltRates rates, double *patch, double h);
/* After a step of travel c*h: whether the two leading segments are merged, and the merge. */
int patch_front_merges(const double *values, const double *patch, double travel);
void patch_merge_front(double *patch);

/* R = a + c*(rate + kappa_max) [1/s]: the fastest exponential of the patch integrals in time. */
double patch_steepest_rate(const double *patch, BeltRates rates, double L, const Piece *pieces, int count);
/* The means over [0, h] of `outputs` values evaluate(context, tau, values): 12-point Gauss-Legendre
 * between the moments a segment end of the patch crosses a piece end (kinks in time), each interval
 * cut into pieces that grow from 1/scale by doubling from both ends toward its middle
 * (tirefriction.models.distributed.time_quadrature); adds the number of pieces to *used. */
typedef void (*TimeValues)(void *context, double tau, double *values);
void time_quadrature(const double *patch, double c, const Piece *pieces, int count, double h, double scale,
                     TimeValues evaluate, void *context, int outputs, double *means, double *used);

#endif
