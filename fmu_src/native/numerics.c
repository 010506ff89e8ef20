/* C port of tirefriction.numerics and tirefriction.kinematics (same formulas, same branches). */
#include "rounding.h"

#include <float.h>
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

void relaxation_integrals(double a, double h, double *end_weight, double *mean_weight) {
    if (isinf(a * h)) {
        *end_weight = *mean_weight = 1.0 / a;
        return;
    }
    *end_weight = h * phi1(a * h);
    *mean_weight = h * phi2(a * h);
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

/* ln(n!) - ((n + 1/2)*ln(n) - n + ln(sqrt(2*pi))) for n = 1..15 */
static const double STIRLING_ERRORS[16] = {
    0.0, 0.08106146679532726, 0.0413406959554093, 0.02767792568499834, 0.020790672103765093,
    0.016644691189821193, 0.013876128823070748, 0.01189670994589177, 0.010411265261972096,
    0.009255462182712733, 0.00833056343336287, 0.007573675487951841, 0.00694284010720953,
    0.006408994188004207, 0.0059513701127588475, 0.005554733551962801};

/* the table up to 15, then five terms of the asymptotic series (below 1e-16 of the sum after) */
static double stirling_error(double n) {
    const double s0 = 1.0 / 12.0, s1 = 1.0 / 360.0, s2 = 1.0 / 1260.0, s3 = 1.0 / 1680.0, s4 = 1.0 / 1188.0;
    double nn = n * n;
    if (n <= 15.0) return STIRLING_ERRORS[(int)n];
    return (s0 - (s1 - (s2 - (s3 - s4 / nn) / nn) / nn) / nn) / n;
}

/* k*ln(k/x) + x - k, without cancellation near k = x (Loader's bd0) */
static double deviance(double k, double x) {
    if (fabs(k - x) < 0.1 * (k + x)) {
        double v = (k - x) / (k + x), s = (k - x) * v, term = 2.0 * k * v;
        for (int j = 1; j < 16; j++) {  /* |v| < 0.1: terms fall by 100 per iteration */
            double following;
            term = term * v * v;
            following = s + term / (2 * j + 1);
            if (following == s) break;
            s = following;
        }
        return s;
    }
    return k * (k < 0.5 * x ? log(k / x) : log1p((k - x) / x)) + (x - k);  /* ln(k/x), accurately */
}

double poisson_pmf(double k, double x) {
    if (isinf(x)) return 0.0;
    if (k == 0.0) return exp(-x);
    if (x < k * DBL_MIN) return k == 1.0 ? x : 0.0;  /* x^k/k! underflows, but x*exp(-x) = x for x < DBL_MIN */
    return exp(-stirling_error(k) - deviance(k, x)) / sqrt(6.283185307179586 * k)  /* 2*pi*k */;
}
