/* itg_names.c - the method table: names for --method and entry points. */
#include "itg.h"
#include <string.h>

static const char *const method_names[ITG_COUNT] = { "whitted", "distrib", "path", "path-bsdf", "light",
							       "path-nee" };

int itg_method_auto(const struct scene *s)
{
	for (uint32_t i = 0; i < s->nlights; i++)
		if (!light_is_delta(&s->lights[i]))
			return ITG_PATH;
	for (uint32_t i = 0; i < s->nmats; i++)
		if (!mat_whitted_whole(&s->mats[i]))
			return ITG_PATH;
	return ITG_WHITTED;
}

int itg_method_from_name(const char *name)
{
	if (strcmp(name, "auto") == 0)
		return ITG_AUTO;
	for (int m = 0; m < ITG_COUNT; m++)
		if (strcmp(name, method_names[m]) == 0)
			return m;
	return -1;
}

const char *itg_method_name(int method)
{
	return method >= 0 && method < ITG_COUNT ? method_names[method] : "?";
}

const itg_batch_fn itg_radiance_batch[ITG_COUNT] = {
	[ITG_WHITTED] = itg_whitted_batch,
	[ITG_DISTRIB] = itg_distrib_batch,
	[ITG_PATH] = itg_path_batch,
	[ITG_PATH_BSDF] = itg_path_bsdf_batch,
	[ITG_PATH_NEE] = itg_path_nee_batch,
};

const itg_particle_batch_fn itg_particle_batch = itg_light_batch;

size_t itg_ws_bytes(int method)
{
	switch (method) {
	case ITG_WHITTED:
		return itg_whitted_ws_bytes();
	case ITG_DISTRIB:
		return itg_distrib_ws_bytes();
	case ITG_PATH:
	case ITG_PATH_BSDF:
	case ITG_PATH_NEE:
		return itg_path_ws_bytes();
	case ITG_LIGHT:
		return 0;
	}
	size_t most = 0;
	for (int m = 0; m < ITG_COUNT; m++)
		if (itg_ws_bytes(m) > most)
			most = itg_ws_bytes(m);
	return most;
}
