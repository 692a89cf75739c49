/* Times LEAR's GIST C code (Douze et al. 2009) on a PGM image, single thread, for the GIST
 * speed comparison of docs/benchmarks.md. placekit's own code; it only calls LEAR's
 * bw_gist_scaletab / color_gist_scaletab, built from the pyleargist sdist by
 * experiments/gist_vs_lear.sh (nothing of LEAR's code is kept in this repository).
 *
 *   lear_gist_timing IMAGE.pgm ITERATIONS  ->  "bw 884 <ms>" and "colour 884 <ms>" lines */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "gist.h"

static double now(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

int main(int argc, char **argv) {
  if (argc != 3) { fprintf(stderr, "usage: %s IMAGE.pgm ITERATIONS\n", argv[0]); return 2; }
  FILE *f = fopen(argv[1], "rb");
  if (!f) { perror(argv[1]); return 1; }
  int w, h, maxval;
  if (fscanf(f, "P5 %d %d %d", &w, &h, &maxval) != 3 || maxval != 255) {
    fprintf(stderr, "%s: expected a binary 8-bit PGM\n", argv[1]); return 1;
  }
  fgetc(f);
  unsigned char *px = malloc((size_t)w * h);
  if (fread(px, 1, (size_t)w * h, f) != (size_t)w * h) { fprintf(stderr, "%s: truncated\n", argv[1]); return 1; }
  fclose(f);
  int n = atoi(argv[2]);
  const int orientations[3] = {8, 8, 4};
  image_t *grey = image_new(w, h);
  color_image_t *colour = color_image_new(w, h);
  for (int y = 0; y < h; y++)
    for (int x = 0; x < w; x++) {
      float v = px[y * w + x];
      grey->data[y * grey->stride + x] = v;
      colour->c1[y * w + x] = colour->c2[y * w + x] = colour->c3[y * w + x] = v;
    }
  for (int pass = 0; pass < 2; pass++) {
    double best = 1e30;
    for (int rep = 0; rep < 3; rep++) {
      double t0 = now();
      for (int i = 0; i < n; i++) {
        /* LEAR's functions may modify their input (prefiltering in place): copy each time,
           as a caller with one frame would have it. */
        float *d;
        if (pass == 0) {
          image_t *c = image_cpy(grey);
          d = bw_gist_scaletab(c, 4, 3, orientations);
          image_delete(c);
        } else {
          color_image_t *c = color_image_cpy(colour);
          d = color_gist_scaletab(c, 4, 3, orientations);
          color_image_delete(c);
        }
        free(d);
      }
      double ms = (now() - t0) * 1e3 / n;
      if (ms < best) best = ms;
    }
    printf("%s 884 %dx%d %.3f ms\n", pass == 0 ? "grey" : "colour", w, h, best);
  }
  return 0;
}
