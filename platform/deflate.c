/* deflate.c - the zlib/deflate encoder of deflate.h. */
#include "plat.h"
#include "deflate.h"
#include <string.h>

static const uint16_t len_base[29] = { 3, 4, 5, 6, 7, 8, 9, 10, 11, 13, 15, 17, 19, 23, 27, 31,
				       35, 43, 51, 59, 67, 83, 99, 115, 131, 163, 195, 227, 258 };
static const unsigned char len_extra[29] = { 0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2,
					     2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0 };
static const uint16_t dist_base[30] = { 1, 2, 3, 4, 5, 7, 9, 13, 17, 25, 33, 49, 65, 97, 129,
					193, 257, 385, 513, 769, 1025, 1537, 2049, 3073, 4097,
					6145, 8193, 12289, 16385, 24577 };
static const unsigned char dist_extra[30] = { 0, 0, 0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6,
					      6, 7, 7, 8, 8, 9, 9, 10, 10, 11, 11, 12, 12, 13, 13 };
/* the order code-length code lengths are sent in (RFC 1951 3.2.7) */
static const unsigned char clen_order[19] = { 16, 17, 18, 0, 8, 7, 9, 6, 10, 5,
					      11, 4, 12, 3, 13, 2, 14, 1, 15 };

/* ---- bits out, least significant first ---- */

static void out_flush(struct plat_deflate *d)
{
	if (d->nout && !d->err && d->sink(d->sink_ctx, d->out, (size_t)d->nout))
		d->err = 1;
	d->nout = 0;
}

static void out_byte(struct plat_deflate *d, unsigned char b)
{
	d->out[d->nout++] = b;
	if (d->nout == PLAT_DEFLATE_OUT)
		out_flush(d);
}

static void put_bits(struct plat_deflate *d, uint32_t v, int n)
{
	d->bits |= (uint64_t)v << d->nbits;
	d->nbits += n;
	while (d->nbits >= 8) {
		out_byte(d, (unsigned char)d->bits);
		d->bits >>= 8;
		d->nbits -= 8;
	}
}

static void align_byte(struct plat_deflate *d)
{
	if (d->nbits)
		put_bits(d, 0, 8 - d->nbits);
}

/* ---- Huffman codes ---- */

/* Code lengths for n symbols of the given counts, none longer than limit:
 * Huffman's merge of the two least counts, repeated; where the tree comes out
 * too deep, the counts are halved (kept non-zero) and it is built again. One
 * used symbol gets a 1-bit code beside an unused partner, as decoders want a
 * complete code. */
static void huff_lengths(const uint32_t *count, int n, int limit, unsigned char *len)
{
	uint32_t w[2 * 288];
	int16_t parent[2 * 288], live[288];
	uint32_t c[288];
	for (int i = 0; i < n; i++)
		c[i] = count[i];
	for (;;) {
		int nlive = 0, nodes = n;
		for (int i = 0; i < n; i++) {
			len[i] = 0;
			parent[i] = -1;
			w[i] = c[i];
			if (c[i])
				live[nlive++] = (int16_t)i;
		}
		if (nlive == 0)
			return;
		if (nlive == 1) {
			len[live[0]] = 1;
			len[live[0] == 0 ? 1 : 0] = 1;
			return;
		}
		while (nlive > 1) {
			int a = 0, b = 1;   /* the two least, a <= b */
			if (w[live[b]] < w[live[a]])
				a = 1, b = 0;
			for (int k = 2; k < nlive; k++) {
				if (w[live[k]] < w[live[a]])
					b = a, a = k;
				else if (w[live[k]] < w[live[b]])
					b = k;
			}
			int node = nodes++;
			w[node] = w[live[a]] + w[live[b]];
			parent[node] = -1;
			parent[live[a]] = parent[live[b]] = (int16_t)node;
			int hi = a > b ? a : b, lo = a < b ? a : b;
			live[lo] = (int16_t)node;
			live[hi] = live[--nlive];
		}
		int deepest = 0;
		for (int i = 0; i < n; i++) {
			if (!c[i])
				continue;
			int depth = 0;
			for (int p = parent[i]; p >= 0; p = parent[p])
				depth++;
			len[i] = (unsigned char)depth;
			if (depth > deepest)
				deepest = depth;
		}
		if (deepest <= limit)
			return;
		for (int i = 0; i < n; i++)
			if (c[i])
				c[i] = (c[i] >> 1) | 1;
	}
}

