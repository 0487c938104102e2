/* ssm_recorder._native: the recorder's hot path as a CPython type, and a thread that takes
 * serialized messages from rcl subscriptions without the GIL.
 *
 * Why C: on two cores the lockstep graph is bound by its CPU, and the Python recorder's
 * share of it (its executor's hand-off, the per-message Python, the chunk parts) kept the
 * graph's real-time factor at 0.87 of a run without recording (docs/BENCHMARK.md,
 * "Session 12"). Here a message costs a lock, a memcpy and a few counters. The Python side
 * (ssm_recorder.core.native) keeps everything else: the bag's set-up, the flush thread
 * (zstd, CRC, the chunk records, the file), the report, repair. rosbag2's own C++ recorder
 * is not installable from this machine's registries, and would pay a DDS reader of every
 * topic in a process of its own.
 *
 * NativeCore(topics, max_chunk_bytes, max_chunk_age_s, progress_period_steps)
 *   topics: a sequence of (channel_id, stream, stamp, is_clock, is_stream, grid, period_ns)
 *   .write(i, data) -> progress [ns] or None     (RecorderCore.on_message)
 *   .sink(i) -> callable(data)                   (the plant's hand-over: writes, publishes)
 *   .set_publisher(rcl_publisher_t address, enabled)   progress publishing in C
 *   .publish(t_ns)
 *   .start_take([(i, rcl_subscription_t address)], rcl_context_t address, pass_gap_us)
 *   .stop_take() -> (status, taken)
 *   .flush(), .maybe_flush(), .next_closed(timeout_s), .close_queue(), .stop()
 *   .stats(), .consumed(), .flush_progress(), .set_progress(t_ns), .last_log()
 * The addresses are rclpy's (``handle.pointer``); the caller keeps those objects alive
 * until stop_take() has returned. */
#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include <errno.h>
#include <rcl/error_handling.h>
#include <rcl/rcl.h>
#include <rcl/wait.h>
#include <rmw/serialized_message.h>
#include <time.h>
#include <unistd.h>

#include "chunk_core.h"

typedef struct {
  PyObject_HEAD
  Core core;
  int inited;
  /* progress */
  pthread_mutex_t pub_lock;
  rcl_publisher_t *pub;
  volatile int progress_enabled;
  int64_t last_published;
  int has_published;
  int64_t publish_errors;
  /* take thread */
  pthread_t th;
  volatile int running;
  int thread_started;
  volatile int take_status;
  volatile int64_t taken;
  rcl_context_t *ctx;
  int nsubs;
  rcl_subscription_t *subs[CC_MAX_TOPICS];
  int sub_topic[CC_MAX_TOPICS];
  int pass_gap_us;
} NativeCore;

typedef struct {
  PyObject_HEAD
  NativeCore *owner;
  int topic;
} Sink;

static PyObject *NativeError;

/* publish progress t (a rosgraph_msgs/Clock, little-endian CDR); never backwards */
static void publish_progress(NativeCore *self, int64_t t) {
  if (!self->progress_enabled || !self->pub || t < 0) return;
  pthread_mutex_lock(&self->pub_lock);
  if (!self->has_published || t > self->last_published) {
    uint8_t b[12] = {0, 1, 0, 0};
    uint32_t sec = (uint32_t)(t / 1000000000LL), ns = (uint32_t)(t % 1000000000LL);
    for (int i = 0; i < 4; i++) {
      b[4 + i] = sec >> (8 * i);
      b[8 + i] = ns >> (8 * i);
    }
    rcl_serialized_message_t m = rmw_get_zero_initialized_serialized_message();
    m.buffer = b;
    m.buffer_length = m.buffer_capacity = sizeof b;
    m.allocator = rcl_get_default_allocator();
    if (rcl_publish_serialized_message(self->pub, &m, NULL) == RCL_RET_OK) {
      self->last_published = t;
      self->has_published = 1;
    } else {
      self->publish_errors++;
      rcl_reset_error();
    }
  }
  pthread_mutex_unlock(&self->pub_lock);
}

