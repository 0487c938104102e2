/* Python objects from the native recorder's C state (py_results.c); call with the GIL. */
#ifndef SSM_PY_RESULTS_H
#define SSM_PY_RESULTS_H

#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include "chunk_core.h"
#include "take_thread.h"

/* None, or the int v */
PyObject *nr_opt(int has, int64_t v);
/* [(start, end, size, data, [(channel, count, index record)])] of one closed set */
PyObject *nr_closed_to_py(const Closed *set);
/* the counts, stamps and gaps of every topic, and the core's and thread's scalars (locks
 * the core while it copies them) */
PyObject *nr_stats(Core *c, const Taker *tk);

#endif
