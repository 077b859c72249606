/* plat.h - everything glint asks of the operating system.
 *
 * src/ includes no OS header; it calls these. Files are read line by line
 * through a fixed buffer (no allocation), written atomically (temporary file,
 * then rename), images encoded by extension. */
#ifndef GLINT_PLAT_H
#define GLINT_PLAT_H

#include <stddef.h>
#include <stdint.h>
#include "../src/err.h"

#define PLAT_LINE_MAX 4096
/* Most bytes a text input (scene, OBJ, MTL) may have: a regular file larger
 * than this is refused when opened, a pipe or device is cut off with an error
 * when it gets there (so `glint /dev/zero` or an endless pipe ends). It also
 * keeps the line count inside an int. */
#define PLAT_TEXT_MAX (1ull << 30)
#define PLAT_TEXT_MAX_TEXT "1 GiB"

/* Line reader: no allocation, lines up to PLAT_LINE_MAX-1 bytes (without the
 * newline; a CR before it is dropped), text only: a NUL or another control
 * byte (below 0x20 except tab, LF, VT, FF and CR, or 0x7f) is an error
 * naming the line. */
struct plat_lines {
	void *fp;
	int lineno;               /* 1-based number of the line last returned */
	const char *path;
	uint64_t bytes;           /* read from the file so far (against PLAT_TEXT_MAX) */
	size_t pos, len;          /* buf[pos, len) is read but not yet returned */
	int eof;
	char buf[2 * PLAT_LINE_MAX];
};
int plat_lines_open(struct plat_lines *l, const char *path, struct rt_err *e);
/* 1: *line points at the next line (no newline); 0: end of file; -1: error in e. */
int plat_lines_next(struct plat_lines *l, const char **line, struct rt_err *e);
void plat_lines_close(struct plat_lines *l);

/* Whole-file read into buf (cap bytes). */
int plat_file_size(const char *path, size_t *size, struct rt_err *e);
int plat_file_read(const char *path, void *buf, size_t cap, size_t *len, struct rt_err *e);

/* Atomic write: out is written to a temporary beside path,
 * DIR/.NAME.glint-PID-XXXXXX (created O_CREAT|O_EXCL|O_NOFOLLOW, the
 * target's permission bits when it exists), fsync'ed and renamed over path.
 * On any failure (ENOSPC, EIO, EFBIG, ...) the temporary is removed, path is
 * left byte for byte as it was, and e says "PATH: write failed: REASON"
 * (code 1). See file.c for the reasoning. */
struct plat_out;
typedef int (*plat_writer)(struct plat_out *o, void *ctx);
int plat_out_write(struct plat_out *o, const void *data, size_t n);
int plat_write_atomic(const char *path, plat_writer fn, void *ctx, struct rt_err *e);
/* PLAT_STDOUT as a path: the bytes go to standard output as they come (no
 * temporary: a pipe cannot be renamed into), an error is "standard output:
 * write failed: REASON". */
#define PLAT_STDOUT "-"
int plat_stdout_is_tty(void);
/* Fails early (before rendering) when path cannot be created (code 2); also
 * removes the temporaries of path left by a writer that died (its pid no
 * longer runs): only names of exactly that pattern, regular files we own. */
int plat_check_writable(const char *path, struct rt_err *e);
/* 1 when the folder entry `entry` is a temporary of the target named
 * target_name (its last path component) whose writer is gone. For tests. */
int plat_tmp_is_stale(const char *entry, const char *target_name);
/* Once at start: SIGXFSZ ignored, so a write past `ulimit -f` fails with
 * EFBIG (reported, temporary removed) instead of killing glint. */
void plat_io_init(void);

/* Images from linear float RGB radiance, row-major, top row first.
 * Format from the extension: .ppm (P6, 8-bit sRGB), .pfm (linear float,
 * bottom row first as the format says), .png (8-bit sRGB), .exr (OpenEXR,
 * linear; 32-bit float and ZIP unless the options say otherwise). */
