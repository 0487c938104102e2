/* The recorder's hot path in C (see chunk_core.h). Each function names the Python it
 * mirrors; the bytes of the chunks and every count are the same as theirs (a test feeds
 * both the same messages and compares the files). */
#include "chunk_core.h"

#include <stdlib.h>
#include <string.h>
#include <time.h>

#define NS_PER_S 1000000000LL
#define NS_PER_MS 1000000LL
#define MOCAP_RATE_HZ 240LL
#define MESSAGE_HEAD 31 /* opcode, length, channel, sequence, log time, publish time */
#define INDEX_HEAD 15   /* opcode, length, channel, byte length of the entries */

/* Python's // and % for a positive divisor */
static int64_t floordiv(int64_t a, int64_t b) {
  int64_t q = a / b;
  return (a % b != 0 && a < 0) ? q - 1 : q;
}
static int64_t floormod(int64_t a, int64_t b) {
  int64_t r = a % b;
  return r < 0 ? r + b : r;
}

static int buf_reserve(Buf *b, size_t extra) {
  if (b->len + extra <= b->cap) return 0;
  size_t cap = b->cap ? b->cap : 4096;
  while (cap < b->len + extra) cap *= 2;
  uint8_t *p = realloc(b->p, cap);
  if (!p) return -1;
  b->p = p;
  b->cap = cap;
  return 0;
}

static void put_u16(uint8_t *p, uint16_t v) { p[0] = v; p[1] = v >> 8; }
static void put_u32(uint8_t *p, uint32_t v) { for (int i = 0; i < 4; i++) p[i] = v >> (8 * i); }
static void put_u64(uint8_t *p, uint64_t v) { for (int i = 0; i < 8; i++) p[i] = v >> (8 * i); }

double cc_now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts); /* time.monotonic's clock */
  return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

int cc_init(Core *c, int64_t max_bytes, double max_age_s, int64_t progress_period) {
  memset(c, 0, sizeof *c);
  c->max_bytes = max_bytes;
  c->max_age_s = max_age_s;
  c->progress_period = progress_period;
  c->clock_topic = -1;
  if (pthread_mutex_init(&c->lock, NULL)) return -1;
  if (pthread_cond_init(&c->closed_cv, NULL)) return -1;
  return 0;
}

static void stream_free(Stream *s) {
  free(s->data.p);
  for (int i = 0; i < CC_MAX_TOPICS; i++) free(s->idx[i].p);
  memset(s, 0, sizeof *s);
}

void cc_closed_free(Closed *s) {
  if (!s) return;
  for (int i = 0; i < s->n; i++) stream_free(&s->chunks[i]);
  free(s);
}

void cc_free(Core *c) {
  for (int i = 0; i < CC_MAX_STREAMS; i++) stream_free(&c->streams[i]);
  while (c->head) {
    Closed *n = c->head->next;
    cc_closed_free(c->head);
    c->head = n;
  }
  pthread_mutex_destroy(&c->lock);
  pthread_cond_destroy(&c->closed_cv);
}

int cc_add_topic(Core *c, uint16_t channel_id, int stream, int stamp, int is_clock,
                 int is_stream, int grid, int64_t period_ns) {
  if (c->ntopics >= CC_MAX_TOPICS || stream < 0 || stream >= CC_MAX_STREAMS) return -1;
  if (grid == GRID_PERIOD && period_ns <= 0) return -1;
  Topic *t = &c->topics[c->ntopics];
  memset(t, 0, sizeof *t);
  t->channel_id = channel_id;
  t->stream = stream;
  t->stamp = stamp;
  t->is_clock = is_clock;
  t->is_stream = is_stream;
  t->grid = grid;
  t->period_ns = period_ns;
  if (is_clock && is_stream) c->clock_is_stream = 1;
  if (is_clock) c->clock_topic = c->ntopics;
  if (stream + 1 > c->nstreams) c->nstreams = stream + 1;
  return c->ntopics++;
}

/* ssm_common.raw_cdr.clock_ns: 0, or -1 when the bytes hold no stamp (or a negative one) */
static int stamp_of(const uint8_t *d, size_t n, int64_t *t) {
  if (n < 12 || d[0] != 0 || (d[1] != 0 && d[1] != 1)) return -1;
  uint32_t s, ns;
  if (d[1] == 1) {
    s = d[4] | d[5] << 8 | d[6] << 16 | (uint32_t)d[7] << 24;
    ns = d[8] | d[9] << 8 | d[10] << 16 | (uint32_t)d[11] << 24;
  } else {
    s = (uint32_t)d[4] << 24 | d[5] << 16 | d[6] << 8 | d[7];
    ns = (uint32_t)d[8] << 24 | d[9] << 16 | d[10] << 8 | d[11];
  }
  *t = (int64_t)(int32_t)s * NS_PER_S + (int64_t)ns;
  return *t < 0 ? -1 : 0; /* a negative stamp cannot be an MCAP log time */
}

