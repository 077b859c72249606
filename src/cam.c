/* cam.c - pinhole and thin-lens ray generation. */
#include "cam.h"

void cam_init(struct cam *c, const struct camera *in, int width, int height)
{
	c->eye = in->eye;
	c->fwd = v3_norm(v3_sub(in->look, in->eye));
	c->right = v3_norm(v3_cross(c->fwd, in->up));
	c->up = v3_cross(c->right, c->fwd);
	c->tan_half = tanf(0.5f * in->vfov * GL_PI / 180.0f);
	c->width = width;
	c->height = height;
	c->aspect = (float)width / (float)height;
	c->lens_radius = in->aperture;
	c->focus = in->focus > 0.0f ? in->focus : v3_len(v3_sub(in->look, in->eye));
	c->image_area = 4.0f * c->tan_half * c->tan_half * c->aspect;
}

void cam_disk(float u, float v, float *x, float *y)
{
	float a = 2.0f * u - 1.0f, b = 2.0f * v - 1.0f, r, phi;
	if (a == 0.0f && b == 0.0f) {
		*x = *y = 0.0f;
		return;
	}
	if (fabsf(a) > fabsf(b)) {
		r = a;
		phi = (GL_PI / 4.0f) * (b / a);
	} else {
		r = b;
		phi = (GL_PI / 2.0f) - (GL_PI / 4.0f) * (a / b);
	}
	*x = r * cosf(phi);
	*y = r * sinf(phi);
}

struct ray cam_ray(const struct cam *c, float px, float py, float lu, float lv, float time)
{
	float sx = (2.0f * px / (float)c->width - 1.0f) * c->tan_half * c->aspect;
	float sy = (1.0f - 2.0f * py / (float)c->height) * c->tan_half;
	v3 d = v3_add(c->fwd, v3_add(v3_scale(c->right, sx), v3_scale(c->up, sy)));
	struct ray r;
	r.o = c->eye;
	if (c->lens_radius > 0.0f) {
		/* thin lens: the ray through the lens point meets the pinhole ray on
		 * the plane of focus (Cook, Porter, Carpenter 1984) */
		float dx, dy;
		cam_disk(lu, lv, &dx, &dy);
		v3 focal = v3_madd(c->eye, d, c->focus);
		r.o = v3_add(c->eye, v3_add(v3_scale(c->right, dx * c->lens_radius),
					    v3_scale(c->up, dy * c->lens_radius)));
		d = v3_sub(focal, r.o);
	}
	r.d = v3_norm(d);
	r.tmin = 0.0f;
	r.tmax = GL_INF;
	r.time = time;
	return r;
}
