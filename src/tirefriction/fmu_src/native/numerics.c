/* C port of tirefriction.models.numerics and tirefriction.models.kinematics (same formulas, same branches). */
#include "rounding.h"

#include <float.h>
#include <math.h>

#include "numerics.h"

/* 12-point Gauss-Legendre rule on [0, 1] */
const double GAUSS_LEGENDRE_12_NODES[12] = {0.009219682876640378, 0.0479413718147626,  0.11504866290284765,
                                            0.20634102285669126,  0.31608425050090994, 0.43738329574426554,
                                            0.5626167042557344,   0.6839157494990901,  0.7936589771433087,
                                            0.8849513370971523,   0.9520586281852375,  0.9907803171233596};
const double GAUSS_LEGENDRE_12_WEIGHTS[12] = {0.023587668193255706, 0.05346966299765953, 0.08003916427167321,
                                              0.10158371336153287,  0.1167462682691773,  0.12457352290670134,
                                              0.12457352290670134,  0.1167462682691773,  0.10158371336153287,
                                              0.08003916427167321,  0.05346966299765953, 0.023587668193255706};

/* (-1)^k/(k+2)!, k = 0..17: truncation < 1e-17 for x < 1 */
static const double PHI2_SERIES[18] = {1.0 / 2.0,
                                       -1.0 / 6.0,
                                       1.0 / 24.0,
                                       -1.0 / 120.0,
                                       1.0 / 720.0,
                                       -1.0 / 5040.0,
                                       1.0 / 40320.0,
                                       -1.0 / 362880.0,
                                       1.0 / 3628800.0,
                                       -1.0 / 39916800.0,
                                       1.0 / 479001600.0,
                                       -1.0 / 6227020800.0,
                                       1.0 / 87178291200.0,
                                       -1.0 / 1307674368000.0,
                                       1.0 / 20922789888000.0,
                                       -1.0 / 355687428096000.0,
                                       1.0 / 6402373705728000.0,
                                       -1.0 / 121645100408832000.0};
/* (-1)^k/(k+3)!, k = 0..17 */
static const double PHI3_SERIES[18] = {1.0 / 6.0,
                                       -1.0 / 24.0,
                                       1.0 / 120.0,
                                       -1.0 / 720.0,
                                       1.0 / 5040.0,
                                       -1.0 / 40320.0,
                                       1.0 / 362880.0,
                                       -1.0 / 3628800.0,
                                       1.0 / 39916800.0,
                                       -1.0 / 479001600.0,
                                       1.0 / 6227020800.0,
                                       -1.0 / 87178291200.0,
                                       1.0 / 1307674368000.0,
                                       -1.0 / 20922789888000.0,
                                       1.0 / 355687428096000.0,
                                       -1.0 / 6402373705728000.0,
                                       1.0 / 121645100408832000.0,
                                       -1.0 / 2432902008176640000.0};

double phi1(double x) {
    if (x == 0.0) return 1.0;
    if (isinf(x)) return 0.0;
    return -expm1(-x) / x;
}

/* Horner sum of a phi-function's Taylor series at 0 <= x < 1, with the terms that reach 1e-17 */
static double series(const double *coefficients, double x) {
    double result = 0.0;
    for (int k = x < 0.01 ? 6 : x < 0.1 ? 9 : 17; k >= 0; k--) result = result * x + coefficients[k];
    return result;
}

double phi2(double x) {
    if (x < 1.0) return series(PHI2_SERIES, x);
    return (1.0 - phi1(x)) / x;
}

double phi3(double x) {
    if (x < 1.0) return series(PHI3_SERIES, x);
    return (0.5 - phi2(x)) / x; /* cancellation at most a factor 4 (phi2(1) = 0.37) */
}

#define DD_TERMS 17