/* What an 8-bit sink (PPM, PNG, the framebuffer) does to linear radiance
 * before the sRGB curve: multiply by scale (2^EV of --exposure), then a
 * curve: PLAT_TONE_CLIP (none: the sRGB encode clamps to [0, 1]; scale 1 and
 * CLIP leave every byte as it was), PLAT_TONE_REINHARD (x / (1 + x), Reinhard,
 * Stark, Shirley, Ferwerda 2002, eq. 3), PLAT_TONE_ACES (Narkowicz's 2015
 * fit of the ACES reference rendering transform, x (2.51 x + 0.03) /
 * (x (2.43 x + 0.59) + 0.14)), each channel on its own. */
enum { PLAT_TONE_CLIP, PLAT_TONE_REINHARD, PLAT_TONE_ACES };
struct plat_tone {
	float scale;
	int curve;
};
#define PLAT_TONE_NONE { 1.0f, PLAT_TONE_CLIP }
float plat_tone_map(const struct plat_tone *t, float v);
int plat_tone_from_name(const char *name);   /* clip, reinhard, aces; -1 when unknown */

struct plat_image_opts {
	int exr_half;   /* EXR pixels as half, not float */
	int exr_zip;    /* EXR blocks ZIP compressed */
	struct plat_tone tone;   /* the 8-bit formats' exposure and curve; PFM and EXR stay linear */
	const char *format;      /* "ppm", "pfm", "png" or "exr" in place of the extension; NULL: by it */
};
#define PLAT_IMAGE_OPTS_DEFAULT { 0, 1, PLAT_TONE_NONE, NULL }
int plat_image_write(const char *path, const float *rgb, int w, int h, struct rt_err *e);
int plat_image_write_opts(const char *path, const float *rgb, int w, int h,
			  const struct plat_image_opts *opts, struct rt_err *e);
int plat_image_format_ok(const char *path);
/* A format's name (ppm, pfm, png, exr; any case) is known. */
int plat_image_format_name_ok(const char *name);
/* 1 when path ends in .pfm (any case): the format of --tile/--region parts. */
int plat_image_is_pfm(const char *path);
/* Reads a colour PFM, top row first (for diff and tests); at most cap_pixels. */
int plat_pfm_read(const char *path, float *rgb, size_t cap_pixels, int *w, int *h, struct rt_err *e);

/* Memory block for the arena (the one allocation), and its release. */
void *plat_mem_alloc(size_t size);
void plat_mem_free(void *p);

/* Clock and machine facts. */
double plat_now(void);        /* seconds, monotonic */
int plat_ncpu(void);

/* Threads: run fn(ctx, i) for i in [0, n) on n threads and join. */
typedef void (*plat_thread_fn)(void *ctx, int index);
int plat_threads_run(int n, plat_thread_fn fn, void *ctx);

/* Console. */
void plat_eprintf(const char *fmt, ...)
#if defined(__GNUC__)
	__attribute__((format(printf, 1, 2)))
#endif
	;
void plat_printf(const char *fmt, ...)
#if defined(__GNUC__)
	__attribute__((format(printf, 1, 2)))
#endif
	;
int plat_stderr_is_tty(void);

/* --- Images, binary reads, signals, progress. The framebuffer sink is in
 * platform/fb.h. --- */

/* Linear radiance to 8-bit sRGB (IEC 61966-2-1), clamped; shared by PPM, PNG
 * and the framebuffer so every 8-bit sink agrees byte for byte. */
unsigned char plat_srgb8(float v);

/* PNG (8-bit sRGB RGB, sRGB chunk) of a linear float image, top row first,
 * into an atomic-write stream. png_builtin.c (stored deflate blocks, no
 * dependency) or png_libpng.c when built with PNG=1; 0 ok. */
int plat_png_encode(struct plat_out *o, const float *rgb, int w, int h, const struct plat_tone *tone);

/* OpenEXR (exr.c): one part of scanlines, channels B, G, R of linear
 * radiance, top row first, as half (half != 0) or 32-bit float, ZIP
 * compressed (zip != 0, blocks of 16 lines) or not; 0 ok. */
int plat_exr_encode(struct plat_out *o, const float *rgb, int w, int h, int half, int zip);

/* The IEEE half nearest to f (ties to even; past 65504 rounds to Inf; NaN
 * stays NaN): OpenEXR's half pixels. */
