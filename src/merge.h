/* merge.h - farm rendering: parts of one image rendered apart, then joined.
 *
 *   glint scene.scn --tile 2/4 -o part2.pfm      (or --region X0,Y0,X1,Y1)
 *   glint merge part*.pfm -o final.png            (.pfm, .ppm or .png)
 *
 * A part file is a valid PFM of its region (so any PFM viewer opens it)
 * followed, after the pixel data, by one text line
 *
 *   GLINTPART x0 y0 x1 y1 W H\n
 *
 * naming the region [x0,x1) x [y0,y1) (pixels, top-left origin, y down) of
 * the W x H image it belongs to. PFM readers ignore bytes after the pixels.
 * A plain PFM with no trailer is taken as a part covering its whole image
 * (so `glint merge x.pfm -o x.png` converts). Merge checks that every part
 * belongs to the same W x H image, that no two regions overlap and that
 * together they cover the image, then copies the floats untouched: the
 * result is bit-identical to a single run. Memory: one block sized from the
 * headers (a part table and the image), taken once.
 *
 * Regions for --tile K/N: horizontal bands, band k (1-based) being rows
 * [floor((k-1)H/N), floor(kH/N)); N may not exceed H. */
#ifndef GLINT_MERGE_H
#define GLINT_MERGE_H

#include "err.h"

/* glint merge PARTS... -o OUT; argv[0] is the subcommand name ("merge"). */
int merge_main(int argc, char **argv, struct rt_err *e);

/* Writes a part atomically: rgb_region is the region's pixels only, top
 * row first, (x1-x0)*(y1-y0) RGB float triples. */
int merge_write_part(const char *path, const float *rgb_region, int x0, int y0, int x1, int y1, int W,
		     int H, struct rt_err *e);
/* Same, taking the region out of a whole W x H image (top row first). */
int merge_write_part_image(const char *path, const float *image, int x0, int y0, int x1, int y1, int W,
			   int H, struct rt_err *e);

/* Region of part k of n (1-based) of a W x H image; 0 ok, -1 when k, n do not
 * make a non-empty band (k < 1, k > n, n > H). */
int merge_tile_region(int k, int n, int W, int H, int *x0, int *y0, int *x1, int *y1);

/* Flag parsers for main: "K/N" and "X0,Y0,X1,Y1" (checked against W x H:
 * 0 <= x0 < x1 <= W, 0 <= y0 < y1 <= H). Errors name the flag (code 2). */
int merge_parse_tile(const char *s, int W, int H, int *x0, int *y0, int *x1, int *y1, struct rt_err *e);
int merge_parse_region(const char *s, int W, int H, int *x0, int *y0, int *x1, int *y1, struct rt_err *e);

#endif
