/* accel_packet_w.h - one packet width's rays and their box and leaf tests:
 * included by accel_packet.h once with PW = 8 (vf8: the closest-hit and
 * any-hit packets) and once with PW = 16 (vf16: AVX-512's any-hit packets,
 * accel_any.c), so that both widths share one text. Names take the width:
 * struct ray8 / ray16, ray8_init / ray16_init, box_hit8 / box_hit16, ... */
#ifndef PW
#error "accel_packet_w.h: define PW (8 or 16); include accel_packet.h, not this file"
#endif

#define PW_CAT2(a, b) a##b
#define PW_CAT(a, b) PW_CAT2(a, b)
#define PW_(name, tail) PW_CAT(PW_CAT(name, PW), tail)   /* PW_(box_hit, ) -> box_hit8 */
#define VW(op) PW_(vf, _##op)                            /* VW(add) -> vf8_add */
#define VT PW_(vf, )
#define MT PW_(vm, )

/* PW rays on the lanes of VT: one instruction per PW rays where VT is one
 * register (vf8 on AVX2, vf16 on AVX-512), halves elsewhere (which still
 * decode each node's planes once for PW rays). */
struct PW_(ray, ) {
	VT ox, oy, oz, dx, dy, dz, ix, iy, iz, tmin;
	VT qx, qy, qz;  /* o * (1/d): the slab test (accel_trav.h) */
	MT nx, ny, nz;  /* lanes whose 1/d is negative on the axis */
	int oct[PW];    /* ray8_octants: each lane's octant (closest hit only) */
	int uni;        /* all in one octant (oct[0]): no per-lane plane select */
};

/* struct ray starts o.x o.y o.z tmin d.x d.y d.z tmax (checked in
 * accel_packet.h): two 4-wide loads per ray and two transposes per 4 rays
 * give the SoA packet, c[k][g] = field k of rays 4g to 4g + 3. */
static inline void PW_(ray, _init)(struct PW_(ray, ) *x, VT *tmax, const struct ray *r)
{
	vf4 c[8][PW / 4];
	for (int g = 0; g < PW / 4; g++) {
		vf4 o[4], d[4];
		for (int i = 0; i < 4; i++) {
			const float *b = (const float *)(const void *)&r[4 * g + i];
			o[i] = vf4_loadu(b);
			d[i] = vf4_loadu(b + 4);
		}
		vf4_transpose(&o[0], &o[1], &o[2], &o[3]);
		vf4_transpose(&d[0], &d[1], &d[2], &d[3]);
		for (int k = 0; k < 4; k++) {
			c[k][g] = o[k];
			c[4 + k][g] = d[k];
		}
	}
	x->ox = VW(from4s)(c[0]); x->oy = VW(from4s)(c[1]); x->oz = VW(from4s)(c[2]); x->tmin = VW(from4s)(c[3]);
	x->dx = VW(from4s)(c[4]); x->dy = VW(from4s)(c[5]); x->dz = VW(from4s)(c[6]); *tmax = VW(from4s)(c[7]);
	/* 1/d as accel_rayx_init computes it (IEEE division), signs from the sign bit */
	VT one = VW(set1)(1.0f);
	x->ix = VW(div)(one, x->dx); x->iy = VW(div)(one, x->dy); x->iz = VW(div)(one, x->dz);
	x->qx = VW(mul)(x->ox, x->ix); x->qy = VW(mul)(x->oy, x->iy); x->qz = VW(mul)(x->oz, x->iz);
	x->nx = VW(signmask)(x->ix); x->ny = VW(signmask)(x->iy); x->nz = VW(signmask)(x->iz);
}

/* One child box against the PW rays when all lanes share the octant: each
 * axis' near and far planes (n*, f*, as splats) are picked once per node. */
static inline int PW_(box_hit, u)(VT nx, VT fx, VT ny, VT fy, VT nz, VT fz, const struct PW_(ray, ) *x, VT tmax,
				  VT *tnear)
{
	VT x0 = VW(fmsub_fast)(nx, x->ix, x->qx), x1 = VW(fmsub_fast)(fx, x->ix, x->qx);
	VT y0 = VW(fmsub_fast)(ny, x->iy, x->qy), y1 = VW(fmsub_fast)(fy, x->iy, x->qy);
	VT z0 = VW(fmsub_fast)(nz, x->iz, x->qz), z1 = VW(fmsub_fast)(fz, x->iz, x->qz);
	VT t0 = VW(max)(x0, VW(max)(y0, VW(max)(z0, x->tmin)));
	VT t1 = VW(min)(x1, VW(min)(y1, VW(min)(z1, tmax)));
	*tnear = t0;
	return PW_(vm, _movemask)(VW(le)(t0, t1));
}