/* 1/k!, k = 0..22 */
static const double INVERSE_FACTORIALS[DD_TERMS + 6] = {1.0,
                                                        1.0,
                                                        1.0 / 2.0,
                                                        1.0 / 6.0,
                                                        1.0 / 24.0,
                                                        1.0 / 120.0,
                                                        1.0 / 720.0,
                                                        1.0 / 5040.0,
                                                        1.0 / 40320.0,
                                                        1.0 / 362880.0,
                                                        1.0 / 3628800.0,
                                                        1.0 / 39916800.0,
                                                        1.0 / 479001600.0,
                                                        1.0 / 6227020800.0,
                                                        1.0 / 87178291200.0,
                                                        1.0 / 1307674368000.0,
                                                        1.0 / 20922789888000.0,
                                                        1.0 / 355687428096000.0,
                                                        1.0 / 6402373705728000.0,
                                                        1.0 / 121645100408832000.0,
                                                        1.0 / 2432902008176640000.0,
                                                        1.0 / 51090942171709440000.0,
                                                        1.0 / 1124000727777607680000.0};

/* terms of the midpoint Taylor series whose first omitted one is below 1e-17 (margin 8) */
static int taylor_terms(double half_spread) {
    double bound = 8.0;
    int k = 0;
    while (bound >= 1e-17 && k < DD_TERMS) {
        k++;
        bound *= half_spread / k;
    }
    return k > 1 ? k : 1;
}

/* points[0..count) sorted ascending */
static double sorted_divided_difference(const double *points, int count) {
    double low = points[0], high = points[count - 1], middle, h[DD_TERMS], sum = 0.0;
    int terms;
    if (count == 1) return exp(low);
    if (high - low > 1.0)
        return (sorted_divided_difference(points + 1, count - 1) - sorted_divided_difference(points, count - 1)) /
               (high - low);
    middle = 0.5 * (low + high);
    terms = taylor_terms(0.5 * (high - low));
    h[0] = 1.0;
    for (int k = 1; k < terms; k++) h[k] = 0.0;
    for (int i = 0; i < count; i++)
        for (int k = 1; k < terms; k++) h[k] += (points[i] - middle) * h[k - 1];
    for (int k = 0; k < terms; k++) sum += h[k] * INVERSE_FACTORIALS[count - 1 + k];
    return exp(middle) * sum;
}

double exp_divided_difference(const double *points, int count) {
    double sorted[4];
    for (int i = 0; i < count; i++) { /* insertion sort */
        int j = i;
        while (j > 0 && sorted[j - 1] > points[i]) {
            sorted[j] = sorted[j - 1];
            j--;
        }
        sorted[j] = points[i];
    }
    return sorted_divided_difference(sorted, count);
}

void simplex_integrals(double x, double q, double *triangle, double *tetrahedron) {
    double p = -x, h = 1.0, power = 1.0, term;
    if (x > 1.0 || q > 1.0) {
        double points[4] = {0.0, 0.0, -x, -q};
        *triangle = exp_divided_difference(points + 1, 3);
        *tetrahedron = exp_divided_difference(points, 4);
        return;
    }
    q = -q;
    *triangle = 0.5;
    *tetrahedron = 1.0 / 6.0;
    for (int k = 1; k < DD_TERMS + 2; k++) {
        power *= q;
        h = p * h + power;
        term = h * INVERSE_FACTORIALS[k + 2];
        *triangle += term;
        *tetrahedron += h * INVERSE_FACTORIALS[k + 3];
        if (fabs(term) < 1e-17 * *triangle) break;
    }
}

void power_moments(double x, double moments[4]) {
    if (x < 1.0) { /* terms (-x)^i/i! up to the first below 1e-18 (M_4 >= 0.07 here) */
        double term = 1.0;
        moments[0] = 0.5, moments[1] = 1.0 / 3.0, moments[2] = 0.25, moments[3] = 0.2;
        for (int i = 1, n = x < 0.01 ? 8 : x < 0.1 ? 12 : 20; i < n; i++) {
            term *= -x / i;
            moments[0] += term / (i + 2);
            moments[1] += term / (i + 3);
            moments[2] += term / (i + 4);
            moments[3] += term / (i + 5);
        }
        return;
    }
    {
        double decay = exp(-x), moment = phi1(x);
        for (int k = 1; k <= 4; k++) moments[k - 1] = moment = (k * moment - decay) / x;
    }
}

