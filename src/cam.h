/* cam.h - cameras: pinhole and thin lens, with a shutter for motion blur.
 *
 *   struct cam c; cam_init(&c, &scene->cam, width, height);
 *   struct ray r = cam_ray(&c, px, py, lu, lv, time);
 *
 * px, py are continuous raster coordinates (0,0 = top-left corner of the
 * image, pixel (x,y) covers [x,x+1) x [y,y+1)); lu, lv in [0,1)^2 pick a point
 * on the lens (ignored for a pinhole); time in [0,1) is the shutter time. */
#ifndef GLINT_CAM_H
#define GLINT_CAM_H

#include "vec.h"
#include "scene.h"

struct cam {
	v3 eye;
	v3 fwd, right, up;     /* orthonormal; right is the image's +x */
	float tan_half;        /* tan(vfov/2) */
	float aspect;          /* width / height */
	int width, height;
	float lens_radius;     /* 0 = pinhole */
	float focus;           /* focus distance along fwd */
	float image_area;      /* area of the image rectangle at distance 1 (for importance) */
};

void cam_init(struct cam *c, const struct camera *in, int width, int height);
/* NULL when cam_init makes a usable frame of in, else what is wrong with it
 * ("eye and look are the same point", ...): the frame cam_init computes in
 * float must come out orthonormal (eye and look so close that |look-eye|^2
 * underflows, or an up vector so short that |fwd x up|^2 does, break it), up
 * must be at least 0.06 degrees (sine 1e-3) off the view direction, and the
 * fov at least 0.001 degrees (light tracing divides by the pixel's area). */
const char *cam_check(const struct camera *in);
struct ray cam_ray(const struct cam *c, float px, float py, float lu, float lv, float time);

/* Light tracing (pinhole): raster position (px, py) of point p and
 * we = 1 / (A_pix cos^3 theta), the pinhole importance times the cosine at
 * the sensor; a surface point's splat is L cos_x we / d^2. 0 when p is
 * behind the camera or outside the image. */
int cam_project(const struct cam *c, v3 p, float *px, float *py, float *we);
/* Thin lens: the same for lens point (lu, lv) in [0,1)^2 (cam_ray's map);
 * *o is that point on the lens (the eye for a pinhole), where the shadow ray
 * must go. The lens pdf cancels: we is the same expression. */
int cam_project_lens(const struct cam *c, v3 p, float lu, float lv, float *px, float *py, float *we, v3 *o);

/* Concentric map of [0,1)^2 to the unit disk (Shirley & Chiu 1997). */
void cam_disk(float u, float v, float *x, float *y);

#endif