/* GapCounter._index: 1 and *i when on the grid */
static int grid_index(const Topic *t, int64_t ts, int64_t *i) {
  if (t->grid == GRID_MOCAP) { /* 128-bit products: a wall-clock stamp * 240 overflows 64 */
    __int128 n = ((__int128)ts * MOCAP_RATE_HZ + NS_PER_S / 2) / NS_PER_S;
    if ((__int128)ts * MOCAP_RATE_HZ + NS_PER_S / 2 < 0 &&
        ((__int128)ts * MOCAP_RATE_HZ + NS_PER_S / 2) % NS_PER_S != 0)
      n -= 1; /* floor, as Python's // */
    *i = (int64_t)n;
    __int128 back = n * NS_PER_S + MOCAP_RATE_HZ / 2;
    __int128 q = back / MOCAP_RATE_HZ;
    if (back < 0 && back % MOCAP_RATE_HZ != 0) q -= 1;
    return q == ts;
  }
  *i = floordiv(ts, t->period_ns);
  return floormod(ts, t->period_ns) == 0;
}

static void gaps_follow(const Topic *t, Gaps *g, int64_t ts, int on_grid) {
  g->has_next = on_grid && t->grid == GRID_PERIOD;
  if (g->has_next) g->next = ts + t->period_ns;
}

/* GapCounter.feed */
static void gaps_feed(const Topic *t, Gaps *g, int64_t ts) {
  g->count++;
  if (g->has_next && ts == g->next) {
    g->last = ts;
    g->next = ts + t->period_ns;
    return;
  }
  if (!g->has_last) {
    g->first = g->last = ts;
    g->has_last = 1;
    int64_t i;
    int on_grid = t->grid == GRID_NONE || grid_index(t, ts, &i);
    if (!on_grid) g->off_grid++;
    gaps_follow(t, g, ts, on_grid);
    return;
  }
  int64_t prev = g->last;
  if (ts < prev || (ts == prev && t->grid != GRID_NONE)) {
    g->out_of_order++;
    return;
  }
  g->last = ts;
  if (t->grid == GRID_NONE) return;
  int64_t i, j;
  int i_on = grid_index(t, prev, &i), j_on = grid_index(t, ts, &j);
  gaps_follow(t, g, ts, j_on);
  if (!j_on) {
    g->off_grid++;
    return;
  }
  if (!i_on || j - i <= 1) return;
  g->missing += j - i - 1;
  g->gaps++;
  if (g->nholes < CC_MAX_HOLES) {
    g->holes[g->nholes][0] = prev;
    g->holes[g->nholes][1] = ts;
    g->nholes++;
  }
}

int cc_consumed_locked(const Core *c, int64_t *out) {
  int seen = 0;
  int64_t m = 0;
  for (int i = 0; i < c->ntopics; i++) {
    const Topic *t = &c->topics[i];
    if (!t->is_stream) continue;
    if (t->is_clock && !t->has_newest) return 0;
    if (t->has_newest && (!seen || t->newest < m)) {
      m = t->newest;
      seen = 1;
    }
  }
  if (seen) *out = m;
  return seen;
}

/* StreamChunkWriter.add_message: returns the size of the stream's chunk, or -1 */
static int64_t add_message(Core *c, Topic *t, int64_t log_time, const uint8_t *data, size_t n) {
  Stream *s = &c->streams[t->stream];
  if (!s->open) {
    /* room for a chunk like the last one, so it rarely grows (and copies) on the way; the
     * memory first, so that a failed allocation leaves no half-open chunk */
    s->data.len = 0;
    if (buf_reserve(&s->data, c->size_hint[t->stream] + 65536)) return -1;
    s->open = 1;
    s->start = s->end = log_time;
    s->nidx = 0;
    c->order[c->norder++] = t->stream;
  }
  uint64_t offset = s->data.len;
  if (buf_reserve(&s->data, MESSAGE_HEAD + n)) return -1;
  uint8_t *h = s->data.p + s->data.len;
  h[0] = 0x05;
  put_u64(h + 1, 2 + 4 + 8 + 8 + (uint64_t)n);
  put_u16(h + 9, t->channel_id);
  put_u32(h + 11, (uint32_t)(t->count & 0xFFFFFFFF));
  put_u64(h + 15, (uint64_t)log_time);
  put_u64(h + 23, (uint64_t)log_time);
  memcpy(h + MESSAGE_HEAD, data, n);
  s->data.len += MESSAGE_HEAD + n;
  int k = 0;
  while (k < s->nidx && s->idx_cid[k] != t->channel_id) k++;
  if (k == s->nidx) {
    s->idx[k].len = 0;
    if (buf_reserve(&s->idx[k], INDEX_HEAD + 16)) return -1;
    s->idx_cid[k] = t->channel_id;
    s->idx[k].len = INDEX_HEAD;
    s->idx_count[k] = 0;
    s->nidx++;
  }
  Buf *ix = &s->idx[k];
  if (buf_reserve(ix, 16)) return -1;
  put_u64(ix->p + ix->len, (uint64_t)log_time);
  put_u64(ix->p + ix->len + 8, offset);
  ix->len += 16;
  s->idx_count[k]++;
  if (log_time > s->end) s->end = log_time;
  else if (log_time < s->start) s->start = log_time;
  return (int64_t)s->data.len;
}