/* Canonical codes (RFC 1951 3.2.2), bit-reversed for LSB-first output. */
static void huff_codes(const unsigned char *len, int n, uint16_t *code)
{
	uint16_t count[16] = { 0 }, next[16];
	for (int i = 0; i < n; i++)
		count[len[i]]++;
	count[0] = 0;
	uint16_t c = 0;
	for (int b = 1; b < 16; b++) {
		c = (uint16_t)((c + count[b - 1]) << 1);
		next[b] = c;
	}
	for (int i = 0; i < n; i++) {
		if (!len[i])
			continue;
		uint16_t v = next[len[i]]++, r = 0;
		for (int b = 0; b < len[i]; b++)
			r = (uint16_t)((r << 1) | ((v >> b) & 1));
		code[i] = r;
	}
}

/* ---- symbols ---- */

static int dist_sym(const struct plat_deflate *d, unsigned dist)
{
	unsigned x = dist - 1;
	return x < 256 ? d->dist_code[x] : d->dist_code[256 + (x >> 7)];
}

static void tables_init(struct plat_deflate *d)
{
	for (int c = 0; c < 29; c++) {
		/* 258 has code 285 of its own, though 227 + 31 would reach it */
		int top = c == 28 ? DEFL_MAX_MATCH : len_base[c + 1] - 1;
		for (int l = len_base[c]; l <= top; l++)
			d->len_code[l] = (unsigned char)c;
	}
	for (int c = 0; c < 30; c++) {
		unsigned lo = dist_base[c] - 1u, hi = lo + (1u << dist_extra[c]);
		for (unsigned x = lo; x < hi; x++) {
			if (x < 256)
				d->dist_code[x] = (unsigned char)c;
			else
				d->dist_code[256 + (x >> 7)] = (unsigned char)c;
		}
	}
}

/* The bits a block of the given lengths would take, header aside. */
static uint64_t block_bits(const uint32_t *fl, const uint32_t *fd, const unsigned char *ll,
			   const unsigned char *dl)
{
	uint64_t n = 0;
	for (int i = 0; i < 286; i++)
		n += (uint64_t)fl[i] * (ll[i] + (i >= 257 ? len_extra[i - 257] : 0));
	for (int i = 0; i < 30; i++)
		n += (uint64_t)fd[i] * (dl[i] + dist_extra[i]);
	return n;
}

/* The run-length form of the code lengths (RFC 1951 3.2.7): symbols 0..18,
 * extra bits in the high byte. Returns the count. */
static int rle_lengths(const unsigned char *lens, int n, uint16_t *rle)
{
	int k = 0;
	for (int i = 0; i < n;) {
		int v = lens[i], run = 1;
		while (i + run < n && lens[i + run] == v)
			run++;
		if (v == 0 && run >= 3) {
			int r = run > 138 ? 138 : run;
			rle[k++] = r >= 11 ? (uint16_t)(18 | (r - 11) << 8) : (uint16_t)(17 | (r - 3) << 8);
			i += r;
		} else if (v != 0 && run >= 4) {
			rle[k++] = (uint16_t)v;
			int r = run - 1 > 6 ? 6 : run - 1;
			rle[k++] = (uint16_t)(16 | (r - 3) << 8);
			i += 1 + r;
		} else {
			rle[k++] = (uint16_t)v;
			i++;
		}
	}
	return k;
}

static void emit_symbols(struct plat_deflate *d, const uint16_t *lc, const unsigned char *ll,
			 const uint16_t *dc, const unsigned char *dl)
{
	for (int i = 0; i < d->nsym; i++) {
		unsigned s = d->sym[i];
		if (s < 256) {
			put_bits(d, lc[s], ll[s]);
			continue;
		}
		unsigned len = s - 256, c = d->len_code[len];
		put_bits(d, lc[257 + c], ll[257 + c]);
		put_bits(d, len - len_base[c], len_extra[c]);
		unsigned dist = d->dist[i];
		int dcode = dist_sym(d, dist);
		put_bits(d, dc[dcode], dl[dcode]);
		put_bits(d, dist - dist_base[dcode], dist_extra[dcode]);
	}
	put_bits(d, lc[256], ll[256]);
}

/* Writes the pending symbols as one block, fixed or dynamic, whichever is
 * smaller. */