void relaxation_integrals(double a, double h, double weights[3]) {
    if (isinf(a * h)) {
        weights[0] = weights[1] = 1.0 / a;
        weights[2] = 0.5 / a;
        return;
    }
    weights[0] = h * phi1(a * h);
    weights[1] = h * phi2(a * h);
    weights[2] = h * phi3(a * h);
}

void held_relaxation(double z, double b, double a, double h, double *end, double *mean) {
    double weights[3];
    relaxation_integrals(a, h, weights);
    *end = z * exp(-a * h) + b * weights[0];
    *mean = z * phi1(a * h) + b * weights[1];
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

double bristle_decay_rate(double vr, double sigma0, double mu_c, double mu_s, double v_s, double alpha, double theta) {
    return theta * sigma0 * fabs(vr) / stribeck(vr, mu_c, mu_s, v_s, alpha);
}

double bristle_damping(double vr, double sigma1, double v_d) {
    double x;
    if (v_d <= 0.0) return sigma1;
    x = vr / v_d;
    return sigma1 * exp(-x * x);
}

double initial_wheel_speed(double v0, double slip0, double r) { return v0 * (1.0 - slip0) / r; }

double wheel_rotation_step(double omega, double F, double T_drive, double T_brake, double h, double J, double r) {
    double free_torque = T_drive - r * F, h_stopped = h; /* the torque without the brake [N*m] */
    if (omega != 0.0) {
        double alpha = (free_torque - copysign(T_brake, omega)) / J;
        double omega_end = omega + alpha * h;
        if (omega_end != 0.0 && (omega_end > 0.0) == (omega > 0.0)) return omega_end; /* no sign change */
        h_stopped = h + omega / alpha; /* the wheel reaches omega = 0 at h + omega/alpha > 0 */
    }
    /* stopped: the brake holds the wheel while it can, else it turns with the excess torque */
    return copysign(fmax(fabs(free_torque) - T_brake, 0.0), free_torque) / J * h_stopped;
}

#define MATRIX_MAX 8
#define TAYLOR_TERMS 18

static void multiply(const double *A, const double *B, int n, double *C) {
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) {
            double sum = 0.0;
            for (int k = 0; k < n; k++) sum += A[i * n + k] * B[k * n + j];
            C[i * n + j] = sum;
        }
}

void matrix_exponential(const double *A, int n, double *E) {
    double scaled[MATRIX_MAX * MATRIX_MAX], term[MATRIX_MAX * MATRIX_MAX], next[MATRIX_MAX * MATRIX_MAX];
    double norm = 0.0, scale = 1.0;
    int squarings = 0;
    for (int i = 0; i < n; i++) { /* the infinity norm */
        double row = 0.0;
        for (int j = 0; j < n; j++) row += fabs(A[i * n + j]);
        norm = fmax(norm, row);
    }
    while (norm * scale > 0.5 && squarings < 1100) {
        scale *= 0.5;
        squarings++;
    }
    for (int i = 0; i < n * n; i++) {
        scaled[i] = A[i] * scale;
        term[i] = E[i] = (i % (n + 1) == 0) ? 1.0 : 0.0;
    }
    for (int k = 1; k <= TAYLOR_TERMS; k++) { /* term = scaled^k/k! */
        multiply(term, scaled, n, next);
        for (int i = 0; i < n * n; i++) {
            term[i] = next[i] / k;
            E[i] += term[i];
        }
    }
    for (int s = 0; s < squarings; s++) {
        multiply(E, E, n, next);
        for (int i = 0; i < n * n; i++) E[i] = next[i];
    }
}
