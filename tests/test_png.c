/* test_png.c - the PNG writer (built-in or libpng, whichever this build has).
 *
 * Checksums against their published check values; the file decoded
 * independently by tests/png_decode.py (python3's zlib, all five filters,
 * every CRC) and compared pixel for pixel with the PPM of the same image,
 * on noise, a flat image (the longest matches deflate has) and a 5000-pixel
 * wide strip (matches across the window's wrap); a C walk of the chunks
 * (CRCs, the zlib header, and for stored blocks LEN/NLEN, BFINAL, Adler-32);
 * atomic write (no temporary left, a bad directory fails cleanly). */
#define _POSIX_C_SOURCE 200809L
#include "t.h"
#include "../platform/plat.h"
#include <stdint.h>
#include <unistd.h>

static float img[3 * 300 * 200];

static void fill(int w, int h, unsigned seed)
{
	uint32_t s = seed * 2654435761u + 1;
	if (seed == 4) {   /* flat: one colour */
		for (int i = 0; i < 3 * w * h; i++)
			img[i] = i % 3 == 0 ? 0.2f : i % 3 == 1 ? 0.5f : 0.9f;
		return;
	}
	for (int i = 0; i < 3 * w * h; i++) {
		s = s * 1664525u + 1013904223u;
		float u = (float)(s >> 8) / 16777216.0f;
		/* radiance with negatives, values above 1 and tiny values */
		img[i] = i % 97 == 0 ? -0.5f : i % 89 == 0 ? 7.0f : i % 83 == 0 ? 0.001f : u;
	}
}

static unsigned char file[1 << 20];

static uint32_t be32(const unsigned char *p)
{
	return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3];
}

/* Walks the chunks; for stored-only streams also unpacks the scanlines and
 * compares them with plat_srgb8 of the image. Returns mismatch count, or -1
 * when the stream is compressed and only the container was checked (the
 * pixels are then python's to check). */
static long walk(const unsigned char *d, size_t n, int w, int h, int *crc_bad)
{
	static unsigned char z[1 << 20];
	size_t zn = 0, pos = 8;
	*crc_bad = 0;
	while (pos + 12 <= n) {
		uint32_t len = be32(d + pos);
		if (pos + 12 + len > n)
			return 1000000;
		if (plat_crc32(0, d + pos + 4, 4 + len) != be32(d + pos + 8 + len))
			(*crc_bad)++;
		if (memcmp(d + pos + 4, "IDAT", 4) == 0 && zn + len <= sizeof z) {
			memcpy(z + zn, d + pos + 8, len);
			zn += len;
		}
		pos += 12 + len;
	}
	if (zn < 2 || ((z[0] << 8) | z[1]) % 31 != 0 || (z[0] & 0x0F) != 8)
		return 1000000;
	static unsigned char raw[1 << 20];
	size_t rn = 0, zp = 2;
	int final = 0;
	while (!final) {
		if (zp + 5 > zn)
			return 1000000;
		final = z[zp] & 1;
		if ((z[zp] >> 1) != 0)
			return -1; /* compressed block: left to python's zlib */
		unsigned len = z[zp + 1] | z[zp + 2] << 8, nlen = z[zp + 3] | z[zp + 4] << 8;
		if ((len ^ 0xFFFFu) != nlen || zp + 5 + len > zn || rn + len > sizeof raw)
			return 1000000;
		memcpy(raw + rn, z + zp + 5, len);
		rn += len;
		zp += 5 + len;
	}
	if (zp + 4 != zn || be32(z + zp) != plat_adler32(1, raw, rn) || rn != (size_t)h * (1 + 3 * (size_t)w))
		return 1000000;
	/* undo the scanline filters in place (PNG spec 9.2), then compare */
	long bad = 0;
	size_t stride = 1 + 3 * (size_t)w;
	for (int y = 0; y < h; y++) {
		unsigned char *row = raw + (size_t)y * stride + 1;
		const unsigned char *up = y ? row - stride : NULL;
		int type = row[-1];
		bad += type > 4;
		for (int i = 0; i < 3 * w; i++) {
			int a = i >= 3 ? row[i - 3] : 0, b = up ? up[i] : 0, c = up && i >= 3 ? up[i - 3] : 0;
			int p = a + b - c, pa = abs(p - a), pb = abs(p - b), pc = abs(p - c);
			int pred = type == 1 ? a : type == 2 ? b : type == 3 ? (a + b) / 2
				 : type == 4 ? (pa <= pb && pa <= pc ? a : pb <= pc ? b : c) : 0;
			row[i] = (unsigned char)(row[i] + pred);
			bad += row[i] != plat_srgb8(img[(size_t)3 * w * y + i]);
		}
	}
	return bad;
}

