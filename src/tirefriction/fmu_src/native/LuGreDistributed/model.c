/* Distributed LuGre friction over the contact patch (tirefriction.models.distributed), normalized by Fn:
 *   dz/dt + c*dz/dzeta = vr - a*z,  z(0, t) = 0,  c = |r*omega|,  a = theta*sigma0*|vr|/g(vr)
 *   F/Fn = integral of q*(sigma0*z + sigma1(vr)*dz/dt) + sigma2*vr  (q: the normal pressure)
 *   sigma1(vr) = sigma1*exp(-(vr/v_d)^2) (v_d = 0: sigma1)
 * The state is one patch of material segments (patch.h): every bristle advanced exactly, F and its
 * step mean closed forms on the segments (a Gauss-Legendre quadrature in time for a non-uniform pressure). */
#include <math.h>
#include <string.h>

#include "config.h"
#include "friction.h"
#include "model.h"
#include "numerics.h"
#include "patch.h"

#define P(name) values[VR_##name]

size_t law_state_size(const double *values) { return patch_size(values); }

/* scratch for the states inside a step (the step mean of a non-uniform pressure) */
size_t law_work_size(const double *values) { return patch_size(values); }

size_t law_state_used(const double *values, const double *state) { return patch_used(values, state); }

void law_initial_state(const double *values, double *state) { patch_at_rest(values, state); }

int law_state_valid(const double *values, const double *state) { return patch_valid(values, state); }

static BeltRates rates_of(const double *values) {
    double vr = relative_velocity(P(v), P(omega), P(r));
    return belt_rates(vr, bristle_decay_rate(vr, P(sigma0), P(mu_c), P(mu_s), P(v_s), P(alpha), P(theta)),
                      fabs(P(r) * P(omega)));
}

static double force(const double *values, BeltRates rates, const double *state, const Piece *pieces, int count,
                    double *z) {
    return patch_force(state, rates, P(L), pieces, count, P(sigma0), bristle_damping(rates.vr, P(sigma1), P(v_d)),
                       P(sigma2), 1.0, z);
}

/* F/Fn at tau into the step (time_quadrature's values) */
typedef struct {
    const double *values, *state;
    double *work;
    BeltRates rates;
    const Piece *pieces;
    int count;
} Inside;

static void force_inside(void *context, double tau, double *out) {
    const Inside *in = context;
    double z;
    memcpy(in->work, in->state, patch_used(in->values, in->state) * sizeof(double));
    patch_advance(in->values[VR_L], in->rates, in->work, tau);
    out[0] = force(in->values, in->rates, in->work, in->pieces, in->count, &z);
}

double law_step(const double *values, double *state, double *work, double h, double *cost) {
    BeltRates rates = rates_of(values);
    double L = P(L), mu_mean, quadrature_pieces = 0.0;
    Piece pieces[MAX_PIECES];
    int count = pressure_pieces(values, pieces);
    patch_lengthen(values, state);
    if ((int)P(pressure) == UNIFORM) {
        double integral, flux;
        mu_mean = patch_uniform_mean(state, rates, h, L, P(sigma0), bristle_damping(rates.vr, P(sigma1), P(v_d)),
                                     P(sigma2), &integral, &flux);
    } else {
        Inside inside = {values, state, work, rates, pieces, count};
        time_quadrature(state, rates.c, pieces, count, h, patch_steepest_rate(state, rates, L, pieces, count),
                        force_inside, &inside, 1, &mu_mean, &quadrature_pieces);
    }
    /* the segments visited: once, and at each quadrature node to advance them and in two weighted integrals */
    *cost += state[0] * (1.0 + 12.0 * quadrature_pieces * (1.0 + 2.0 * count));
    patch_advance(L, rates, state, h);
    if (patch_front_merges(values, state, rates.c * h)) patch_merge_front(state);
    return mu_mean;
}

void law_friction(const double *values, const double *state, double *work, double *z, double *mu) {
    Piece pieces[MAX_PIECES];
    int count = pressure_pieces(values, pieces);
    (void)work;
    *mu = force(values, rates_of(values), state, pieces, count, z);
}
