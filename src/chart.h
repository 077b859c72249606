/* chart.h - glint chart: speed against accuracy for every method on a suite
 * of scenes, in process (one load and one BVH per scene).
 *
 *   glint chart [-o DIR] [--quick] [-j N] [SCENE...]
 *
 * Per scene, DIR gets NAME.csv (one row per method, mode and budget),
 * NAME.svg (log-log relMSE against seconds), NAME-strip.png (every method at
 * one equal time budget above its false-colour error) and NAME-ref.pfm (the
 * reference); DIR/index.md links them with the efficiency table, the command
 * and the machine. */
#ifndef GLINT_CHART_H
#define GLINT_CHART_H

#include "err.h"

/* argv[0] is "chart"; version goes into the index. */
int chart_main(int argc, char **argv, const char *version, struct rt_err *e);

#endif
