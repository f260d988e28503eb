/* Shared by the flat and the smooth subdivision (subdivide.c, subdivide_smooth.c). */
#ifndef PRT_SCENE_SUBDIVIDE_INTERNAL_H
#define PRT_SCENE_SUBDIVIDE_INTERNAL_H

#include "scene/scene.h"

/* One level of prt_scene_subdivide: each triangle -> four, flat midpoints.
 * With parents non-NULL, *parents receives (caller frees) the two ends
 * (a, b) of the edge of every new vertex, 2 entries per vertex from the old
 * vertex count on; on failure the scene is unchanged and nothing is returned. */
bool prt_scene_subdivide_once(prt_scene *s, uint32_t **parents, prt_error *err);

#endif