/* The system python when there is one: a version-manager shim on PATH can
 * take a second to start. */
static const char *python(void)
{
	return access("/usr/bin/python3", X_OK) == 0 ? "/usr/bin/python3" : "python3";
}

static int have_python(void)
{
	char cmd[128];
	snprintf(cmd, sizeof cmd, "%s -c 'import zlib' >/dev/null 2>&1", python());
	return system(cmd) == 0;
}

int main(void)
{
	/* Published check values: CRC-32/ISO-HDLC of "123456789" and the
	 * Adler-32 example of RFC 1950 implementations ("Wikipedia"). */
	T_CHECK(plat_crc32(0, "123456789", 9) == 0xCBF43926u, "crc32 check value %08x",
		plat_crc32(0, "123456789", 9));
	T_CHECK(plat_crc32(plat_crc32(0, "1234", 4), "56789", 5) == 0xCBF43926u, "crc32 continues");
	T_CHECK(plat_adler32(1, "Wikipedia", 9) == 0x11E60398u, "adler32 check value %08x",
		plat_adler32(1, "Wikipedia", 9));
	/* Adler-32 over more than 5552 bytes (the modulo batching) vs a naive sum. */
	{
		static unsigned char big[20000];
		uint32_t a = 1, b = 0;
		for (int i = 0; i < 20000; i++) {
			big[i] = (unsigned char)(255 - i % 7);
			a = (a + big[i]) % 65521u;
			b = (b + a) % 65521u;
		}
		T_CHECK(plat_adler32(1, big, sizeof big) == ((b << 16) | a), "adler32 long input");
	}
	T_CHECK(plat_image_format_ok("a/b.PNG") && plat_image_format_ok("x.png"), ".png is a known format");

	char dir[] = "/tmp/glint-test-png-XXXXXX";
	if (!mkdtemp(dir)) {
		T_SKIP("cannot make a temporary directory");
		return t_done();
	}
	int py = have_python();
	if (!py)
		T_SKIP("python3 with zlib not found: independent decode not run");
	const int sizes[][2] = { { 1, 1 }, { 37, 23 }, { 300, 200 }, { 300, 200 }, { 5000, 3 } };
	for (int k = 0; k < 5; k++) {
		int w = sizes[k][0], h = sizes[k][1];
		fill(w, h, (unsigned)k + 1);
		char png[256], ppm[256], cmd[1024];
		snprintf(png, sizeof png, "%s/i%d.png", dir, k);
		snprintf(ppm, sizeof ppm, "%s/i%d.ppm", dir, k);
		struct rt_err e = { { 0 }, 0 };
		int rc = plat_image_write(png, img, w, h, &e);
		T_CHECK(rc == 0, "%dx%d png written: %s", w, h, e.msg);
		T_CHECK(plat_image_write(ppm, img, w, h, &e) == 0, "ppm written: %s", e.msg);
		size_t n = 0;
		if (rc != 0 || plat_file_read(png, file, sizeof file, &n, &e) != 0)
			continue;
		T_CHECK(n > 33 && memcmp(file, "\x89PNG\r\n\x1a\n", 8) == 0 && memcmp(file + 12, "IHDR", 4) == 0 &&
				be32(file + 16) == (uint32_t)w && be32(file + 20) == (uint32_t)h,
			"%dx%d: signature and IHDR", w, h);
		int crc_bad;
		long bad = walk(file, n, w, h, &crc_bad);
		T_CHECK(crc_bad == 0, "%dx%d: %d chunk CRCs wrong", w, h, crc_bad);
		T_CHECK(bad == 0 || bad == -1, "%dx%d: chunk walk: %ld mismatches in stored blocks, or a bad "
			"container or zlib header (1000000)", w, h, bad);
		if (py) {
			snprintf(cmd, sizeof cmd, "%s tests/png_decode.py %s %s", python(), png, ppm);
			T_CHECK(system(cmd) == 0, "%dx%d: python decode equals the PPM", w, h);
		}
		remove(png);
		remove(ppm);
	}
	/* Atomic: nothing but the outputs in the directory; a missing directory
	 * is a clear error that names the path. */
	{
		char cmd[512];
		snprintf(cmd, sizeof cmd, "test -z \"$(ls -A %s)\"", dir);
		T_CHECK(system(cmd) == 0, "no temporary files left behind");
		char bad[300];
		snprintf(bad, sizeof bad, "%s/nodir/x.png", dir);
		struct rt_err e = { { 0 }, 0 };
		T_CHECK(plat_image_write(bad, img, 4, 4, &e) != 0 && strstr(e.msg, bad) != NULL,
			"missing directory fails naming the path: %s", e.msg);
	}
	rmdir(dir);
	return t_done();
}