/* one message: 0, 1 with *progress, -1 out of memory */
static int write_one(NativeCore *self, int topic, const uint8_t *d, size_t n, int64_t *progress) {
  pthread_mutex_lock(&self->core.lock);
  int r = cc_write_locked(&self->core, topic, d, n, progress);
  if (r < 0) self->core.stopped = 1;
  pthread_mutex_unlock(&self->core.lock);
  return r;
}

/* ---- the take thread ---------------------------------------------------------------- */
static void *take_loop(void *arg) {
  NativeCore *self = arg;
  rcl_allocator_t alloc = rcl_get_default_allocator();
  rcl_wait_set_t ws = rcl_get_zero_initialized_wait_set();
  if (rcl_wait_set_init(&ws, self->nsubs, 0, 0, 0, 0, 0, self->ctx, alloc) != RCL_RET_OK) {
    rcl_reset_error();
    self->take_status = -1;
    return NULL;
  }
  rcl_serialized_message_t msg = rmw_get_zero_initialized_serialized_message();
  if (rmw_serialized_message_init(&msg, 32768, &alloc) != RMW_RET_OK) {
    self->take_status = -2;
    if (rcl_wait_set_fini(&ws) != RCL_RET_OK) rcl_reset_error();
    return NULL;
  }
  while (self->running) {
    if (rcl_wait_set_clear(&ws) != RCL_RET_OK) rcl_reset_error();
    for (int i = 0; i < self->nsubs; i++)
      if (rcl_wait_set_add_subscription(&ws, self->subs[i], NULL) != RCL_RET_OK) rcl_reset_error();
    rcl_ret_t r = rcl_wait(&ws, RCL_MS_TO_NS(50));
    if (r == RCL_RET_TIMEOUT) continue;
    if (r != RCL_RET_OK) {
      rcl_reset_error();
      self->take_status = -3;
      break;
    }
    for (int any = 1; any && self->running;) {
      any = 0;
      for (int i = 0; i < self->nsubs; i++) {
        rcl_ret_t t = rcl_take_serialized_message(self->subs[i], &msg, NULL, NULL);
        if (t == RCL_RET_SUBSCRIPTION_TAKE_FAILED) continue;
        if (t != RCL_RET_OK) {
          rcl_reset_error();
          continue;
        }
        any = 1;
        self->taken++;
        int64_t progress;
        int w = write_one(self, self->sub_topic[i], msg.buffer, msg.buffer_length, &progress);
        if (w == 1) publish_progress(self, progress);
        if (w < 0) {
          self->take_status = -4; /* out of memory: the core is stopped; end the loop */
          self->running = 0;
        }
      }
    }
    /* passes at least pass_gap_us apart: one wake-up per batch, as the batch executor */
    if (self->pass_gap_us > 0 && self->running) usleep(self->pass_gap_us);
  }
  if (rcutils_uint8_array_fini(&msg) != RCUTILS_RET_OK) rcutils_reset_error();
  if (rcl_wait_set_fini(&ws) != RCL_RET_OK) rcl_reset_error();
  return NULL;
}

static void stop_thread(NativeCore *self) {
  if (self->thread_started) {
    self->running = 0;
    Py_BEGIN_ALLOW_THREADS
    pthread_join(self->th, NULL);
    Py_END_ALLOW_THREADS
    self->thread_started = 0;
  }
}

