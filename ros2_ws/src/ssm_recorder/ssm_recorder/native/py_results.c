/* What the native recorder hands to Python: a set of closed chunks, and its counts, stamps
 * and gaps (``NativeCore.next_closed`` and ``NativeCore.stats``). Needs the GIL. */
#include "py_results.h"

#include <string.h>

PyObject *nr_opt(int has, int64_t v) {
  if (!has) Py_RETURN_NONE;
  return PyLong_FromLongLong(v);
}

PyObject *nr_closed_to_py(const Closed *set) {
  PyObject *out = PyList_New(set->n);
  if (!out) return NULL;
  for (int i = 0; i < set->n; i++) {
    const Stream *s = &set->chunks[i];
    PyObject *idx = PyList_New(s->nidx);
    if (!idx) goto fail;
    for (int k = 0; k < s->nidx; k++) {
      PyObject *t = Py_BuildValue("iLy#", s->idx_cid[k], (long long)s->idx_count[k],
                                  (const char *)s->idx[k].p, (Py_ssize_t)s->idx[k].len);
      if (!t) {
        Py_DECREF(idx);
        goto fail;
      }
      PyList_SET_ITEM(idx, k, t);
    }
    PyObject *item = Py_BuildValue("LLny#N", (long long)s->start, (long long)s->end,
                                   (Py_ssize_t)s->data.len, (const char *)s->data.p,
                                   (Py_ssize_t)s->data.len, idx);
    if (!item) goto fail;
    PyList_SET_ITEM(out, i, item);
  }
  return out;
fail:
  Py_DECREF(out);
  return NULL;
}

PyObject *nr_stats(Core *c, const Taker *tk) {
  pthread_mutex_lock(&c->lock);
  Core snap_head = *c; /* the scalars */
  Topic *topics = PyMem_Malloc(sizeof(Topic) * (c->ntopics ? c->ntopics : 1));
  if (topics) memcpy(topics, c->topics, sizeof(Topic) * c->ntopics);
  int64_t consumed = 0;
  int has_consumed = cc_consumed_locked(c, &consumed);
  pthread_mutex_unlock(&c->lock);
  if (!topics) return PyErr_NoMemory();
  PyObject *list = PyList_New(snap_head.ntopics);
  for (int i = 0; list && i < snap_head.ntopics; i++) {
    Topic *t = &topics[i];
    Gaps *g = &t->gaps;
    PyObject *holes = PyList_New(g->nholes);
    for (int k = 0; holes && k < g->nholes; k++) {
      PyObject *h = Py_BuildValue("(LL)", (long long)g->holes[k][0], (long long)g->holes[k][1]);
      if (!h) {
        Py_CLEAR(holes);
        break;
      }
      PyList_SET_ITEM(holes, k, h);
    }
    PyObject *d = holes ? Py_BuildValue(
        "{sLsNsNsLsNsNsLsLsLsLsNsL}", "count", (long long)t->count,
        "first_ns", nr_opt(t->has_first, t->first), "last_ns", nr_opt(t->has_first, t->last),
        "gap_count", (long long)g->count, "gap_first_ns", nr_opt(g->has_last, g->first),
        "gap_last_ns", nr_opt(g->has_last, g->last), "missing", (long long)g->missing,
        "gaps", (long long)g->gaps, "out_of_order", (long long)g->out_of_order,
        "off_grid", (long long)g->off_grid, "holes", holes,
        "stamp_errors", (long long)t->stamp_errors) : NULL;
    if (!d) {
      Py_CLEAR(list);
      break;
    }
    PyList_SET_ITEM(list, i, d);
  }
  PyMem_Free(topics);
  if (!list) return NULL;
  return Py_BuildValue("{sNsNsLsNsNsLsisisLsL}", "topics", list,
                       "last_clock_ns", nr_opt(snap_head.has_last_clock, snap_head.last_clock),
                       "last_log_ns", (long long)snap_head.last_log,
                       "progress_ns", nr_opt(snap_head.has_progress, snap_head.progress_ns),
                       "consumed_ns", nr_opt(has_consumed, consumed),
                       "closed_sets", (long long)snap_head.closed_sets,
                       "stopped", snap_head.stopped, "take_status", tk->take_status,
                       "taken", (long long)tk->taken,
                       "publish_errors", (long long)tk->publish_errors);
}
