/* Plain C reference of gear_sim_ros's kernel on its common path (bench/bench_kernel_c.py).
 *
 * The same model and step as gear_sim_ros/model/kernel/step.py's advance() at constant
 * speed and load, faults and sensors off: Eq. 11 with the W-M backlash (terms on each
 * gear's angle, the position reading, or on tau), n_sub RK4 steps per output sample, the
 * contact state frozen within a step, the W-M and mesh-phase sines advanced by rotation
 * recurrences at every half step and re-seeded exactly from each sample's phase, the
 * W-M sum in four interleaved partial sums. Two structures of the same arithmetic, chosen
 * at compile time: the plain one rotates all terms and then sums them (gcc vectorises
 * both loops); -DFUSED rotates and sums in one pass, as the kernel does (kernel/lanes.py).
 * The bench times both and compares the kernel with the faster. No kink location: a step whose contact state
 * changes is not split (the kernel locates the crossing and splits it; at the default
 * setting, period-1 without impacts, no step changes state, so both give the same samples).
 *
 * Input on stdin: nk n_gear1 position z1 z2 n dts n_sub b0 eps zeta fah om fm model, then
 * nk scales and nk coefficients. Output: seconds, RK4 steps, and the last p and v.
 * Built at bench time: gcc -O3 -march=native -ffp-contract=off rk4_reference.c -lm (no
 * -ffast-math, no FMA contraction: the kernel performs each IEEE operation as written, so
 * its bits are the same on every CPU; so does this, and the trajectories agree bit for bit).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#define TWO_PI 6.283185307179586

static inline double beff(double b, int model) { return (model == 1 && b < 0.0) ? 0.0 : b; }

static inline int flank_signs(double p, double b, int model) {
    double be = beff(b, model);
    return (p > be ? 1 : 0) | (p < -be ? 2 : 0);
}

static inline int contact_of(int signs, int model) { return (model == 2 && signs == 3) ? 1 : signs; }

static inline double flank(double p, double b, int code, int model) {
    double be = beff(b, model), f = 0.0;
    if (code & 1) f += p - be;
    if (code & 2) f += p + be;
    return f;
}

static inline double acc(double p, double v, double b, double stiff, double exc, int code,
                         int model, double two_zeta) {
    return exc - two_zeta * v - stiff * flank(p, b, code, model);
}

static inline double wsum(const double *coef, const double *x, int n) {
    double a0 = 0, a1 = 0, a2 = 0, a3 = 0;
    int k = 0;
    for (; k + 4 <= n; k += 4) {
        a0 += coef[k] * x[k]; a1 += coef[k + 1] * x[k + 1];
        a2 += coef[k + 2] * x[k + 2]; a3 += coef[k + 3] * x[k + 3];
    }
    for (; k < n; k++) a0 += coef[k] * x[k];
    return (a0 + a1) + (a2 + a3);
}

/* Rotate each term's (sin, cos) by its half step, then wsum(coef, s, nk): one pass. */
static inline double rotated_wsum(double *s, double *c, const double *rs, const double *rc,
                                  const double *coef, int n) {
    double a0 = 0, a1 = 0, a2 = 0, a3 = 0, sk;
    int k = 0;
#define ROT(i) (sk = s[i] * rc[i] + c[i] * rs[i], c[i] = c[i] * rc[i] - s[i] * rs[i], s[i] = sk)
    for (; k + 4 <= n; k += 4) {
        a0 += coef[k] * ROT(k); a1 += coef[k + 1] * ROT(k + 1);
        a2 += coef[k + 2] * ROT(k + 2); a3 += coef[k + 3] * ROT(k + 3);
    }
    for (; k < n; k++) a0 += coef[k] * ROT(k);
#undef ROT
    return (a0 + a1) + (a2 + a3);
}