/* ---- the type ------------------------------------------------------------------------- */
static int NativeCore_init(NativeCore *self, PyObject *args, PyObject *kw) {
  PyObject *topics;
  long long max_bytes, period;
  double max_age;
  static char *names[] = {"topics", "max_chunk_bytes", "max_chunk_age_s",
                          "progress_period_steps", NULL};
  if (self->inited) {
    PyErr_SetString(NativeError, "NativeCore is initialised already");
    return -1;
  }
  if (!PyArg_ParseTupleAndKeywords(args, kw, "OLdL", names, &topics, &max_bytes, &max_age,
                                   &period))
    return -1;
  if (max_bytes <= 0 || max_age <= 0 || period <= 0) {
    PyErr_SetString(PyExc_ValueError, "max_chunk_bytes, max_chunk_age_s and "
                                      "progress_period_steps must be positive");
    return -1;
  }
  if (cc_init(&self->core, max_bytes, max_age, period) || pthread_mutex_init(&self->pub_lock, NULL)) {
    PyErr_SetString(NativeError, "cannot initialise the native recorder's locks");
    return -1;
  }
  self->inited = 1;
  PyObject *seq = PySequence_Fast(topics, "topics must be a sequence of tuples");
  if (!seq) return -1;
  for (Py_ssize_t i = 0; i < PySequence_Fast_GET_SIZE(seq); i++) {
    int cid, stream, stamp, is_clock, is_stream, grid;
    long long period_ns;
    if (!PyArg_ParseTuple(PySequence_Fast_GET_ITEM(seq, i), "iiippiL;a topic is (channel_id, "
                          "stream, stamp, is_clock, is_stream, grid, period_ns)", &cid, &stream,
                          &stamp, &is_clock, &is_stream, &grid, &period_ns)) {
      Py_DECREF(seq);
      return -1;
    }
    if (cid < 0 || cid > 65535 || stamp < 0 || stamp > 2 || grid < 0 || grid > 2 ||
        cc_add_topic(&self->core, (uint16_t)cid, stream, stamp, is_clock, is_stream, grid,
                     period_ns) < 0) {
      PyErr_Format(PyExc_ValueError, "topic %zd: channel 0-65535, stream 0-%d, stamp 0-2, "
                   "grid 0-2, period > 0 on a period grid, at most %d topics", i,
                   CC_MAX_STREAMS - 1, CC_MAX_TOPICS);
      Py_DECREF(seq);
      return -1;
    }
  }
  Py_DECREF(seq);
  return 0;
}

static void NativeCore_dealloc(NativeCore *self) {
  if (self->inited) {
    stop_thread(self);
    cc_free(&self->core);
    pthread_mutex_destroy(&self->pub_lock);
  }
  Py_TYPE(self)->tp_free((PyObject *)self);
}

static int check_topic(NativeCore *self, long i) {
  if (!self->inited) {
    PyErr_SetString(NativeError, "NativeCore is not initialised");
    return -1;
  }
  if (i < 0 || i >= self->core.ntopics) {
    PyErr_Format(PyExc_IndexError, "topic %ld: there are %d topics", i, self->core.ntopics);
    return -1;
  }
  return 0;
}

static PyObject *write_buffer(NativeCore *self, int topic, PyObject *data, int publish) {
  Py_buffer view;
  if (PyObject_GetBuffer(data, &view, PyBUF_SIMPLE) < 0) return NULL;
  int64_t progress = 0;
  int r = write_one(self, topic, view.buf, (size_t)view.len, &progress);
  PyBuffer_Release(&view);
  if (r < 0) return PyErr_NoMemory();
  if (r == 1) {
    if (publish) {
      publish_progress(self, progress);
      Py_RETURN_NONE;
    }
    return PyLong_FromLongLong(progress);
  }
  Py_RETURN_NONE;
}

static PyObject *NativeCore_write(NativeCore *self, PyObject *const *args, Py_ssize_t n) {
  if (n != 2) {
    PyErr_SetString(PyExc_TypeError, "write(topic_index, data)");
    return NULL;
  }
  long i = PyLong_AsLong(args[0]);
  if (i == -1 && PyErr_Occurred()) return NULL;
  if (check_topic(self, i)) return NULL;
  return write_buffer(self, (int)i, args[1], 0);
}

static PyTypeObject SinkType;

static PyObject *NativeCore_sink(NativeCore *self, PyObject *arg) {
  long i = PyLong_AsLong(arg);
  if (i == -1 && PyErr_Occurred()) return NULL;
  if (check_topic(self, i)) return NULL;
  Sink *s = PyObject_New(Sink, &SinkType);
  if (!s) return NULL;
  Py_INCREF(self);
  s->owner = self;
  s->topic = (int)i;
  return (PyObject *)s;
}

static PyObject *NativeCore_set_publisher(NativeCore *self, PyObject *args) {
  unsigned long long addr;
  int enabled;
  if (!PyArg_ParseTuple(args, "Kp", &addr, &enabled)) return NULL;
  pthread_mutex_lock(&self->pub_lock);
  self->pub = (rcl_publisher_t *)(uintptr_t)addr;
  self->progress_enabled = enabled;
  pthread_mutex_unlock(&self->pub_lock);
  Py_RETURN_NONE;
}