static void flush_block(struct plat_deflate *d, int last)
{
	uint32_t fl[286] = { 0 }, fd[30] = { 0 };
	for (int i = 0; i < d->nsym; i++) {
		unsigned s = d->sym[i];
		if (s < 256) {
			fl[s]++;
		} else {
			fl[257 + d->len_code[s - 256]]++;
			fd[dist_sym(d, d->dist[i])]++;
		}
	}
	fl[256] = 1;
	unsigned char fix_l[288], fix_d[30], dyn_l[286], dyn_d[30];
	for (int i = 0; i < 288; i++)
		fix_l[i] = i < 144 ? 8 : i < 256 ? 9 : i < 280 ? 7 : 8;
	memset(fix_d, 5, sizeof fix_d);
	huff_lengths(fl, 286, 15, dyn_l);
	huff_lengths(fd, 30, 15, dyn_d);
	int any_dist = 0;
	for (int i = 0; i < 30; i++)
		any_dist |= fd[i] != 0;
	if (!any_dist)   /* no matches: a complete two-code tree all the same */
		dyn_d[0] = dyn_d[1] = 1;

	int hlit = 286, hdist = 30;
	while (hlit > 257 && !dyn_l[hlit - 1])
		hlit--;
	while (hdist > 1 && !dyn_d[hdist - 1])
		hdist--;
	unsigned char all[286 + 30];
	memcpy(all, dyn_l, (size_t)hlit);
	memcpy(all + hlit, dyn_d, (size_t)hdist);
	uint16_t rle[286 + 30];
	int nrle = rle_lengths(all, hlit + hdist, rle);
	uint32_t fc[19] = { 0 };
	for (int i = 0; i < nrle; i++)
		fc[rle[i] & 31]++;
	unsigned char cl[19];
	huff_lengths(fc, 19, 7, cl);
	int hclen = 19;
	while (hclen > 4 && !cl[clen_order[hclen - 1]])
		hclen--;
	uint64_t head = 5 + 5 + 4 + 3 * (uint64_t)hclen;
	for (int i = 0; i < nrle; i++) {
		int s = rle[i] & 31;
		head += cl[s] + (s == 16 ? 2 : s == 17 ? 3 : s == 18 ? 7 : 0);
	}
	uint64_t dyn = head + block_bits(fl, fd, dyn_l, dyn_d);
	uint64_t fix = block_bits(fl, fd, fix_l, fix_d);

	uint16_t lc[288], dc[30];
	if (fix <= dyn) {
		put_bits(d, last ? 1u : 0u, 1);
		put_bits(d, 1, 2);   /* BTYPE 01: fixed codes */
		huff_codes(fix_l, 288, lc);
		huff_codes(fix_d, 30, dc);
		emit_symbols(d, lc, fix_l, dc, fix_d);
	} else {
		put_bits(d, last ? 1u : 0u, 1);
		put_bits(d, 2, 2);   /* BTYPE 10: dynamic codes */
		put_bits(d, (uint32_t)(hlit - 257), 5);
		put_bits(d, (uint32_t)(hdist - 1), 5);
		put_bits(d, (uint32_t)(hclen - 4), 4);
		for (int i = 0; i < hclen; i++)
			put_bits(d, cl[clen_order[i]], 3);
		uint16_t cc[19];
		huff_codes(cl, 19, cc);
		for (int i = 0; i < nrle; i++) {
			int s = rle[i] & 31, x = rle[i] >> 8;
			put_bits(d, cc[s], cl[s]);
			if (s >= 16)
				put_bits(d, (uint32_t)x, s == 16 ? 2 : s == 17 ? 3 : 7);
		}
		huff_codes(dyn_l, 286, lc);
		huff_codes(dyn_d, 30, dc);
		emit_symbols(d, lc, dyn_l, dc, dyn_d);
	}
	d->nsym = 0;
}

static void add_sym(struct plat_deflate *d, unsigned s, unsigned dist)
{
	d->sym[d->nsym] = (uint16_t)s;
	d->dist[d->nsym] = (uint16_t)dist;
	if (++d->nsym == DEFL_SYMS)
		flush_block(d, 0);
}

/* ---- LZ77 ---- */

static unsigned char at(const struct plat_deflate *d, uint32_t p) { return d->win[p & (DEFL_BUF - 1)]; }

static uint32_t hash3(const struct plat_deflate *d, uint32_t p)
{
	uint32_t v = at(d, p) | (uint32_t)at(d, p + 1) << 8 | (uint32_t)at(d, p + 2) << 16;
	return (v * 2654435761u) >> (32 - DEFL_HASH_BITS);   /* Knuth's multiplicative hash */
}

/* p goes at the head of its hash chain (it has 3 bytes after it). */
static void insert(struct plat_deflate *d, uint32_t p)
{
	uint32_t h = hash3(d, p), prev = d->head[h];
	uint32_t back = prev ? p - (prev - 1) : 0;
	d->link[p & (DEFL_WIN - 1)] = (uint16_t)(back < DEFL_WIN ? back : 0);
	d->head[h] = p + 1;
}

