/* ssm_recorder._native: the recorder's hot path as a CPython type. The chunks, counts, gaps
 * and progress are chunk_core.c's; the thread that takes serialized messages from rcl
 * subscriptions without the GIL, and the progress publisher, are take_thread.c's.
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
#include <time.h>

#include "chunk_core.h"
#include "take_thread.h"
#include "py_results.h"

typedef struct {
  PyObject_HEAD
  Core core;
  Taker tk; /* tk.core == &core */
  int inited;
} NativeCore;

typedef struct {
  PyObject_HEAD
  NativeCore *owner;
  int topic;
} Sink;

static PyObject *NativeError;

static void stop_thread(NativeCore *self) {
  if (self->tk.thread_started) {
    self->tk.running = 0;
    Py_BEGIN_ALLOW_THREADS
    pthread_join(self->tk.th, NULL);
    Py_END_ALLOW_THREADS
    self->tk.thread_started = 0;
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
  if (cc_init(&self->core, max_bytes, max_age, period) || pthread_mutex_init(&self->tk.pub_lock, NULL)) {
    PyErr_SetString(NativeError, "cannot initialise the native recorder's locks");
    return -1;
  }
  self->inited = 1;
  self->tk.core = &self->core;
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
    pthread_mutex_destroy(&self->tk.pub_lock);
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
  int r = tk_write_one(&self->tk, topic, view.buf, (size_t)view.len, &progress);
  PyBuffer_Release(&view);
  if (r < 0) return PyErr_NoMemory();
  if (r == 1) {
    if (publish) {
      tk_publish_progress(&self->tk, progress);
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
  pthread_mutex_lock(&self->tk.pub_lock);
  self->tk.pub = (rcl_publisher_t *)(uintptr_t)addr;
  self->tk.progress_enabled = enabled;
  pthread_mutex_unlock(&self->tk.pub_lock);
  Py_RETURN_NONE;
}

static PyObject *NativeCore_enable_progress(NativeCore *self, PyObject *arg) {
  int on = PyObject_IsTrue(arg);
  if (on < 0) return NULL;
  self->tk.progress_enabled = on;
  Py_RETURN_NONE;
}

static PyObject *NativeCore_publish(NativeCore *self, PyObject *arg) {
  long long t = PyLong_AsLongLong(arg);
  if (t == -1 && PyErr_Occurred()) return NULL;
  tk_publish_progress(&self->tk, t);
  Py_RETURN_NONE;
}

static PyObject *NativeCore_start_take(NativeCore *self, PyObject *args) {
  PyObject *subs;
  unsigned long long ctx;
  int gap_us;
  if (!PyArg_ParseTuple(args, "OKi", &subs, &ctx, &gap_us)) return NULL;
  if (self->tk.thread_started) {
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
    self->tk.sub_topic[k] = topic;
    self->tk.subs[k] = (rcl_subscription_t *)(uintptr_t)addr;
  }
  Py_DECREF(seq);
  self->tk.nsubs = (int)n;
  self->tk.ctx = (rcl_context_t *)(uintptr_t)ctx;
  self->tk.pass_gap_us = gap_us;
  self->tk.running = 1;
  self->tk.take_status = 0;
  if (pthread_create(&self->tk.th, NULL, tk_loop, &self->tk)) {
    self->tk.running = 0;
    PyErr_SetString(NativeError, "cannot start the take thread");
    return NULL;
  }
  self->tk.thread_started = 1;
  Py_RETURN_NONE;
}

static PyObject *NativeCore_stop_take(NativeCore *self, PyObject *unused) {
  stop_thread(self);
  return Py_BuildValue("iL", self->tk.take_status, (long long)self->tk.taken);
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
  PyObject *out = nr_closed_to_py(set);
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

static PyObject *NativeCore_stats(NativeCore *self, PyObject *unused) {
  return nr_stats(&self->core, &self->tk);
}
static PyObject *NativeCore_consumed(NativeCore *self, PyObject *unused) {
  int64_t t = 0;
  pthread_mutex_lock(&self->core.lock);
  int has = cc_consumed_locked(&self->core, &t);
  pthread_mutex_unlock(&self->core.lock);
  return nr_opt(has, t);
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
  return nr_opt(has, t);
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
