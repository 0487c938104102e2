/* Experiment only: a native thread that takes serialized messages of rcl subscriptions and drops them. */
#include <rcl/rcl.h>
#include <rcl/wait.h>
#include <rmw/serialized_message.h>
#include <pthread.h>
#include <unistd.h>
#include <stdint.h>
static rcl_subscription_t *subs[16];
static int nsubs;
static rcl_context_t *ctx;
static volatile int running;
static pthread_t th;
static volatile long long taken_msgs, taken_bytes, passes;
static int batch_us = 5000;

static void *loop(void *arg) {
  (void)arg;
  rcl_allocator_t alloc = rcl_get_default_allocator();
  rcl_wait_set_t ws = rcl_get_zero_initialized_wait_set();
  if (rcl_wait_set_init(&ws, nsubs, 0, 0, 0, 0, 0, ctx, alloc) != RCL_RET_OK) { running = -1; return NULL; }
  rcl_serialized_message_t msg = rmw_get_zero_initialized_serialized_message();
  rmw_serialized_message_init(&msg, 32768, &alloc);
  while (running == 1) {
    rcl_wait_set_clear(&ws);
    for (int i = 0; i < nsubs; i++) rcl_wait_set_add_subscription(&ws, subs[i], NULL);
    rcl_ret_t r = rcl_wait(&ws, RCL_MS_TO_NS(100));
    if (r == RCL_RET_TIMEOUT) continue;
    if (r != RCL_RET_OK) { running = -2; break; }
    int any = 1;
    while (any) {
      any = 0;
      for (int i = 0; i < nsubs; i++) {
        if (rcl_take_serialized_message(subs[i], &msg, NULL, NULL) == RCL_RET_OK) {
          taken_msgs++; taken_bytes += (long long)msg.buffer_length; any = 1;
        }
      }
    }
    passes++;
    if (batch_us > 0) usleep(batch_us);
  }
  rmw_serialized_message_fini(&msg);
  rcl_wait_set_fini(&ws);
  return NULL;
}

int native_start(uintptr_t *sub_ptrs, int n, uintptr_t context, int batch) {
  if (n > 16) return -1;
  for (int i = 0; i < n; i++) subs[i] = (rcl_subscription_t *)sub_ptrs[i];
  nsubs = n; ctx = (rcl_context_t *)context; batch_us = batch; running = 1;
  return pthread_create(&th, NULL, loop, NULL);
}
int native_stop(void) { if (running == 1) running = 0; pthread_join(th, NULL); return running; }
long long native_taken(void) { return taken_msgs; }
long long native_bytes(void) { return taken_bytes; }
long long native_passes(void) { return passes; }
