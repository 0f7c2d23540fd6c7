/*
 * STREAM-triad-style memory bandwidth probe for diffagg.bench.
 *
 *     a[i] = b[i] + s*c[i]      (i = 0 .. n-1, repeated `reps` times)
 *
 * Compiled at run time by diffagg.bench (cc -O2, with -fopenmp when the compiler
 * has it) into a temporary folder.  Usage: stream N REPS
 * Prints one line: "triad <best GB/s> <n> <threads>", counting 24 bytes per
 * element (read b, read c, write a; write-allocate traffic not counted, as in
 * McCalpin's STREAM).  Arrays are first-touched in parallel so that pages are
 * local to the threads that use them.
 */

#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#ifdef _OPENMP
#include <omp.h>
#endif

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9*(double)t.tv_nsec;
}

int main(int argc, char **argv)
{
    long n = argc > 1 ? atol(argv[1]) : 40000000L;
    int reps = argc > 2 ? atoi(argv[2]) : 10;
    if (n < 1 || reps < 1)
    {
        fprintf(stderr, "usage: stream N REPS\n");
        return 2;
    }

    double *a = malloc(n*sizeof(double));
    double *b = malloc(n*sizeof(double));
    double *c = malloc(n*sizeof(double));
    if (!a || !b || !c)
    {
        fprintf(stderr, "stream: cannot allocate 3 x %ld doubles\n", n);
        return 1;
    }

    long i;
    #pragma omp parallel for schedule(static)
    for (i = 0; i < n; ++i)
    {
        a[i] = 0.0;
        b[i] = 1.0;
        c[i] = 2.0;
    }

    const double s = 3.0;
    double best = 1e30;
    int r;
    for (r = 0; r < reps; ++r)
    {
        const double t0 = now();
        #pragma omp parallel for schedule(static)
        for (i = 0; i < n; ++i)
        {
            a[i] = b[i] + s*c[i];
        }
        const double dt = now() - t0;
        if (dt < best) best = dt;
    }

    /* Use the result so that the loop cannot be removed */
    double check = 0.0;
    for (i = 0; i < n; i += 4096) check += a[i];
    if (check != 7.0*(double)((n + 4095)/4096))
    {
        fprintf(stderr, "stream: wrong result %g\n", check);
        return 1;
    }

    int threads = 1;
#ifdef _OPENMP
    threads = omp_get_max_threads();
#endif
    printf("triad %.6f %ld %d\n", 24.0*(double)n/best/1e9, n, threads);

    free(a);
    free(b);
    free(c);
    return 0;
}
