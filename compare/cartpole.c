/* The chapter's cart-pole by hand, for comparison with symdyn's compiled state derivative:
 * x = (x, theta, x', theta'), input F_c, parameters (m_A, m_B, L, I_zz, g).
 *   M = [[m_A + m_B, m_B L cos(theta)], [m_B L cos(theta), I_zz + m_B L^2]]
 *   f = [F_c + m_B L sin(theta) theta'^2, m_B g L sin(theta)]
 * solved in closed form. Prints the median ns per call over 21 batches of 10^6 calls at 1024 random
 * states, and the median ms of 21 RK4 runs of 10 s at h = 1 ms from theta = 0.1 with the final state
 * and the energy drift.
 */
#define _GNU_SOURCE
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static const double P[5] = {10.0, 1.0, 0.5, 0.08333, 9.8};

typedef void (*deriv)(const double *x, double fc, const double *p, double *dx);

static void cart_pole(const double *x, double fc, const double *p, double *dx)
{
    double s, c;
    sincos(x[1], &s, &c);
    double mbl = p[1] * p[2];
    double a = p[0] + p[1], b = mbl * c, d = p[3] + mbl * p[2];
    double f0 = fc + mbl * s * x[3] * x[3], f1 = mbl * p[4] * s;
    double det = 1.0 / (a * d - b * b);
    dx[0] = x[2];
    dx[1] = x[3];
    dx[2] = (d * f0 - b * f1) * det;
    dx[3] = (a * f1 - b * f0) * det;
}

static double seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static int by_value(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *v, int n)
{
    qsort(v, n, sizeof *v, by_value);
    return v[n / 2];
}

static double energy(const double *x)
{
    double mbl = P[1] * P[2];
    return 0.5 * (P[0] + P[1]) * x[2] * x[2] + mbl * cos(x[1]) * x[2] * x[3]
           + 0.5 * (P[3] + mbl * P[2]) * x[3] * x[3] + mbl * P[4] * cos(x[1]);
}

static void rk4(deriv f, double *x, double h, int steps, double *trace)
{
    double k1[4], k2[4], k3[4], k4[4], y[4];
    for (int n = 0; n < steps; ++n) {
        f(x, 0.0, P, k1);
        for (int i = 0; i < 4; ++i) y[i] = x[i] + 0.5 * h * k1[i];
        f(y, 0.0, P, k2);
        for (int i = 0; i < 4; ++i) y[i] = x[i] + 0.5 * h * k2[i];
        f(y, 0.0, P, k3);
        for (int i = 0; i < 4; ++i) y[i] = x[i] + h * k3[i];
        f(y, 0.0, P, k4);
        for (int i = 0; i < 4; ++i) x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        for (int i = 0; i < 4; ++i) trace[4 * n + i] = x[i]; /* record every step, as symdyn does */
    }
}

int main(void)
{
    static double states[4 * 1024], inputs[1024], trace[4 * 10000];
    uint64_t r = 88172645463325252ull;
    for (int k = 0; k < 1024; ++k) {
        for (int i = 0; i < 4; ++i) {
            r ^= r << 13; r ^= r >> 7; r ^= r << 17;
            states[4 * k + i] = 2.0 * ((r >> 11) * 0x1.0p-53) - 1.0;
        }
        inputs[k] = states[4 * k];
    }
    volatile deriv f = cart_pole; /* called through a pointer, like a library's user code */
    double per_call[21], out[4], sink = 0.0;
    for (int b = 0; b < 21; ++b) {
        double t0 = seconds();
        for (int i = 0; i < 1000000; ++i) {
            int k = i & 1023;
            f(&states[4 * k], inputs[k], P, out);
            sink += out[3];
        }
        per_call[b] = (seconds() - t0) * 1e3; /* ms per 10^6 calls = ns per call */
    }
    double runs[21], x[4];
    for (int b = 0; b < 21; ++b) {
        x[0] = 0.0; x[1] = 0.1; x[2] = 0.0; x[3] = 0.0;
        double t0 = seconds();
        rk4(f, x, 1e-3, 10000, trace);
        runs[b] = (seconds() - t0) * 1e3;
    }
    double x0[4] = {0.0, 0.1, 0.0, 0.0};
    printf("c_cartpole ns_per_call=%.2f (checksum %.3f)\n", median(per_call, 21), sink);
    printf("c_rk4_run steps=10000 ms=%.4f\n", median(runs, 21));
    printf("c_final_state x=%.12f theta=%.12f x'=%.12f theta'=%.12f\n", x[0], x[1], x[2], x[3]);
    printf("c_energy_drift %.3e J\n", energy(x) - energy(x0));
    return 0;
}
