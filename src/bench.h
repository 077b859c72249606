/* bench.h - `glint bench`: the ray-tracing benchmark of BENCH.md.
 *
 *   glint bench MESH.obj [--camera EX EY EZ LX LY LZ VFOV --light X Y Z]
 *                        [--eye X,Y,Z --look X,Y,Z --up X,Y,Z --fov DEG]
 *                        [--view NAME] [--threads N] [--bvh fast|compact|ref]
 *                        [--size N] [--reps N] [--modes single,packet,stream]
 *                        [--save-rays PRIMARY.rays]
 *   glint bench MESH.obj --rays FILE.rays --hits OUT.hits [--occluded]
 *
 * The camera flags are rendering's (cli.c's shared table): each of --eye,
 * --look, --up and --fov replaces that part of the default view; --camera is
 * --eye, --look and --fov in one.
 *
 * The first form traces BENCH.md's primary, bounce and shadow ray sets
 * (bench_rays.h) of an N x N image (default 1024) in every mode listed
 * (single: accel_intersect one ray at a time; packet: accel_*_packet on 4x2
 * pixel tiles for primary rays and 8 consecutive rays otherwise; stream:
 * accel_*_stream on batches of 1024), on 1 thread and on --threads threads
 * (default: online CPUs), and prints one line per figure:
 *
 *   BVH mesh=M layout=L build_threads=1 build_ms=.. nodes=.. bytes=.. bytes_per_tri=..
 *   CHECK mesh=M view=V set=S rays=.. hits=.. sum_t=..       (shadow: occluded=..)
 *   RESULT mesh=M view=V test=S_MODE threads=T rays=.. mrays=..
 *
 * The plain CHECK line is the first mode's (single by default) on one
 * thread, the set BENCH.md publishes checksums for; every other mode adds a
 * CHECK line with mode=MODE and differ=N, the rays whose primitive differs
 * from the first mode's on any run. Timings are the median of --reps runs
 * (default 3). BVH lines give the build of the fast and compact layouts (the
 * build is single-threaded), nodes = 4-wide nodes (binary for ref), bytes =
 * the BVH's own memory without the mesh. Secondary rays are generated from the
 * first mode's primary hits.
 *
 * --save-rays also writes the primary set in BENCH.md's ray-file format (for
 * other tracers and for tests/cli_bench.sh's independent check of it).
 *
 * The second form traces a BENCH.md ray file (32-byte records) with the first
 * listed mode and writes the hits file (8-byte records, closest hit or with
 * --occluded occlusion) atomically.
 *
 * All memory is one block sized from the mesh counts and the ray count.
 * Returns 0, or -1 with e filled (code 2 for bad flags, files and meshes). */
#ifndef GLINT_BENCH_H
#define GLINT_BENCH_H

#include "err.h"

/* argv[0] is "bench" (main passes argc - 1, argv + 1). */
int bench_main(int argc, char **argv, struct rt_err *e);

#endif
