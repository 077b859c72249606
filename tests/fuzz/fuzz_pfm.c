/* fuzz_pfm.c - the PFM part reader of `glint merge` and the PFM reader of
 * `glint diff`.
 *
 * The input is one or two files cut at FZ_SEP (fuzz.h): in.pfm and in2.pfm,
 * PFM images or glint parts (a PFM and its GLINTPART trailer, merge.h). Each
 * input runs `glint merge` on them (the output format from the input's hash)
 * and `glint diff` of the first against the second (or itself).
 * Every input runs merge: it checks a part's header against its file before
 * it allocates (the 48 GiB that `GLINTPART 0 0 1 1 65536 65536` once asked
 * for is tests/data/part_v1_huge.pfm's regression). */
#include "fuzz.h"
#include "../../src/merge.h"
#include "../../src/metric.h"


int LLVMFuzzerInitialize(int *argc, char ***argv)
{
	(void)argc, (void)argv;
	static const char *const names[] = { "in.pfm", "in2.pfm", NULL };
	fz_init(names);
	fz_writes = 1;
	return 0;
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
	char *m1[] = { "merge", "in.pfm", "-o", (char *)outs[h % 3], NULL };
	char *m2[] = { "merge", "in.pfm", "in2.pfm", "-o", (char *)outs[h % 3], NULL };
	fz_say("merge", merge_main(n > 1 ? 5 : 4, n > 1 ? m2 : m1, &e), &e);
	char *d[] = { "diff", "in.pfm", n > 1 ? "in2.pfm" : "in.pfm", NULL };
	fz_say("diff", metric_main(3, d, &e), &e);
}
