/* Distributed 2D LuGre friction with the aligning moment (tirefriction.models.distributed2d), normalized by Fn:
 *   dz_i/dt + c*dz_i/dzeta = vr_i - C_i*z_i,  z_i(0, t) = 0,  i = x, y,  c = |r*omega|
 *   vr = (r*omega - v, -v_y),  C_i the decay rates of the coupled Stribeck function (combined_slip.c)
 *   Fx/Fn = integral of q*(sigma0*z_x + sigma1(vr)*dz_x/dt) + sigma2*vr_x, Fy/Fn alike with the _y parameters
 *   Mz/Fn = integral of q*x*(sigma0_y*z_y + sigma1_y(vr)*dz_y/dt + sigma2_y*vr_y),  x = sgn(r*omega)*(L/2 - zeta)
 * Each field is a patch of material segments (patch.h) on the same segments.  The step mean of Mz
 * (uniform pressure) from the moment identity of W = integral of (L/2 - zeta)*z_y/L,
 *   C_y*h*mean(W) = h*mean(c*z_y(L))/2 - c*h*mean(I)/L - (W(h) - W(0)),  I = integral of z_y,
 * where it keeps its digits; else, and for the other pressures, a quadrature in time.
 * State: the longitudinal patch, then the lateral one right after its used part (the same count);
 * the FMU around it: combined_slip.c. */
#include <math.h>
#include <string.h>

#include "combined_slip.h"
#include "config.h"
#include "model.h"
#include "numerics.h"
#include "patch.h"

#define P(name) values[VR_##name]
#define MOMENT_IDENTITY_LOSS 1e3 /* tirefriction.models.distributed2d.MOMENT_IDENTITY_LOSS */

typedef struct {
    BeltRates x, y;
    double side, damping_x, damping_y; /* side: sgn(r*omega), +1 at omega = 0 */
} Rates;

typedef struct {
    Piece pressure[MAX_PIECES], moment[MAX_PIECES];
    int count;
    double moment_total; /* integral of q*(L/2 - zeta) [m] */
} Weights;

size_t law2d_state_size(const double *values) { return 2 * patch_size(values); }

/* the lateral patch at the start and at the end of a step, and the two patches inside it (the
 * quadrature in time) */
size_t law2d_work_size(const double *values) { return 4 * patch_size(values); }

/* both patches, the same count: twice the longitudinal one's (reads only the count) */
size_t law2d_state_used(const double *values, const double *state) { return 2 * patch_used(values, state); }

static const double *lateral_of(const double *values, const double *state) { return state + patch_used(values, state); }

void law2d_initial_state(const double *values, double *state) {
    patch_at_rest(values, state);
    patch_at_rest(values, state + patch_used(values, state));
}

/* two valid patches on the same segments (the layer has checked the size of both) */
int law2d_state_valid(const double *values, const double *state) {
    const double *y = lateral_of(values, state);
    size_t used = patch_used(values, state);
    if (!patch_valid(values, state) || y[0] != state[0] || !patch_valid(values, y)) return 0;
    for (size_t k = 1 + LENGTH; k < used; k += FIELDS)
        if (state[k] != y[k]) return 0;
    return 1;
}

static Rates rates_of(const double *values) {
    DecayRates d = decay_rates(values);
    Rates q;
    double c = fabs(P(r) * P(omega));
    if (c > 0.0 && !isfinite(fmax(d.C_x, d.C_y) / c * patch_max_length())) c = 0.0; /* one belt for both */
    q.x = belt_rates(d.vr_x, d.C_x, c);
    q.y = belt_rates(d.vr_y, d.C_y, c);
    q.side = P(r) * P(omega) < 0.0 ? -1.0 : 1.0;
    q.damping_x = bristle_damping(d.speed, P(sigma1), P(v_d));
    q.damping_y = bristle_damping(d.speed, P(sigma1_y), P(v_d));
    return q;
}

static Weights weights_of(const double *values) {
    Weights w;
    w.count = pressure_pieces(values, w.pressure);
    moment_pieces(w.pressure, w.count, P(L), w.moment);
    w.moment_total = weight_total(w.moment, w.count, P(L));
    return w;
}

/* the integral of q*(L/2 - zeta)*(sigma0_y*z_y + sigma1_y*dz_y/dt + sigma2_y*vr_y): Mz/Fn but its side */
static double moment_of(const double *values, const Rates *q, const Weights *w, const double *y) {
    double z;
    return patch_force(y, q->y, P(L), w->moment, w->count, P(sigma0_y), q->damping_y, P(sigma2_y), w->moment_total, &z);
}

static void forces_of(const double *values, const Rates *q, const Weights *w, const double *x, const double *y,
                      double f[3]) {
    double L = P(L), z;
    f[0] = patch_force(x, q->x, L, w->pressure, w->count, P(sigma0), q->damping_x, P(sigma2), 1.0, &z);
    f[1] = patch_force(y, q->y, L, w->pressure, w->count, P(sigma0_y), q->damping_y, P(sigma2_y), 1.0, &z);
    f[2] = q->side * moment_of(values, q, w, y);
}