/* StreamChunkWriter.detach + BagWriter.flush: the open chunks go to the queue */
int cc_flush_locked(Core *c) {
  c->has_pending = 0;
  if (!c->norder) return 0;
  Closed *set = calloc(1, sizeof *set);
  if (!set) return -1;
  for (int i = 0; i < c->norder; i++) {
    Stream *s = &c->streams[c->order[i]];
    Stream *d = &set->chunks[set->n++];
    *d = *s; /* the buffers move to the queue; the stream starts empty */
    c->size_hint[c->order[i]] = s->data.len;
    for (int k = 0; k < d->nidx; k++) {
      uint8_t *h = d->idx[k].p;
      uint32_t bytes = (uint32_t)(d->idx[k].len - INDEX_HEAD);
      h[0] = 0x07;
      put_u64(h + 1, 2 + 4 + (uint64_t)bytes);
      put_u16(h + 9, d->idx_cid[k]);
      put_u32(h + 11, bytes);
    }
    memset(s, 0, sizeof *s);
  }
  c->norder = 0;
  if (c->tail) c->tail->next = set;
  else c->head = set;
  c->tail = set;
  c->closed_sets++;
  pthread_cond_signal(&c->closed_cv);
  return 1;
}

/* BagWriter.maybe_flush */
int cc_maybe_flush_locked(Core *c) {
  if (c->has_pending && cc_now() - c->pending_since >= c->max_age_s) {
    return cc_flush_locked(c) < 0 ? -1 : 1;
  }
  return 0;
}

/* RecorderCore.on_message with BagWriter.write inlined */
int cc_write_locked(Core *c, int topic, const uint8_t *data, size_t n, int64_t *progress) {
  if (c->stopped) return 0;
  Topic *tp = &c->topics[topic];
  int64_t t;
  if (tp->stamp == STAMP_LAST_CLOCK) {
    t = c->has_last_clock ? c->last_clock : 0;
  } else if (stamp_of(data, n, &t)) {
    tp->stamp_errors++;
    t = c->has_last_clock ? c->last_clock : 0;
  }
  if (tp->is_clock && (!c->has_last_clock || t > c->last_clock)) {
    c->last_clock = t;
    c->has_last_clock = 1;
  }
  c->last_log = t;
  /* BagWriter.write */
  int64_t size = add_message(c, tp, t, data, n);
  if (size < 0) return -1;
  tp->count++;
  if (!tp->has_first) {
    tp->first = tp->last = t;
    tp->has_first = 1;
  } else if (t > tp->last) {
    tp->last = t;
  }
  int had = c->has_pending;
  double pending = c->pending_since;
  if (!had) {
    c->pending_since = cc_now();
    c->has_pending = 1;
  }
  if (size >= c->max_bytes || (had && cc_now() - pending >= c->max_age_s)) {
    if (cc_flush_locked(c) < 0) return -1;
  }
  gaps_feed(tp, &tp->gaps, t);
  if (!tp->is_stream) return 0;
  if (tp->has_newest && t <= tp->newest) return 0;
  tp->newest = t;
  tp->has_newest = 1;
  int64_t consumed;
  if (floordiv(t, NS_PER_MS) < c->next_progress_k) return 0;
  if (!cc_consumed_locked(c, &consumed)) return 0;
  if (floordiv(consumed, NS_PER_MS) < c->next_progress_k) return 0;
  c->next_progress_k = (floordiv(floordiv(consumed, NS_PER_MS), c->progress_period) + 1) *
                       c->progress_period;
  c->progress_ns = consumed;
  c->has_progress = 1;
  *progress = consumed;
  return 1;
}
