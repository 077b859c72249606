/* crc.c - CRC-32 and Adler-32, the two checksums of a PNG file.
 *
 * CRC-32 is the ISO 3309 / ITU-T V.42 polynomial in its reflected form
 * 0xEDB88320, table driven (Sarwate 1988); PNG puts one after every chunk.
 * Adler-32 (RFC 1950 section 8.2) closes a zlib stream: two running sums
 * modulo 65521, the largest prime below 2^16. Both are exposed so tests can
 * check them against the published check values. */
#include "plat.h"

static uint32_t crc_table_entry(uint32_t c)
{
	for (int k = 0; k < 8; k++)
		c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
	return c;
}

uint32_t plat_crc32(uint32_t prev, const void *data, size_t n)
{
	/* The table is built on the stack each call (1 KB, 2048 shifts): no
	 * static state, so no race when threads write images at once. */
	uint32_t table[256];
	for (uint32_t i = 0; i < 256; i++)
		table[i] = crc_table_entry(i);
	const unsigned char *p = data;
	uint32_t c = prev ^ 0xFFFFFFFFu;
	for (size_t i = 0; i < n; i++)
		c = table[(c ^ p[i]) & 0xFFu] ^ (c >> 8);
	return c ^ 0xFFFFFFFFu;
}

uint32_t plat_adler32(uint32_t prev, const void *data, size_t n)
{
	const unsigned char *p = data;
	uint32_t a = prev & 0xFFFFu, b = prev >> 16;
	while (n > 0) {
		/* 5552 bytes is the most that cannot overflow 32 bits (RFC 1950). */
		size_t k = n < 5552 ? n : 5552;
		n -= k;
		while (k--) {
			a += *p++;
			b += a;
		}
		a %= 65521u;
		b %= 65521u;
	}
	return (b << 16) | a;
}