int main(void) {
    int nk, n_gear1, position, z1, z2, n_sub, model;
    long n;
    double dts, b0, eps, zeta, fah, om, fm;
    if (scanf("%d %d %d %d %d %ld %lf %d %lf %lf %lf %lf %lf %lf %d", &nk, &n_gear1, &position,
              &z1, &z2, &n, &dts, &n_sub, &b0, &eps, &zeta, &fah, &om, &fm, &model) != 15)
        return 2;
    double *scale = malloc(nk * sizeof(double)), *coef = malloc(nk * sizeof(double));
    double *s = malloc(nk * sizeof(double)), *c = malloc(nk * sizeof(double));
    double *rs = malloc(nk * sizeof(double)), *rc = malloc(nk * sizeof(double));
    for (int k = 0; k < nk; k++) if (scanf("%lf", &scale[k]) != 1) return 2;
    for (int k = 0; k < nk; k++) if (scanf("%lf", &coef[k]) != 1) return 2;
    double h = dts / n_sub, two_zeta = 2.0 * zeta;
    double dx = position ? 0.5 * h * om : 0.5 * h;
    for (int k = 0; k < nk; k++) { rs[k] = sin(scale[k] * dx); rc[k] = cos(scale[k] * dx); }
    double mrs = sin(0.5 * h * om), mrc = cos(0.5 * h * om);
    double p = b0 + fm, v = 0.0, ph = 0.0, cyc = 0.0, fexc = fah * om * om;
    long m1 = 0, m2 = 0;
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    volatile double sink = 0.0;   /* the kernel writes its outputs; so does this */
    for (long i = 0; i < n; i++) {
        double x0 = position ? m1 * TWO_PI + ph : i * dts;
        double x1 = position ? m2 * TWO_PI + ph : x0;
        for (int k = 0; k < nk; k++) {
            double a = scale[k] * (k < n_gear1 ? x0 : x1);
            s[k] = sin(a); c[k] = cos(a);
        }
        double ba = b0 - wsum(coef, s, nk);
        double ms = sin(ph), mc = cos(ph);
        int code0 = contact_of(flank_signs(p, ba, model), model);
        double sa = 1.0 - eps * mc;
        sink = sa * flank(p, ba, code0, model) + two_zeta * v + p + v + ba;
        double ea = fm + fexc * mc;
        for (int j = 0; j < n_sub; j++) {
#ifdef FUSED   /* the kernel's structure: rotate and sum in one pass */
            double bm = b0 - rotated_wsum(s, c, rs, rc, coef, nk);
            double bb = b0 - rotated_wsum(s, c, rs, rc, coef, nk);
#else          /* the plain structure: rotate all terms, then sum them */
            double bm = b0, bb = b0, sk;
            for (int k = 0; k < nk; k++) {
                sk = s[k] * rc[k] + c[k] * rs[k]; c[k] = c[k] * rc[k] - s[k] * rs[k]; s[k] = sk;
            }
            bm -= wsum(coef, s, nk);
            for (int k = 0; k < nk; k++) {
                sk = s[k] * rc[k] + c[k] * rs[k]; c[k] = c[k] * rc[k] - s[k] * rs[k]; s[k] = sk;
            }
            bb -= wsum(coef, s, nk);
#endif
            double x = ms * mrc + mc * mrs; mc = mc * mrc - ms * mrs; ms = x;
            double cm = mc;
            x = ms * mrc + mc * mrs; mc = mc * mrc - ms * mrs; ms = x;
            double cb = mc;
            double em = fm + fexc * cm, eb = fm + fexc * cb;
            double sm = 1.0 - eps * cm, sb = 1.0 - eps * cb;
            int code = contact_of(flank_signs(p, ba, model), model);
            double k1v = acc(p, v, ba, sa, ea, code, model, two_zeta);
            double k2p = v + 0.5 * h * k1v;
            double k2v = acc(p + 0.5 * h * v, k2p, bm, sm, em, code, model, two_zeta);
            double k3p = v + 0.5 * h * k2v;
            double k3v = acc(p + 0.5 * h * k2p, k3p, bm, sm, em, code, model, two_zeta);
            double k4p = v + h * k3v;
            double k4v = acc(p + h * k3p, k4p, bb, sb, eb, code, model, two_zeta);
            p = p + h / 6.0 * (v + 2.0 * k2p + 2.0 * k3p + k4p);
            v = v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
            ba = bb; ea = eb; sa = sb;
        }
        ph += om * dts;
        double whole = floor(ph / TWO_PI);
        cyc += whole; ph -= whole * TWO_PI;
        m1 += (long)whole; while (m1 >= z1) m1 -= z1;
        m2 += (long)whole; while (m2 >= z2) m2 -= z2;
    }
    clock_gettime(CLOCK_MONOTONIC, &t1);
    double secs = (t1.tv_sec - t0.tv_sec) + 1e-9 * (t1.tv_nsec - t0.tv_nsec);
    printf("%.9f %ld %.17g %.17g %.17g\n", secs, n * (long)n_sub, p, v, (double)sink);
    return 0;
}
