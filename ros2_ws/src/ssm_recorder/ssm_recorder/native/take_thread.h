/* The native recorder's rcl side (take_thread.c): progress publishing and the take thread.
 *
 * ``Taker`` holds the rcl entities (their addresses come from rclpy's handles; the Python
 * side keeps those objects alive until the thread is joined) and the thread's state. It
 * needs no Python: the thread runs without the GIL. */
#ifndef SSM_TAKE_THREAD_H
#define SSM_TAKE_THREAD_H

#include <rcl/rcl.h>

#include "chunk_core.h"

typedef struct {
  Core *core;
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
  volatile int take_status; /* 0, or <0: -1 wait set, -2 buffer, -3 rcl_wait, -4 memory */
  volatile int64_t taken;
  rcl_context_t *ctx;
  int nsubs;
  rcl_subscription_t *subs[CC_MAX_TOPICS];
  int sub_topic[CC_MAX_TOPICS];
  int pass_gap_us;
} Taker;

/* publish progress t (a rosgraph_msgs/Clock, little-endian CDR) when enabled; never backwards */
void tk_publish_progress(Taker *tk, int64_t t);
/* one message into the core: 0, 1 with *progress, -1 out of memory (the core stops) */
int tk_write_one(Taker *tk, int topic, const uint8_t *d, size_t n, int64_t *progress);
/* the thread's body (pthread_create(&tk->th, NULL, tk_loop, tk)); ends when running is 0 */
void *tk_loop(void *arg);

#endif