uint16_t plat_half(float f);
/* Checksums the PNG container uses (exposed for tests): CRC-32 (ISO 3309,
 * reflected 0xEDB88320) and Adler-32 (RFC 1950), continuing from `prev`
 * (start with 0 for CRC-32, 1 for Adler-32). */
uint32_t plat_crc32(uint32_t prev, const void *data, size_t n);
uint32_t plat_adler32(uint32_t prev, const void *data, size_t n);

/* Binary file reading at offsets (merge reads part files row by row into one
 * image block, so nothing else is allocated). */
struct plat_rfile {
	void *fp;
	const char *path;
	uint64_t size;
};
int plat_rfile_open(struct plat_rfile *f, const char *path, struct rt_err *e);
/* Exactly n bytes at off, or an error ("PATH: truncated"). */
int plat_rfile_read(struct plat_rfile *f, uint64_t off, void *buf, size_t n, struct rt_err *e);
void plat_rfile_close(struct plat_rfile *f);

/* The decimal digits at *p (advanced past them), for the PFM header and
 * merge's part trailer, --tile and --region: their value, -1 when *p is not
 * a digit, -2 (*p left) when they exceed PLAT_UINT_MAX. */
#define PLAT_UINT_MAX 1000000000L
long plat_parse_uint(const char **p);

/* The one PFM reader, shared by merge (parts) and diff: the header is "PF",
 * whitespace, width, whitespace, height, whitespace, the scale, then exactly
 * one whitespace byte before the pixels (bottom row first, 3 floats a pixel).
 * The scale's sign is the byte order (negative: little-endian); a zero scale
 * names none and is refused, as are sides over PLAT_PFM_SIDE_MAX and a file
 * shorter than its pixels. Bytes after the pixels are left to the caller
 * (merge's part trailer). Errors are "PATH: what is wrong" (code 2). */
#define PLAT_PFM_SIDE_MAX 65536
struct plat_pfm {
	int w, h;
	int swap;          /* the file's floats are of the other byte order */
	uint64_t data;     /* offset of the pixels */
	uint64_t end;      /* offset just past them */
};
int plat_pfm_head(struct plat_rfile *f, struct plat_pfm *pfm, struct rt_err *e);
/* Row i in file order (0: the image's bottom row): 3*w floats, host order. */
int plat_pfm_row(struct plat_rfile *f, const struct plat_pfm *pfm, int i, float *dst, struct rt_err *e);

/* Interrupts: SIGINT/SIGTERM set a flag (async-signal-safe, lock-free atomic)
 * that render workers poll; a second signal of the same kind is fatal as
 * usual (the handler resets itself), so a stuck program still stops.
 * plat_interrupted() returns the signal number caught, or 0. */
void plat_interrupt_install(void);
int plat_interrupted(void);
void plat_interrupt_clear(void);

/* Progress bar on stderr, drawn only when stderr is a terminal (the caller
 * handles --quiet); redraws at most ~10 times a second except at 100% and
 * after the terminal is resized; fits the terminal's width. seconds_left < 0
 * means unknown; spp < 0 leaves the samples out. plat_progress_done() clears
 * the bar line. */
void plat_progress(double fraction, double mrays_per_s, double seconds_left, int spp);
void plat_progress_done(void);
/* The bar's text (no control characters) into buf; its length. For tests:
 * _format with no width limit and no spp; _fit within cols - 1 characters
 * (cols 0: no limit). */
int plat_progress_format(char *buf, size_t cap, double fraction, double mrays_per_s,
			 double seconds_left);
int plat_progress_fit(char *buf, size_t cap, int cols, double fraction, double mrays_per_s,
		      double seconds_left, int spp);

/* Machine facts for reports (machine.c): the kernel (uname: system, release,
 * machine) and the CPU model (/proc/cpuinfo's "model name", or "Processor"/
 * "CPU part" on ARM; "unknown CPU" elsewhere) into buf, one line. */
void plat_machine(char *buf, size_t cap);
/* Creates directory path (one level); 0 also when it exists already. */
int plat_mkdir(const char *path, struct rt_err *e);

#endif
