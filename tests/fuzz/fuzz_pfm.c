/* fuzz_pfm.c - the PFM part reader of `glint merge` and the PFM reader of
 * `glint diff`.
 *
 * The input is one or two files cut at FZ_SEP (fuzz.h): in.pfm and in2.pfm,
 * PFM images or glint parts (a PFM and its GLINTPART trailer, merge.h). Each
 * input runs `glint merge` on them (the output format from the input's hash)
 * and `glint diff` of the first against the second (or itself).
 *
 * Known finding left to issue 27 item 5 (fixed elsewhere): merge allocates
 * the trailer's W x H image before it checks that the parts can cover it, so
 * `GLINTPART 0 0 1 1 65536 65536` asks for 48 GiB; inputs whose trailer
 * names more than FZ_MERGE_PIXELS pixels skip merge (diff still runs). */
#include "fuzz.h"
#include "../../src/merge.h"
#include "../../src/metric.h"

#define FZ_MERGE_PIXELS (1L << 20)

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
	(void)argc, (void)argv;
	static const char *const names[] = { "in.pfm", "in2.pfm", NULL };
	fz_init(names);
	fz_writes = 1;
	return 0;
}

/* W x H of the last GLINTPART trailer in d (0 when there is none). */
static long trailer_pixels(const uint8_t *d, size_t n)
{
	static const char tag[] = "GLINTPART ";
	long most = 0;
	for (const uint8_t *p = d; (p = memmem(p, n - (size_t)(p - d), tag, sizeof tag - 1));) {
		char line[128];
		size_t k = n - (size_t)(p - d) < sizeof line - 1 ? n - (size_t)(p - d) : sizeof line - 1;
		memcpy(line, p, k);
		line[k] = '\0';
		long v[6];
		if (sscanf(line, "GLINTPART %ld %ld %ld %ld %ld %ld", &v[0], &v[1], &v[2], &v[3], &v[4], &v[5]) == 6 &&
		    v[4] > 0 && v[5] > 0 && v[4] <= 65536 && v[5] <= 65536 && v[4] * v[5] > most)
			most = v[4] * v[5];
		p++;
	}
	return most;
}

static void fz_one(const uint8_t *data, size_t size)
{
	const uint8_t *part[2];
	size_t len[2];
	int n = fz_split(data, size, part, len, 2);
	fz_put(0, part[0], len[0]);
	fz_put(1, n > 1 ? part[1] : data, n > 1 ? len[1] : 0);
	static const char *const outs[] = { "out.pfm", "out.ppm", "out.png" };
	uint32_t h = fz_hash(data, size);
	struct rt_err e = { "", 0 };
	if (trailer_pixels(data, size) <= FZ_MERGE_PIXELS) {
		char *m1[] = { "merge", "in.pfm", "-o", (char *)outs[h % 3], NULL };
		char *m2[] = { "merge", "in.pfm", "in2.pfm", "-o", (char *)outs[h % 3], NULL };
		fz_say("merge", merge_main(n > 1 ? 5 : 4, n > 1 ? m2 : m1, &e), &e);
	}
	char *d[] = { "diff", "in.pfm", n > 1 ? "in2.pfm" : "in.pfm", NULL };
	fz_say("diff", metric_main(3, d, &e), &e);
}