static PyObject *NativeCore_enable_progress(NativeCore *self, PyObject *arg) {
  int on = PyObject_IsTrue(arg);
  if (on < 0) return NULL;
  self->progress_enabled = on;
  Py_RETURN_NONE;
}

static PyObject *NativeCore_publish(NativeCore *self, PyObject *arg) {
  long long t = PyLong_AsLongLong(arg);
  if (t == -1 && PyErr_Occurred()) return NULL;
  publish_progress(self, t);
  Py_RETURN_NONE;
}

static PyObject *NativeCore_start_take(NativeCore *self, PyObject *args) {
  PyObject *subs;
  unsigned long long ctx;
  int gap_us;
  if (!PyArg_ParseTuple(args, "OKi", &subs, &ctx, &gap_us)) return NULL;
  if (self->thread_started) {
    PyErr_SetString(NativeError, "the take thread is running already");
    return NULL;
  }
  PyObject *seq = PySequence_Fast(subs, "subscriptions must be a sequence");
  if (!seq) return NULL;
  Py_ssize_t n = PySequence_Fast_GET_SIZE(seq);
  if (n < 1 || n > CC_MAX_TOPICS) {
    Py_DECREF(seq);
    PyErr_Format(PyExc_ValueError, "1-%d subscriptions, not %zd", CC_MAX_TOPICS, n);
    return NULL;
  }
  for (Py_ssize_t k = 0; k < n; k++) {
    int topic;
    unsigned long long addr;
    if (!PyArg_ParseTuple(PySequence_Fast_GET_ITEM(seq, k), "iK", &topic, &addr) ||
        check_topic(self, topic)) {
      Py_DECREF(seq);
      return NULL;
    }
    self->sub_topic[k] = topic;
    self->subs[k] = (rcl_subscription_t *)(uintptr_t)addr;
  }
  Py_DECREF(seq);
  self->nsubs = (int)n;
  self->ctx = (rcl_context_t *)(uintptr_t)ctx;
  self->pass_gap_us = gap_us;
  self->running = 1;
  self->take_status = 0;
  if (pthread_create(&self->th, NULL, take_loop, self)) {
    self->running = 0;
    PyErr_SetString(NativeError, "cannot start the take thread");
    return NULL;
  }
  self->thread_started = 1;
  Py_RETURN_NONE;
}

static PyObject *NativeCore_stop_take(NativeCore *self, PyObject *unused) {
  stop_thread(self);
  return Py_BuildValue("iL", self->take_status, (long long)self->taken);
}

static PyObject *NativeCore_flush(NativeCore *self, PyObject *unused) {
  pthread_mutex_lock(&self->core.lock);
  int r = cc_flush_locked(&self->core);
  pthread_mutex_unlock(&self->core.lock);
  if (r < 0) return PyErr_NoMemory();
  return PyBool_FromLong(r);
}

static PyObject *NativeCore_maybe_flush(NativeCore *self, PyObject *unused) {
  pthread_mutex_lock(&self->core.lock);
  int r = self->core.stopped ? 0 : cc_maybe_flush_locked(&self->core);
  pthread_mutex_unlock(&self->core.lock);
  if (r < 0) return PyErr_NoMemory();
  return PyBool_FromLong(r);
}

