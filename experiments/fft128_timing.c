/* FFTW's speed on the Gabor inverses' unit of work, for docs/benchmarks.md: 100 consecutive
 * 128-point single-precision complex transforms in one plan (fftwf_plan_many_dft), with
 * FFTW_ESTIMATE (what LEAR's code plans with) and FFTW_PATIENT, best of 5 runs of 2 000
 * executions. Built and run by experiments/gist_vs_lear.sh; compare with the criterion row
 * fft1/rustfft_128_x100 (same batch). */
#include <fftw3.h>
#include <stdio.h>
#include <time.h>

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + t.tv_nsec * 1e-9;
}

int main(void) {
    int n = 128, lines = 100, reps = 2000;
    fftwf_complex *b = fftwf_malloc(sizeof(fftwf_complex) * n * lines);
    const char *names[2] = {"FFTW_ESTIMATE", "FFTW_PATIENT"};
    unsigned flags[2] = {FFTW_ESTIMATE, FFTW_PATIENT};
    for (int f = 0; f < 2; f++) {
        fftwf_plan p = fftwf_plan_many_dft(1, &n, lines, b, NULL, 1, n, b, NULL, 1, n,
                                           FFTW_BACKWARD, flags[f]);
        for (int i = 0; i < n * lines; i++) {
            b[i][0] = 0.3f;
            b[i][1] = 0.1f;
        }
        double best = 1e30;
        for (int run = 0; run < 5; run++) {
            double t = now();
            for (int r = 0; r < reps; r++) fftwf_execute(p);
            t = now() - t;
            if (t < best) best = t;
        }
        printf("FFTW 128-point complex, batch of %d, %s: %.1f ns per transform\n", lines,
               names[f], best * 1e9 / ((double)reps * lines));
        fftwf_destroy_plan(p);
    }
    fftwf_free(b);
    return 0;
}
