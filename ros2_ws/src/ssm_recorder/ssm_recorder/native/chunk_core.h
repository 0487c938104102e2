/* The recorder's hot path in C: log times, open MCAP chunks, counts, gaps, progress.
 *
 * ROS-free (no rcl here; take_thread.c adds that). Everything is guarded by one mutex,
 * because messages come from two threads: the plant's (the hand-over, with the GIL) and the
 * take thread (no GIL). Closed chunks wait in a queue for the Python flush thread, which
 * compresses, frames and writes them (ssm_recorder.core.native). See native_recorder.c for
 * the Python type and the rules each function mirrors. */
#ifndef SSM_CHUNK_CORE_H
#define SSM_CHUNK_CORE_H

#include <pthread.h>
#include <stddef.h>
#include <stdint.h>

#define CC_MAX_TOPICS 64
#define CC_MAX_STREAMS 16
#define CC_MAX_HOLES 20

enum { STAMP_HEADER = 0, STAMP_CLOCK = 1, STAMP_LAST_CLOCK = 2 };
enum { GRID_NONE = 0, GRID_PERIOD = 1, GRID_MOCAP = 2 };

typedef struct {
  uint8_t *p;
  size_t len, cap;
} Buf;

typedef struct {
  /* ssm_bag.gaps.GapCounter, field for field */
  int64_t count, first, last, missing, gaps, out_of_order, off_grid, next;
  int has_last, has_next, nholes;
  int64_t holes[CC_MAX_HOLES][2];
} Gaps;

typedef struct {
  uint16_t channel_id;
  int stream, stamp, is_clock, is_stream, grid;
  int64_t period_ns;
  /* ssm_bag.writer.TopicRecord */
  int64_t count, first, last;
  int has_first;
  Gaps gaps;
  int64_t stamp_errors;
  int64_t newest; /* newest stamp of a 1 kHz stream */
  int has_newest;
} Topic;

typedef struct {
  int open;
  int64_t start, end;
  Buf data;
  int nidx;                       /* channels in this chunk, in order of their first message */
  uint16_t idx_cid[CC_MAX_TOPICS];
  Buf idx[CC_MAX_TOPICS];         /* a message index record each, its head filled at close */
  int64_t idx_count[CC_MAX_TOPICS];
} Stream;

typedef struct Closed {
  struct Closed *next;
  int n;
  Stream chunks[CC_MAX_STREAMS];  /* the detached open chunks, in the order they opened */
} Closed;

typedef struct {
  pthread_mutex_t lock;
  pthread_cond_t closed_cv;
  int ntopics, nstreams;
  Topic topics[CC_MAX_TOPICS];
  Stream streams[CC_MAX_STREAMS];
  size_t size_hint[CC_MAX_STREAMS]; /* bytes of each stream's last chunk */
  int order[CC_MAX_STREAMS], norder; /* streams in the order their open chunk was made */
  int64_t max_bytes;
  double max_age_s;
  double pending_since;
  int has_pending;
  int64_t last_clock, last_log;
  int has_last_clock;
  int clock_is_stream, clock_topic;
  int64_t progress_ns, next_progress_k, progress_period;
  int has_progress;
  int stopped;        /* after a write error: every message is ignored */
  Closed *head, *tail;
  int queue_closed;
  int64_t closed_sets;
} Core;

int cc_init(Core *c, int64_t max_bytes, double max_age_s, int64_t progress_period);
void cc_free(Core *c);
/* topic i: returns 0, or -1 when out of room */
int cc_add_topic(Core *c, uint16_t channel_id, int stream, int stamp, int is_clock,
                 int is_stream, int grid, int64_t period_ns);
double cc_now(void);
/* Record one message (lock held by the caller). Returns 1 and sets *progress when progress
 * is to be published now; -1 when out of memory. */
int cc_write_locked(Core *c, int topic, const uint8_t *data, size_t n, int64_t *progress);
/* consumed time, like RecorderCore.consumed_ns; returns 0 when None */
int cc_consumed_locked(const Core *c, int64_t *out);
/* close every open chunk into the queue (lock held) */
int cc_flush_locked(Core *c);
int cc_maybe_flush_locked(Core *c);
void cc_closed_free(Closed *s);

#endif