static PyObject *closed_to_py(Closed *set) {
  PyObject *out = PyList_New(set->n);
  if (!out) return NULL;
  for (int i = 0; i < set->n; i++) {
    Stream *s = &set->chunks[i];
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

static PyObject *NativeCore_next_closed(NativeCore *self, PyObject *arg) {
  double timeout = PyFloat_AsDouble(arg);
  if (timeout == -1 && PyErr_Occurred()) return NULL;
  if (!(timeout >= 0)) timeout = 0;
  Closed *set = NULL;
  int done = 0;
  Py_BEGIN_ALLOW_THREADS
  struct timespec until;
  clock_gettime(CLOCK_REALTIME, &until);
  long long ns = until.tv_nsec + (long long)(timeout * 1e9);
  until.tv_sec += ns / 1000000000LL;
  until.tv_nsec = ns % 1000000000LL;
  pthread_mutex_lock(&self->core.lock);
  while (!self->core.head && !self->core.queue_closed) {
    if (pthread_cond_timedwait(&self->core.closed_cv, &self->core.lock, &until) == ETIMEDOUT)
      break;
  }
  set = self->core.head;
  if (set) {
    self->core.head = set->next;
    if (!self->core.head) self->core.tail = NULL;
  } else {
    done = self->core.queue_closed;
  }
  pthread_mutex_unlock(&self->core.lock);
  Py_END_ALLOW_THREADS
  if (!set) {
    if (done) return PyList_New(0);
    Py_RETURN_NONE;
  }
  PyObject *out = closed_to_py(set);
  cc_closed_free(set);
  return out;
}

static PyObject *NativeCore_close_queue(NativeCore *self, PyObject *unused) {
  pthread_mutex_lock(&self->core.lock);
  self->core.queue_closed = 1;
  pthread_cond_broadcast(&self->core.closed_cv);
  pthread_mutex_unlock(&self->core.lock);
  Py_RETURN_NONE;
}

static PyObject *NativeCore_stop(NativeCore *self, PyObject *unused) {
  pthread_mutex_lock(&self->core.lock);
  self->core.stopped = 1;
  pthread_mutex_unlock(&self->core.lock);
  Py_RETURN_NONE;
}

static PyObject *opt(int has, int64_t v) {
  if (!has) Py_RETURN_NONE;
  return PyLong_FromLongLong(v);
}

static PyObject *NativeCore_stats(NativeCore *self, PyObject *unused) {
  Core *c = &self->core;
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
        "first_ns", opt(t->has_first, t->first), "last_ns", opt(t->has_first, t->last),
        "gap_count", (long long)g->count, "gap_first_ns", opt(g->has_last, g->first),
        "gap_last_ns", opt(g->has_last, g->last), "missing", (long long)g->missing,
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
                       "last_clock_ns", opt(snap_head.has_last_clock, snap_head.last_clock),
                       "last_log_ns", (long long)snap_head.last_log,
                       "progress_ns", opt(snap_head.has_progress, snap_head.progress_ns),
                       "consumed_ns", opt(has_consumed, consumed),
                       "closed_sets", (long long)snap_head.closed_sets,
                       "stopped", snap_head.stopped, "take_status", self->take_status,
                       "taken", (long long)self->taken,
                       "publish_errors", (long long)self->publish_errors);
}

static PyObject *NativeCore_consumed(NativeCore *self, PyObject *unused) {
  int64_t t = 0;
  pthread_mutex_lock(&self->core.lock);
  int has = cc_consumed_locked(&self->core, &t);
  pthread_mutex_unlock(&self->core.lock);
  return opt(has, t);
}

/* RecorderCore.flush_progress */
static PyObject *NativeCore_flush_progress(NativeCore *self, PyObject *unused) {
  int64_t t = 0;
  Core *c = &self->core;
  pthread_mutex_lock(&c->lock);
  int has = cc_consumed_locked(c, &t);
  if (has && c->has_progress && t <= c->progress_ns) has = 0;
  if (has) {
    c->progress_ns = t;
    c->has_progress = 1;
  }
  pthread_mutex_unlock(&c->lock);
  return opt(has, t);
}

static PyObject *NativeCore_last_log(NativeCore *self, PyObject *unused) {
  pthread_mutex_lock(&self->core.lock);
  long long t = self->core.last_log;
  pthread_mutex_unlock(&self->core.lock);
  return PyLong_FromLongLong(t);
}

static PyObject *NativeCore_set_progress(NativeCore *self, PyObject *arg) {
  long long t = PyLong_AsLongLong(arg);
  if (t == -1 && PyErr_Occurred()) return NULL;
  pthread_mutex_lock(&self->core.lock);
  self->core.progress_ns = t;
  self->core.has_progress = 1;
  pthread_mutex_unlock(&self->core.lock);
  Py_RETURN_NONE;
}

static PyMethodDef NativeCore_methods[] = {
    {"write", (PyCFunction)(void (*)(void))NativeCore_write, METH_FASTCALL,
     "write(topic_index, data) -> progress [ns] to publish now, or None"},
    {"sink", (PyCFunction)NativeCore_sink, METH_O,
     "sink(topic_index) -> callable(data): write, and publish progress in C"},
    {"set_publisher", (PyCFunction)NativeCore_set_publisher, METH_VARARGS,
     "set_publisher(rcl_publisher_t address, enabled)"},
    {"enable_progress", (PyCFunction)NativeCore_enable_progress, METH_O,
     "enable_progress(bool): whether progress is published"},
    {"publish", (PyCFunction)NativeCore_publish, METH_O, "publish(t_ns): progress now"},
    {"start_take", (PyCFunction)NativeCore_start_take, METH_VARARGS,
     "start_take([(topic_index, rcl_subscription_t address)], rcl_context_t address, gap_us)"},
    {"stop_take", (PyCFunction)NativeCore_stop_take, METH_NOARGS,
     "stop_take() -> (status, taken): end the take thread (0: no error)"},
    {"flush", (PyCFunction)NativeCore_flush, METH_NOARGS, "close every open chunk now"},
    {"maybe_flush", (PyCFunction)NativeCore_maybe_flush, METH_NOARGS,
     "close the open chunks if the oldest message is max_chunk_age_s old"},
    {"next_closed", (PyCFunction)NativeCore_next_closed, METH_O,
     "next_closed(timeout_s) -> [(start, end, size, data, [(channel, count, index record)])], "
     "None on timeout, [] once close_queue() was called and the queue is empty"},
    {"close_queue", (PyCFunction)NativeCore_close_queue, METH_NOARGS,
     "no more chunks will be closed"},
    {"stop", (PyCFunction)NativeCore_stop, METH_NOARGS, "ignore every later message"},
    {"stats", (PyCFunction)NativeCore_stats, METH_NOARGS, "counts, stamps and gaps"},
    {"consumed", (PyCFunction)NativeCore_consumed, METH_NOARGS, "RecorderCore.consumed_ns"},
    {"flush_progress", (PyCFunction)NativeCore_flush_progress, METH_NOARGS,
     "RecorderCore.flush_progress"},
    {"last_log", (PyCFunction)NativeCore_last_log, METH_NOARGS,
     "log time [ns] of the message recorded last"},
    {"set_progress", (PyCFunction)NativeCore_set_progress, METH_O, "progress_ns = t_ns"},
    {NULL, NULL, 0, NULL}};

static PyTypeObject NativeCoreType = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "ssm_recorder._native.NativeCore",
    .tp_basicsize = sizeof(NativeCore),
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "The recorder's hot path (see the module source for the methods).",
    .tp_new = PyType_GenericNew,
    .tp_init = (initproc)NativeCore_init,
    .tp_dealloc = (destructor)NativeCore_dealloc,
    .tp_methods = NativeCore_methods,
};

