/* C port of tirefriction.numerics and tirefriction.kinematics (same formulas, same branches). */
#include <math.h>

#include "numerics.h"

/* (-1)^k/(k+2)!, k = 0..17: truncation < 1e-17 for x < 1 */
static const double PHI2_SERIES[18] = {
    1.0 / 2.0, -1.0 / 6.0, 1.0 / 24.0, -1.0 / 120.0, 1.0 / 720.0, -1.0 / 5040.0,
    1.0 / 40320.0, -1.0 / 362880.0, 1.0 / 3628800.0, -1.0 / 39916800.0, 1.0 / 479001600.0,
    -1.0 / 6227020800.0, 1.0 / 87178291200.0, -1.0 / 1307674368000.0,
    1.0 / 20922789888000.0, -1.0 / 355687428096000.0, 1.0 / 6402373705728000.0,
    -1.0 / 121645100408832000.0};

double phi1(double x) {
    if (x == 0.0) return 1.0;
    if (isinf(x)) return 0.0;
    return -expm1(-x) / x;
}

double phi2(double x) {
    if (x < 1.0) {
        double result = 0.0;
        for (int k = 17; k >= 0; k--) result = result * x + PHI2_SERIES[k];
        return result;
    }
    return (1.0 - phi1(x)) / x;
}

double exponential_cell_weight(double x) {
    if (isinf(x)) return 1.0;
    return phi2(x) / phi1(x);
}

double relative_velocity(double v, double omega, double r) { return r * omega - v; }

double slip_ratio(double v, double omega, double r) {
    double wheel_speed = r * omega;
    if (v == 0.0 && wheel_speed == 0.0) return 0.0;
    if (fabs(wheel_speed) <= fabs(v)) return (v - wheel_speed) / v;
    return (wheel_speed - v) / wheel_speed;
}

double stribeck(double vr, double mu_c, double mu_s, double v_s, double alpha) {
    return mu_c + (mu_s - mu_c) * exp(-pow(fabs(vr / v_s), alpha));
}

double bristle_decay_rate(double vr, double sigma0, double mu_c, double mu_s, double v_s,
                          double alpha, double theta) {
    return theta * sigma0 * fabs(vr) / stribeck(vr, mu_c, mu_s, v_s, alpha);
}
