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

static int unit(v3 a) { return fabsf(v3_len(a) - 1.0f) <= 1e-3f; }

const char *cam_check(const struct camera *in)
{
	v3 d = v3_sub(in->look, in->eye);
	if (v3_is_zero(d))
		return "eye and look are the same point";
	v3 fwd = v3_norm(d);
	if (!unit(fwd))
		return "eye and look are too close together for float maths";
	/* the angle to up, free of up's length: in double */
	double u[3] = { in->up.x, in->up.y, in->up.z }, ul = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
	if (!(ul > 0.0))
		return "up is zero";
	double cx = fwd.y * u[2] - fwd.z * u[1], cy = fwd.z * u[0] - fwd.x * u[2], cz = fwd.x * u[1] - fwd.y * u[0];
	if (!(sqrt(cx * cx + cy * cy + cz * cz) >= 1e-3 * ul))
		return "up is parallel to the view direction (within 0.06 degrees)";
	/* what cam_init does with it */
	v3 right = v3_norm(v3_cross(fwd, in->up));
	if (!unit(right) || !(fabsf(v3_dot(right, fwd)) <= 1e-3f))
		return "up is too short or too long for float maths";
	if (!(in->vfov >= 1e-3f))
		return "fov is below 0.001 degrees";
	return NULL;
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

/* Light tracing: where a point lands on the raster, and the camera's
 * importance. A pixel's value is the mean radiance over its rectangle on the
 * image plane at distance 1 (box filter), so for a point x seen along a ray
 * at angle theta to the axis, a distance d away, a unit of radiance from x
 * contributes cos_x / (d^2 A_pix cos^3 theta) per unit area of x: the image
 * plane element is dA = dw / cos^3 theta and dw = cos_x dA_x / d^2. This is
 * W_e cos theta with W_e = 1 / (A_pix cos^4 theta) (Veach 1997, sec. 10.3);
 * *we returns 1 / (A_pix cos^3 theta), the caller adds cos_x / d^2.
 *
 * Thin lens: a lens point is drawn uniformly (lu, lv, the same concentric
 * map as cam_ray); the ray from it through x meets the plane of focus at a
 * point whose pinhole projection is the raster position. For that lens point
 * the plane of focus maps to the image plane by 1/focus, so dA_image =
 * dw / cos^3 theta again, theta now the angle of the ray from the lens point;
 * the lens average (1/A_lens) cancels the uniform lens pdf: the same we. */
int cam_project_lens(const struct cam *c, v3 p, float lu, float lv, float *px, float *py, float *we, v3 *o)
{
	v3 org = c->eye;
	if (c->lens_radius > 0.0f) {
		float dx, dy;
		cam_disk(lu, lv, &dx, &dy);
		org = v3_add(c->eye, v3_add(v3_scale(c->right, dx * c->lens_radius), v3_scale(c->up, dy * c->lens_radius)));
	}
	v3 d = v3_sub(p, org);
	float z = v3_dot(d, c->fwd);
	if (!(z > 0.0f))
		return 0;
	/* the point on the plane of focus along this ray, seen from the eye */
	v3 q = v3_sub(v3_madd(org, d, c->focus / z), c->eye);
	if (c->lens_radius <= 0.0f)
		q = d;
	float qz = v3_dot(q, c->fwd);
	float sx = v3_dot(q, c->right) / qz, sy = v3_dot(q, c->up) / qz;
	float x = (sx / (c->tan_half * c->aspect) + 1.0f) * 0.5f * (float)c->width;
	float y = (1.0f - sy / c->tan_half) * 0.5f * (float)c->height;
	if (!(x >= 0.0f && x < (float)c->width && y >= 0.0f && y < (float)c->height))
		return 0;
	float ct = z / v3_len(d);
	float a_pix = c->image_area / ((float)c->width * (float)c->height);
	*px = x;
	*py = y;
	*we = 1.0f / (a_pix * ct * ct * ct);
	*o = org;
	return 1;
}

int cam_project(const struct cam *c, v3 p, float *px, float *py, float *we)
{
	v3 o;
	/* the lens centre: the pinhole projection */
	return cam_project_lens(c, p, 0.5f, 0.5f, px, py, we, &o);
}