/* The same box for any lanes (accel_box per lane): near and far planes
 * picked per lane by the sign of 1/d. */
static inline int PW_(box_hit, )(VT lx, VT hx, VT ly, VT hy, VT lz, VT hz, const struct PW_(ray, ) *x, VT tmax,
				 VT *tnear)
{
	return PW_(box_hit, u)(VW(select)(x->nx, hx, lx), VW(select)(x->nx, lx, hx), VW(select)(x->ny, hy, ly),
			       VW(select)(x->ny, ly, hy), VW(select)(x->nz, hz, lz), VW(select)(x->nz, lz, hz), x,
			       tmax, tnear);
}

/* A node's four children (planes p) against the PW rays: m[c] the lanes
 * that hit child c, tn[c] their entry distances. oct >= 0: every lane is in
 * octant oct (bit k: 1/d negative on axis k), whose planes are picked by
 * row once for the node; -1: picked lane by lane. Empty slots are inverted
 * infinite boxes (planes_all), left to the caller. */
static inline void PW_(node_hit, )(const struct planes6 *p, int oct, const struct PW_(ray, ) *x, VT tmax, int m[4],
				   VT tn[4])
{
	if (oct >= 0) {
		const float *nx = oct & 1 ? p->hx : p->lx, *fx = oct & 1 ? p->lx : p->hx;
		const float *ny = oct & 2 ? p->hy : p->ly, *fy = oct & 2 ? p->ly : p->hy;
		const float *nz = oct & 4 ? p->hz : p->lz, *fz = oct & 4 ? p->lz : p->hz;
		for (int c = 0; c < 4; c++)
			m[c] = PW_(box_hit, u)(VW(set1)(nx[c]), VW(set1)(fx[c]), VW(set1)(ny[c]), VW(set1)(fy[c]),
					       VW(set1)(nz[c]), VW(set1)(fz[c]), x, tmax, &tn[c]);
	} else {
		for (int c = 0; c < 4; c++)
			m[c] = PW_(box_hit, )(VW(set1)(p->lx[c]), VW(set1)(p->hx[c]), VW(set1)(p->ly[c]),
					      VW(set1)(p->hy[c]), VW(set1)(p->lz[c]), VW(set1)(p->hz[c]), x, tmax, &tn[c]);
	}
}

/* Triangle j of L against the PW rays. */
static inline int PW_(tri_vs, )(const struct leaf_soa *L, uint32_t j, const struct PW_(ray, ) *x, VT tmax, VT *t,
				VT *u, VT *v)
{
	return PW_(tri, _mt)(VW(set1)(L->F[0][j]), VW(set1)(L->F[1][j]), VW(set1)(L->F[2][j]), VW(set1)(L->F[3][j]),
			     VW(set1)(L->F[4][j]), VW(set1)(L->F[5][j]), VW(set1)(L->F[6][j]), VW(set1)(L->F[7][j]),
			     VW(set1)(L->F[8][j]), x->ox, x->oy, x->oz, x->dx, x->dy, x->dz, x->tmin, tmax, t, u, v);
}

/* Lanes whose ray meets the scene's (exact, padded) triangle bounds. */
static inline int PW_(root_hit, )(const struct accel *acc, const struct PW_(ray, ) *x, VT tmax, VT *tn)
{
	box3 b = acc->bounds;
	return PW_(box_hit, )(VW(set1)(b.lo.x), VW(set1)(b.hi.x), VW(set1)(b.lo.y), VW(set1)(b.hi.y),
			      VW(set1)(b.lo.z), VW(set1)(b.hi.z), x, tmax, tn);
}

/* The packet in SIMD form, its rays' tmax, and the lanes of `lanes` whose
 * ray meets the scene's bounds (the first active set). */
static inline int PW_(packet_begin, )(const struct accel *acc, const struct ray *r, int lanes,
				      struct PW_(ray, ) *x, VT *tmax)
{
	PW_(ray, _init)(x, tmax, r);
	VT tn;
	return acc->nqnodes ? PW_(root_hit, )(acc, x, *tmax, &tn) & lanes : 0;
}

#undef MT
#undef VT
#undef VW
#undef PW_
#undef PW_CAT
#undef PW_CAT2
