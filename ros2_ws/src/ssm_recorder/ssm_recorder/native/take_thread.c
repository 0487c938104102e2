/* The native recorder's rcl side: a thread that takes serialized messages from rcl
 * subscriptions without the GIL and feeds them to the chunk core, and the progress
 * publisher both the thread and the plant's hand-over use (see take_thread.h). */
#include "take_thread.h"

#include <rcl/error_handling.h>
#include <rcl/wait.h>
#include <rmw/serialized_message.h>
#include <unistd.h>

/* publish progress t (a rosgraph_msgs/Clock, little-endian CDR); never backwards */
void tk_publish_progress(Taker *tk, int64_t t) {
  if (!tk->progress_enabled || !tk->pub || t < 0) return;
  pthread_mutex_lock(&tk->pub_lock);
  if (!tk->has_published || t > tk->last_published) {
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
    if (rcl_publish_serialized_message(tk->pub, &m, NULL) == RCL_RET_OK) {
      tk->last_published = t;
      tk->has_published = 1;
    } else {
      tk->publish_errors++;
      rcl_reset_error();
    }
  }
  pthread_mutex_unlock(&tk->pub_lock);
}

/* one message: 0, 1 with *progress, -1 out of memory */
int tk_write_one(Taker *tk, int topic, const uint8_t *d, size_t n, int64_t *progress) {
  pthread_mutex_lock(&tk->core->lock);
  int r = cc_write_locked(tk->core, topic, d, n, progress);
  if (r < 0) tk->core->stopped = 1;
  pthread_mutex_unlock(&tk->core->lock);
  return r;
}

void *tk_loop(void *arg) {
  Taker *tk = arg;
  rcl_allocator_t alloc = rcl_get_default_allocator();
  rcl_wait_set_t ws = rcl_get_zero_initialized_wait_set();
  if (rcl_wait_set_init(&ws, tk->nsubs, 0, 0, 0, 0, 0, tk->ctx, alloc) != RCL_RET_OK) {
    rcl_reset_error();
    tk->take_status = -1;
    return NULL;
  }
  rcl_serialized_message_t msg = rmw_get_zero_initialized_serialized_message();
  if (rmw_serialized_message_init(&msg, 32768, &alloc) != RMW_RET_OK) {
    tk->take_status = -2;
    if (rcl_wait_set_fini(&ws) != RCL_RET_OK) rcl_reset_error();
    return NULL;
  }
  while (tk->running) {
    if (rcl_wait_set_clear(&ws) != RCL_RET_OK) rcl_reset_error();
    for (int i = 0; i < tk->nsubs; i++)
      if (rcl_wait_set_add_subscription(&ws, tk->subs[i], NULL) != RCL_RET_OK) rcl_reset_error();
    rcl_ret_t r = rcl_wait(&ws, RCL_MS_TO_NS(50));
    if (r == RCL_RET_TIMEOUT) continue;
    if (r != RCL_RET_OK) {
      rcl_reset_error();
      tk->take_status = -3;
      break;
    }
    for (int any = 1; any && tk->running;) {
      any = 0;
      for (int i = 0; i < tk->nsubs; i++) {
        rcl_ret_t t = rcl_take_serialized_message(tk->subs[i], &msg, NULL, NULL);
        if (t == RCL_RET_SUBSCRIPTION_TAKE_FAILED) continue;
        if (t != RCL_RET_OK) {
          rcl_reset_error();
          continue;
        }
        any = 1;
        tk->taken++;
        int64_t progress;
        int w = tk_write_one(tk, tk->sub_topic[i], msg.buffer, msg.buffer_length, &progress);
        if (w == 1) tk_publish_progress(tk, progress);
        if (w < 0) {
          tk->take_status = -4; /* out of memory: the core is stopped; end the loop */
          tk->running = 0;
        }
      }
    }
    /* passes at least pass_gap_us apart: one wake-up per batch, as the batch executor */
    if (tk->pass_gap_us > 0 && tk->running) usleep(tk->pass_gap_us);
  }
  if (rcutils_uint8_array_fini(&msg) != RCUTILS_RET_OK) rcutils_reset_error();
  if (rcl_wait_set_fini(&ws) != RCL_RET_OK) rcl_reset_error();
  return NULL;
}