static PyObject *Sink_call(Sink *self, PyObject *args, PyObject *kw) {
  if (kw || PyTuple_GET_SIZE(args) != 1) {
    PyErr_SetString(PyExc_TypeError, "sink(data)");
    return NULL;
  }
  return write_buffer(self->owner, self->topic, PyTuple_GET_ITEM(args, 0), 1);
}

static void Sink_dealloc(Sink *self) {
  Py_XDECREF(self->owner);
  PyObject_Free(self);
}

static PyTypeObject SinkType = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "ssm_recorder._native.Sink",
    .tp_basicsize = sizeof(Sink),
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "sink(data): record one serialized message of a topic, publish progress",
    .tp_call = (ternaryfunc)Sink_call,
    .tp_dealloc = (destructor)Sink_dealloc,
};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_native",
                                    "The recorder's hot path in C (native_recorder.c).", -1,
                                    NULL};

PyMODINIT_FUNC PyInit__native(void) {
  if (PyType_Ready(&NativeCoreType) < 0 || PyType_Ready(&SinkType) < 0) return NULL;
  PyObject *m = PyModule_Create(&module);
  if (!m) return NULL;
  NativeError = PyErr_NewException("ssm_recorder._native.NativeError", PyExc_RuntimeError, NULL);
  Py_INCREF(&NativeCoreType);
  PyModule_AddObject(m, "NativeCore", (PyObject *)&NativeCoreType);
  PyModule_AddObject(m, "NativeError", NativeError);
  return m;
}