/* The longest match for position p among its chain, no longer than max;
 * returns its length (0 below DEFL_MIN_MATCH) and sets *dist. */
static int longest(const struct plat_deflate *d, uint32_t p, int max, unsigned *dist)
{
	if (max < DEFL_MIN_MATCH)
		return 0;
	uint32_t h = d->head[hash3(d, p)];
	if (!h)
		return 0;
	uint32_t c = h - 1;
	int best = 0, tries = DEFL_MAX_CHAIN;
	while (tries-- > 0 && c < p && p - c < DEFL_WIN) {
		if (at(d, c + (uint32_t)best) == at(d, p + (uint32_t)best)) {
			int n = 0;
			while (n < max && at(d, c + (uint32_t)n) == at(d, p + (uint32_t)n))
				n++;
			if (n > best) {
				best = n;
				*dist = p - c;
				if (n >= DEFL_NICE_MATCH || n == max)
					break;
			}
		}
		uint16_t back = d->link[c & (DEFL_WIN - 1)];
		if (!back || back > c)
			break;
		c -= back;
	}
	return best >= DEFL_MIN_MATCH ? best : 0;
}

/* Codes the window up to DEFL_LOOKAHEAD bytes from its end, or to the end when
 * final. */
static void compress(struct plat_deflate *d, int final)
{
	uint32_t p = d->pos, end = d->filled;
	while (final ? p < end : end - p > DEFL_LOOKAHEAD) {
		int room = (int)(end - p < DEFL_MAX_MATCH ? end - p : DEFL_MAX_MATCH);
		unsigned dist = 0;
		int len = room >= DEFL_MIN_MATCH ? longest(d, p, room, &dist) : 0;
		if (room >= DEFL_MIN_MATCH)
			insert(d, p);
		if (len && len < DEFL_LAZY_BELOW && room > DEFL_MIN_MATCH) {
			/* a longer match one byte on makes this byte a literal */
			unsigned dist2 = 0;
			uint32_t ahead = end - (p + 1);
			int len2 = longest(d, p + 1, ahead < DEFL_MAX_MATCH ? (int)ahead : DEFL_MAX_MATCH, &dist2);
			if (len2 > len) {
				add_sym(d, at(d, p), 0);
				p++;
				continue;
			}
		}
		if (len) {
			add_sym(d, 256u + (unsigned)len, dist);
			for (uint32_t q = p + 1; q < p + (uint32_t)len; q++)
				if (end - q >= DEFL_MIN_MATCH)
					insert(d, q);
			p += (uint32_t)len;
		} else {
			add_sym(d, at(d, p), 0);
			p++;
		}
	}
	d->pos = p;
}

/* Appends n bytes of the filtered stream, coding as the window fills. */
void plat_deflate_feed(struct plat_deflate *d, const unsigned char *src, size_t n)
{
	d->adler = plat_adler32(d->adler, src, n);
	while (n) {
		uint32_t room = d->pos + DEFL_WIN - d->filled;   /* keeps DEFL_WIN bytes of history */
		if (room == 0) {
			compress(d, 0);
			continue;
		}
		size_t k = n < room ? n : room;
		uint32_t w = d->filled & (DEFL_BUF - 1);
		size_t first = k < (size_t)(DEFL_BUF - w) ? k : (size_t)(DEFL_BUF - w);
		memcpy(d->win + w, src, first);
		memcpy(d->win, src + first, k - first);
		d->filled += (uint32_t)k;
		src += k;
		n -= k;
		compress(d, 0);
	}
}


void plat_deflate_begin(struct plat_deflate *d, plat_deflate_sink sink, void *ctx)
{
	memset(d->head, 0, sizeof d->head);
	d->filled = d->pos = 0;
	d->adler = 1;
	d->nsym = d->nout = d->nbits = 0;
	d->bits = 0;
	d->sink = sink;
	d->sink_ctx = ctx;
	d->err = 0;
	tables_init(d);
	/* CMF 0x78: deflate, 32 KiB window; FLG 0x9C: the default level, no
	 * dictionary, (CMF*256+FLG) % 31 == 0 */
	out_byte(d, 0x78);
	out_byte(d, 0x9C);
}

int plat_deflate_end(struct plat_deflate *d)
{
	compress(d, 1);
	flush_block(d, 1);
	align_byte(d);
	for (int s = 24; s >= 0; s -= 8)
		out_byte(d, (unsigned char)(d->adler >> s));
	out_flush(d);
	return d->err ? -1 : 0;
}
