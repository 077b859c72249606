/* merge.h - farm rendering: parts of one image rendered apart, then joined.
 *
 *   glint scene.scn --tile 2/4 -o part2.pfm      (or --region X0,Y0,X1,Y1)
 *   glint merge part*.pfm -o final.png            (.pfm, .ppm or .png)
 *
 * A part file is a valid PFM of its region (so any PFM viewer opens it;
 * PFM readers ignore bytes after the pixels) followed by one text line, the
 * trailer, format version 2:
 *
 *   GLINTPART v2 KEY=VALUE KEY=VALUE ...\n
 *
 * single spaces between fields, keys [a-z0-9-], values printable ASCII with
 * no space, the whole line at most MERGE_TRAILER_MAX bytes. A v2 trailer
 * carries at least these keys, in this order when glint writes it:
 *
 *   region=x0,y0,x1,y1   the part's pixels [x0,x1) x [y0,y1) (top-left
 *                        origin, y down) of the image
 *   image=WxH            the whole image's size (--size or the scene's)
 *   scene=HEX            the scene's content hash: FNV-1a 64 over every line
 *                        the loader read, the scene file then each OBJ/MTL in
 *                        load order (struct scene.hash), 16 hex digits
 *   method=NAME          the integrator that ran (auto resolved)
 *   spp=N                samples per pixel reached (less than asked when
 *                        --time or an interrupt stopped the render)
 *   seed=N  sampler=NAME  depth=N  light-select=NAME  filter=NAME
 *   adaptive=T           the --adaptive threshold, %.9g (0: off)
 *   version=X.Y.Z        the glint that rendered it
 *
 * and grid=N (the sample count a regular or jittered grid was laid for)
 * when the sampler is one of those. These are every setting of the command
 * line and the scene that changes a part's pixels; what does not (-j, --bvh,
 * --bvh-quality, --mem, the ISA) is left out, so a farm of unlike machines
 * merges. Merge compares every field but region between all parts, known
 * keys or not, and refuses the first that differs, naming it:
 *
 *   b.pfm: part differs from a.pfm in method: path vs whitted
 *
 * (this part's value, then the first part's), so a later glint adds a
 * setting by writing one more key. A version-1 trailer ("GLINTPART x0 y0 x1
 * y1 W H", before the settings were recorded) and a version newer than 2
 * are refused with a line saying so; they are never read as v2.
 *
 * A plain PFM with no trailer is taken as a part covering its whole image,
 * alone (so `glint merge x.pfm -o x.png` converts). Merge checks the
 * headers first (every part's file holds the pixels its header declares,
 * the fields agree, the regions' areas add up to the image) and only then
 * takes memory, one block: a part table and the image, which the parts'
 * own bytes on disk then cover. Then no two regions may overlap, every
 * pixel must be finite, and the floats are copied untouched: the result is
 * bit-identical to a single run. Nothing is written on any error.
 *
 * Regions for --tile K/N: horizontal bands, band k (1-based) being rows
 * [floor((k-1)H/N), floor(kH/N)); N may not exceed H. */
#ifndef GLINT_MERGE_H
#define GLINT_MERGE_H

#include <stdint.h>
#include "err.h"

/* glint merge PARTS... -o OUT; argv[0] is the subcommand name ("merge"). */
int merge_main(int argc, char **argv, struct rt_err *e);

#define MERGE_TRAILER_MAX 1024

/* What made a part, for its trailer: the settings in force after the
 * command line, the scene and auto choices are resolved. Names are the
 * command line's (itg_method_name, smp_kind_name, ...). */
struct merge_meta {
	uint64_t scene;               /* struct scene.hash */
	const char *method, *sampler, *light_select, *filter;
	int spp;                      /* samples per pixel reached */
	int grid;                     /* regular/jittered grid's sample count, else 0 */
	int depth;
	uint32_t seed;
	float adaptive;               /* 0: off */
	const char *version;
};

/* Writes a part atomically: rgb_region is the region's pixels only, top
 * row first, (x1-x0)*(y1-y0) RGB float triples. */
int merge_write_part(const char *path, const float *rgb_region, int x0, int y0, int x1, int y1, int W,
		     int H, const struct merge_meta *m, struct rt_err *e);
/* Same, taking the region out of a whole W x H image (top row first). */
int merge_write_part_image(const char *path, const float *image, int x0, int y0, int x1, int y1, int W,
			   int H, const struct merge_meta *m, struct rt_err *e);

/* Region of part k of n (1-based) of a W x H image; 0 ok, -1 when k, n do not
 * make a non-empty band (k < 1, k > n, n > H). */
int merge_tile_region(int k, int n, int W, int H, int *x0, int *y0, int *x1, int *y1);

/* Flag parsers for main: "K/N" and "X0,Y0,X1,Y1" (checked against W x H:
 * 0 <= x0 < x1 <= W, 0 <= y0 < y1 <= H). Errors name the flag (code 2). */
int merge_parse_tile(const char *s, int W, int H, int *x0, int *y0, int *x1, int *y1, struct rt_err *e);
int merge_parse_region(const char *s, int W, int H, int *x0, int *y0, int *x1, int *y1, struct rt_err *e);

#endif