void law2d_forces(const double *values, const double *state, double *work, double f[3]) {
    Rates q = rates_of(values);
    Weights w = weights_of(values);
    (void)work;
    forces_of(values, &q, &w, state, lateral_of(values, state), f);
}

/* the forces at tau into the step (time_quadrature's values) */
typedef struct {
    const double *values, *x, *y;
    double *inside_x, *inside_y;
    const Rates *q;
    const Weights *w;
} Inside;

static void forces_inside(void *context, double tau, double *out) {
    const Inside *in = context;
    memcpy(in->inside_x, in->x, patch_used(in->values, in->x) * sizeof(double));
    memcpy(in->inside_y, in->y, patch_used(in->values, in->y) * sizeof(double));
    patch_advance(in->values[VR_L], in->q->x, in->inside_x, tau);
    patch_advance(in->values[VR_L], in->q->y, in->inside_y, tau);
    forces_of(in->values, in->q, in->w, in->inside_x, in->inside_y, out);
}

/* Mz/Fn alone at tau into the step */
static void moment_inside(void *context, double tau, double *out) {
    const Inside *in = context;
    memcpy(in->inside_y, in->y, patch_used(in->values, in->y) * sizeof(double));
    patch_advance(in->values[VR_L], in->q->y, in->inside_y, tau);
    out[0] = in->q->side * moment_of(in->values, in->q, in->w, in->inside_y);
}

/* the largest |z| at a segment end of a patch */
static double largest_deflection(const double *patch) {
    double size = 0.0;
    for (size_t j = 0; j < (size_t)patch[0]; j++) {
        const double *s = patch + 1 + FIELDS * j;
        size = fmax(size, fmax(fabs(s[Z_LEAD]), fabs(s[Z_TRAIL])));
    }
    return size;
}

/* mean(W) from the moment identity (tirefriction.models.distributed2d._moment_identity_mean); 0 where
 * it would amplify the rounding of its terms, a few ulp of size*(c + L/(4*h)), more than
 * MOMENT_IDENTITY_LOSS times */
static int moment_identity_mean(const double *start, const double *end, BeltRates rates, double h, double L,
                                const Weights *w, double integral, double flux, double *W) {
    double size = fmax(largest_deflection(start), largest_deflection(end)), W0, W1;
    if (size == 0.0) {
        *W = 0.0;
        return 1;
    }
    W0 = weighted_integral(start, L, w->moment, w->count);
    W1 = weighted_integral(end, L, w->moment, w->count);
    *W = rates.a > 0.0 ? (0.5 * flux - rates.c * integral / L - (W1 - W0) / h) / rates.a : INFINITY;
    return size * (rates.c + L / (4.0 * h)) <= MOMENT_IDENTITY_LOSS * rates.a * fabs(*W);
}

void law2d_step(const double *values, double *state, double *work, double h, double means[3], double ends[3]) {
    Rates q = rates_of(values);
    Weights w = weights_of(values);
    size_t size = patch_size(values);
    double L = P(L), *x = state, *y = work, *moved_y = work + size;
    int done = 0; /* 1: the moment by the quadrature alone; 2: every mean known */
    memcpy(y, lateral_of(values, state), patch_used(values, state) * sizeof(double));
    patch_lengthen(values, x);
    patch_lengthen(values, y);
    memcpy(moved_y, y, patch_used(values, y) * sizeof(double));
    patch_advance(L, q.y, moved_y, h);
    if ((int)P(pressure) == UNIFORM) {
        double integral, flux, W;
        means[0] = patch_uniform_mean(x, q.x, h, L, P(sigma0), q.damping_x, P(sigma2), &integral, &flux);
        means[1] = patch_uniform_mean(y, q.y, h, L, P(sigma0_y), q.damping_y, P(sigma2_y), &integral, &flux);
        if (moment_identity_mean(y, moved_y, q.y, h, L, &w, integral, flux, &W)) {
            /* integral of q*x*dz_y/dt = s*(-C_y*W + c*z_y(L)/2 - c*I/L) (uniform: integral of q*x = 0) */
            double ratio = -q.y.a * W + 0.5 * flux - q.y.c * integral / L;
            means[2] = q.side * (P(sigma0_y) * W + q.damping_y * ratio);
            done = 2;
        } else {
            done = 1;
        }
    }
    if (done < 2) {
        Inside inside = {values, x, y, work + 2 * size, work + 3 * size, &q, &w};
        double used = 0.0, scale = fmax(patch_steepest_rate(x, q.x, L, w.pressure, w.count),
                                        patch_steepest_rate(y, q.y, L, w.pressure, w.count));
        if (done)
            time_quadrature(x, q.x.c, w.pressure, w.count, h, scale, moment_inside, &inside, 1, &means[2], &used);
        else
            time_quadrature(x, q.x.c, w.pressure, w.count, h, scale, forces_inside, &inside, 3, means, &used);
    }
    patch_advance(L, q.x, x, h);
    if (patch_front_merges(values, x, q.x.c * h)) {
        patch_merge_front(x);
        patch_merge_front(moved_y);
    }
    memcpy(state + patch_used(values, x), moved_y, patch_used(values, moved_y) * sizeof(double));
    forces_of(values, &q, &w, x, lateral_of(values, state), ends);
}
