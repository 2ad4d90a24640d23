/* SPDX-License-Identifier: GPL-3.0-or-later */
#include "module.h"

#include <math.h>
#include <string.h>

#define TAG_SUBTREE 0x5375627472656531ULL
#define TAG_ROOT 0x526f6f7454726565ULL
#define TAG_CENTRE 0x43656e7472653031ULL
#define TAG_BICENTRE 0x4269636e74726532ULL
#define TAG_KEY 0x4b65795472656533ULL
#define FREE_SLOT 0x46726565536c6f74ULL

#define TURN 6.28318530717958647692f
#define BLEND 0.3f
#define BLEND_WINDOW_RAD (12.0f * TURN / 360.0f)

/* ---- hashing: splitmix64's finaliser, as tree_program.cpp ---- */

static uint64_t mix(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

static uint64_t combine(uint64_t h, uint64_t v) {
  return mix(h ^ mix(v));
}

uint64_t hm_root_key(void) {
  return mix(TAG_KEY) >> 16;
}

uint64_t hm_child_key(uint64_t parent, uint8_t parent_connector, uint8_t own_connector, uint8_t rotation) {
  uint64_t h = combine(TAG_KEY, parent);
  h = combine(h, parent_connector);
  h = combine(h, own_connector);
  h = combine(h, rotation);
  return h >> 16;
}

/* ---- orientation by quarter turns ---- */

typedef struct {
  int8_t m[3][3];
} rotation;

static const int8_t kCos[4] = {1, 0, -1, 0};
static const int8_t kSin[4] = {0, 1, 0, -1};

static rotation about(uint8_t axis, uint8_t q) {
  const int8_t c = kCos[q & 3], s = kSin[q & 3];
  rotation r;
  memset(&r, 0, sizeof r);
  if (axis == 0) { /* x */
    r.m[0][0] = 1;
    r.m[1][1] = c, r.m[1][2] = (int8_t)-s;
    r.m[2][1] = s, r.m[2][2] = c;
  } else if (axis == 1) { /* y */
    r.m[0][0] = c, r.m[0][2] = s;
    r.m[1][1] = 1;
    r.m[2][0] = (int8_t)-s, r.m[2][2] = c;
  } else { /* z */
    r.m[0][0] = c, r.m[0][1] = (int8_t)-s;
    r.m[1][0] = s, r.m[1][1] = c;
    r.m[2][2] = 1;
  }
  return r;
}

static rotation multiply(const rotation* a, const rotation* b) {
  rotation r;
  for (uint8_t i = 0; i < 3; ++i)
    for (uint8_t j = 0; j < 3; ++j) {
      int8_t sum = 0;
      for (uint8_t k = 0; k < 3; ++k) sum = (int8_t)(sum + a->m[i][k] * b->m[k][j]);
      r.m[i][j] = sum;
    }
  return r;
}

static rotation rotation_of(hm_orientation o) {
  const rotation x = about(0, o.yaw), y = about(1, o.pitch), z = about(2, o.roll);
  const rotation xy = multiply(&x, &y);
  return multiply(&xy, &z);
}

/* The rotation matrix's entries in base 3, row by row (orientationCode). */
static uint64_t orientation_code(hm_orientation o) {
  const rotation r = rotation_of(o);
  uint64_t code = 0;
  for (uint8_t i = 0; i < 3; ++i)
    for (uint8_t j = 0; j < 3; ++j) code = code * 3 + (uint64_t)(r.m[i][j] + 1);
  return code;
}

/* The rotation about connector `local`'s axis (y for front and back, x for right and left). */
static uint8_t hinge_axis(uint8_t local) {
  return (local == 0 || local == 2) ? 1 : 0;
}

int8_t hm_relative_rotation(uint8_t local, hm_orientation own, hm_orientation remote) {
  const rotation a = rotation_of(own), b = rotation_of(remote);
  int8_t remote_z[3];
  for (uint8_t i = 0; i < 3; ++i) { /* (aᵀ b) z: the third column of aᵀ b */
    int8_t sum = 0;
    for (uint8_t k = 0; k < 3; ++k) sum = (int8_t)(sum + a.m[k][i] * b.m[k][2]);
    remote_z[i] = sum;
  }
  for (uint8_t q = 0; q < 4; ++q) {
    const rotation turn = about(hinge_axis(local), q);
    if (turn.m[0][2] == remote_z[0] && turn.m[1][2] == remote_z[1] && turn.m[2][2] == remote_z[2]) return (int8_t)q;
  }
  return -1;
}

/* ---- the module rule (module_rule.cpp, in float) ---- */

#define RULE_UNIT_ROW (HM_RULE_INPUTS + 1)
#define RULE_HEIGHT_SCALE 8.0f
#define RULE_CHILDREN_SCALE 3.0f

static float sigmoid(float y) {
  return 1.0f / (1.0f + expf(-y));
}

void hm_rule_inputs(const hm_rule_place* place, float x[HM_RULE_INPUTS]) {
  for (uint8_t i = 0; i < HM_RULE_INPUTS; ++i) x[i] = 0.0f;
  x[0] = place->root ? 1.0f : 0.0f;
  x[1] = place->children == 0 ? 1.0f : 0.0f;
  x[2] = (float)place->children / RULE_CHILDREN_SCALE;
  x[3] = (float)place->subtree_height / RULE_HEIGHT_SCALE;
  x[4] = (float)place->rest_height / RULE_HEIGHT_SCALE;
  if (place->parent_connector < HM_CONNECTORS) x[5 + place->parent_connector] = 1.0f;
  if (place->own_connector < HM_CONNECTORS) x[9 + place->own_connector] = 1.0f;
  if (!place->root) {
    x[13] = kCos[place->rotation & 3];
    x[14] = kSin[place->rotation & 3];
  }
  /* The world's vertical in the module's frame: the bottom row of module -> world. */
  const rotation r = rotation_of(place->orientation);
  for (uint8_t i = 0; i < 3; ++i) x[15 + i] = r.m[2][i];
}

/* The inputs that count: most are 0 (one-hot connectors), and most others are ±1, whose weight is
 * added or taken away (the same float sum as weight × input, as the C++ rule sums it, in order). */
typedef struct {
  uint8_t count;
  uint8_t index[HM_RULE_INPUTS];
  int8_t sign[HM_RULE_INPUTS]; /* +1, -1, or 0: multiply */
} used_inputs;

static float add_inputs(float sum, const HM_FLASH float* w, const used_inputs* used, const float x[HM_RULE_INPUTS]) {
  for (uint8_t k = 0; k < used->count; ++k) {
    const uint8_t i = used->index[k];
    if (used->sign[k] > 0)
      sum += w[i];
    else if (used->sign[k] < 0)
      sum -= w[i];
    else
      sum += w[i] * x[i];
  }
  return sum;
}

hm_rule_outputs hm_rule_evaluate(const hm_rule* rule, const float x[HM_RULE_INPUTS]) {
  used_inputs used;
  used.count = 0;
  for (uint8_t i = 0; i < HM_RULE_INPUTS; ++i) {
    if (x[i] == 0.0f) continue;
    used.index[used.count] = i;
    used.sign[used.count++] = x[i] == 1.0f ? 1 : x[i] == -1.0f ? -1 : 0;
  }
  const uint8_t hidden = rule->hidden > HM_RULE_MAX_HIDDEN ? HM_RULE_MAX_HIDDEN : rule->hidden;
  const uint8_t output_row = (uint8_t)(hidden + HM_RULE_INPUTS + 1);
  float h[HM_RULE_MAX_HIDDEN];
  const HM_FLASH float* p = rule->parameters + 1;
  for (uint8_t u = 0; u < hidden; ++u, p += RULE_UNIT_ROW) h[u] = tanhf(add_inputs(p[HM_RULE_INPUTS], p, &used, x));
  float y[HM_RULE_OUTPUTS];
  for (uint8_t o = 0; o < HM_RULE_OUTPUTS; ++o, p += output_row) {
    float sum = p[output_row - 1];
    for (uint8_t u = 0; u < hidden; ++u) sum += p[u] * h[u];
    y[o] = add_inputs(sum, p + hidden, &used, x);
  }
  hm_rule_outputs out;
  out.amplitude_deg = 90.0f * sigmoid(y[0]);
  out.offset_deg = 60.0f * tanhf(y[1]);
  out.lag_deg = 180.0f * tanhf(y[2]);
  out.coupling = 20.0f * sigmoid(y[3]);
  return out;
}

float hm_rule_frequency(const hm_rule* rule) {
  return 0.25f + 1.75f * sigmoid(rule->parameters[0]);
}

/* ---- bytes ---- */

static uint64_t read_le(const uint8_t* p, uint8_t n) {
  uint64_t v = 0;
  for (uint8_t i = n; i-- > 0;) v = (v << 8) | p[i];
  return v;
}

static void write_le(uint8_t* p, uint64_t v, uint8_t n) {
  for (uint8_t i = 0; i < n; ++i, v >>= 8) p[i] = (uint8_t)v;
}

static void send(hm_module* m, uint8_t c, uint8_t type, const uint8_t* payload, uint8_t length) {
  hm_port* port = &m->ports[c];
  if (port->outbox_length + HM_FRAME_OVERHEAD + length > HM_OUTBOX_BYTES) return; /* cannot happen: 51 bytes a step */
  hm_frame frame;
  frame.type = type;
  frame.source = c;
  frame.length = length;
  memcpy(frame.payload, payload, length);
  port->outbox_length = (uint8_t)(port->outbox_length + hm_frame_encode(&frame, port->outbox + port->outbox_length));
}

static void send_subtree(hm_module* m, uint8_t c, uint64_t hash, uint16_t height) {
  uint8_t p[HM_FRAME_SUBTREE_BYTES];
  write_le(p, hash, 8);
  write_le(p + 8, height, 2);
  send(m, c, HM_FRAME_SUBTREE, p, sizeof p);
}

static void send_tree_head(hm_module* m, uint8_t c) {
  uint8_t p[HM_FRAME_TREE_HEAD_BYTES];
  write_le(p, m->signature, 8);
  write_le(p + 8, m->key, 6);
  write_le(p + 14, m->default_phase, 2);
  send(m, c, HM_FRAME_TREE_HEAD, p, sizeof p);
}

/* The payload size each type must have; 0xff: a type this program does not use. */
static uint8_t expected_length(uint8_t type) {
  switch (type) {
    case HM_FRAME_PING:
      return HM_FRAME_PING_BYTES;
    case HM_FRAME_SUBTREE:
      return HM_FRAME_SUBTREE_BYTES;
    case HM_FRAME_TREE_HEAD:
      return HM_FRAME_TREE_HEAD_BYTES;
    case HM_FRAME_PHASE:
      return HM_FRAME_PHASE_BYTES;
    default:
      return 0xff;
  }
}

/* ---- the module ---- */

void hm_module_init(hm_module* m, const hm_gait_folder* gaits, const hm_rule* rule, uint8_t model, uint8_t default_gait,
                    float link_latency) {
  memset(m, 0, sizeof *m);
  m->gaits = gaits;
  m->rule = rule;
  if (rule) m->rule_frequency_hz = hm_rule_frequency(rule);
  m->model = model;
  m->default_gait = default_gait;
  m->link_latency = link_latency;
  m->discovered_step = HM_NO_STEP;
  for (uint8_t c = 0; c < HM_CONNECTORS; ++c) m->ports[c].last_heard = HM_NO_STEP;
}

void hm_module_status(const hm_module* m, hm_status* s) {
  s->magic = HM_STATUS_MAGIC;
  s->flags = (uint8_t)((m->has_local_id ? HM_STATUS_LOCAL_ID : 0) | (m->root ? HM_STATUS_ROOT : 0) |
                       (m->has_signature ? HM_STATUS_SIGNATURE : 0) | (m->has_key ? HM_STATUS_KEY : 0) |
                       (m->running ? HM_STATUS_RUNNING : 0));
  s->origin = m->origin;
  s->used_count = m->used_count;
  s->local_id = m->local_id;
  s->signature = m->signature;
  s->key = m->key;
  s->discovered_step = m->discovered_step;
  s->frames_dropped = m->frames_dropped;
  s->frames_overflow = m->frames_overflow;
  s->frames_ignored = m->frames_ignored;
  s->busiest_rule_cycles = m->busiest_rule_cycles;
  s->rule_evaluations = m->rule_evaluations;
  s->amplitude = m->amplitude;
  s->offset = m->offset;
  s->phase_deg = m->phase_deg;
  s->frequency_hz = m->frequency_hz;
}

void hm_module_set_start_phase(hm_module* m, float radians) {
  m->has_power_on_phase = 1;
  m->power_on_phase = radians;
}

void hm_module_set_orientation(hm_module* m, hm_orientation imu) {
  m->imu = imu;
}

void hm_module_receive(hm_module* m, uint8_t c, uint8_t byte, float now) {
  hm_port* port = &m->ports[c & 3];
  const uint8_t result = hm_frame_reader_put(&port->reader, byte, now);
  if (result == HM_FRAME_BAD) {
    ++m->frames_dropped;
  } else if (result == HM_FRAME_DONE) {
    if (expected_length(port->reader.frame.type) != port->reader.frame.length)
      ++m->frames_ignored;
    else if (port->inbox_count == HM_INBOX_FRAMES)
      ++m->frames_overflow;
    else
      port->inbox[port->inbox_count++] = port->reader.frame;
  }
}

void hm_module_link_quiet(hm_module* m, uint8_t c) {
  if (hm_frame_reader_timeout(&m->ports[c & 3].reader)) ++m->frames_dropped;
}

static void read_pings(hm_module* m, int32_t step) {
  if (step < 1) return; /* the first pings are sent in step 0 and arrive for step 1 */
  uint32_t local_id = 0;
  static const uint16_t kPlace[HM_CONNECTORS] = {1, 17, 289, 4913};
  m->used_count = 0;
  for (uint8_t c = 0; c < HM_CONNECTORS; ++c) {
    hm_port* port = &m->ports[c];
    int8_t heard_rotation = -1;
    uint8_t heard_remote = 0;
    hm_orientation heard_orientation = {0, 0, 0};
    for (uint8_t i = 0; i < port->inbox_count; ++i) { /* the last trusted ping counts */
      const hm_frame* f = &port->inbox[i];
      if (f->type != HM_FRAME_PING || f->payload[0] > 3 || f->payload[1] > 3 || f->payload[2] > 3) continue;
      const hm_orientation remote = {f->payload[0], f->payload[1], f->payload[2]};
      const int8_t r = hm_relative_rotation(c, m->imu, remote);
      if (r < 0) continue;
      heard_rotation = r;
      heard_remote = f->source;
      heard_orientation = remote;
    }
    if (heard_rotation >= 0) {
      if (!port->linked || port->remote != heard_remote || port->rotation != (uint8_t)heard_rotation)
        port->has_branch = 0;
      port->linked = 1;
      port->remote = heard_remote;
      port->rotation = (uint8_t)heard_rotation;
      port->remote_orientation = heard_orientation;
      port->last_ping = step;
    } else if (port->linked && step - port->last_ping >= HM_LINK_TIMEOUT_STEPS) {
      port->linked = 0;
      port->has_branch = 0;
    }
    if (port->linked) ++m->used_count;
    local_id += (uint32_t)(port->linked ? port->remote + 4u * port->rotation : 16u) * kPlace[c];
  }
  m->has_local_id = 1;
  m->local_id = local_id;
}

/* The canonical hash of this module's side of the tree seen through `excluded` (4: the whole tree). */
static uint64_t side_hash(const hm_module* m, uint8_t excluded) {
  uint64_t h = excluded < HM_CONNECTORS ? combine(TAG_SUBTREE, excluded) : TAG_ROOT;
  for (uint8_t c = 0; c < HM_CONNECTORS; ++c) {
    if (c == excluded) continue;
    const hm_port* port = &m->ports[c];
    if (!port->linked) {
      h = combine(h, FREE_SLOT);
      continue;
    }
    const uint64_t slot = combine(port->remote, port->rotation);
    h = combine(h, combine(slot, port->branch_hash));
  }
  return h;
}

/* (a0, a1, a2, a3) < (b0, b1, b2, b3), lexicographically */
static uint8_t tuple_less(const uint64_t* a, const uint64_t* b, uint8_t n) {
  for (uint8_t i = 0; i < n; ++i)
    if (a[i] != b[i]) return a[i] < b[i];
  return 0;
}

/* The module's place; the rule is evaluated again only when it changes. */
static void set_place(hm_module* m, const hm_rule_place* place) {
  if (m->has_place && memcmp(&m->place, place, sizeof *place) == 0) return;
  m->has_place = 1;
  m->place = *place;
  if (!m->rule) return;
  const uint32_t start = m->cycles ? m->cycles() : 0;
  float inputs[HM_RULE_INPUTS];
  hm_rule_inputs(place, inputs);
  m->rule_outputs = hm_rule_evaluate(m->rule, inputs);
  ++m->rule_evaluations;
  if (m->cycles) {
    const uint32_t took = m->cycles() - start;
    if (took > m->busiest_rule_cycles) m->busiest_rule_cycles = took;
  }
}

/* This module's place when its parent is across `in` (TreeProgram::childPlace). */
static hm_rule_place child_place(const hm_module* m, uint8_t in) {
  const hm_port* parent = &m->ports[in];
  hm_rule_place place;
  memset(&place, 0, sizeof place); /* every byte, padding too: places are compared with memcmp */
  place.children = (uint8_t)(m->used_count - 1);
  for (uint8_t c = 0; c < HM_CONNECTORS; ++c)
    if (c != in && m->ports[c].has_branch && m->ports[c].branch_height + 1 > place.subtree_height)
      place.subtree_height = (uint16_t)(m->ports[c].branch_height + 1);
  place.rest_height = parent->has_branch ? (uint16_t)(parent->branch_height + 1) : 1;
  place.parent_connector = parent->remote;
  place.own_connector = in;
  place.rotation = parent->rotation;
  place.orientation = m->imu;
  return place;
}

static void find_root(hm_module* m) {
  m->root = 0;
  for (uint8_t c = 0; c < HM_CONNECTORS; ++c)
    if (m->ports[c].linked && !m->ports[c].has_branch) return; /* not every branch is known yet */
  uint8_t deepest = HM_CONNECTORS;
  uint16_t first = 0, second = 0;
  for (uint8_t c = 0; c < HM_CONNECTORS; ++c) {
    if (!m->ports[c].has_branch) continue;
    const uint16_t depth = (uint16_t)(m->ports[c].branch_height + 1);
    if (depth > first) {
      second = first;
      first = depth;
      deepest = c;
    } else if (depth > second) {
      second = depth;
    }
  }
  uint64_t signature = 0;
  if (first == second) { /* the one centre (also a single module) */
    signature = combine(TAG_CENTRE, side_hash(m, HM_CONNECTORS));
    m->root = 1;
  } else if (first == second + 1) { /* one of two centres; the other is across `deepest` */
    const hm_port* other = &m->ports[deepest];
    const int8_t other_rotation = hm_relative_rotation(other->remote, other->remote_orientation, m->imu);
    const uint64_t mine[4] = {side_hash(m, deepest), deepest, other->rotation, orientation_code(m->imu)};
    const uint64_t theirs[4] = {other->branch_hash, other->remote, (uint64_t)(other_rotation < 0 ? 0 : other_rotation),
                                orientation_code(other->remote_orientation)};
    const uint8_t theirs_first = tuple_less(theirs, mine, 3);
    const uint64_t* low = theirs_first ? theirs : mine;
    const uint64_t* high = theirs_first ? mine : theirs;
    signature = TAG_BICENTRE;
    for (uint8_t i = 0; i < 3; ++i) signature = combine(signature, low[i]);
    for (uint8_t i = 0; i < 3; ++i) signature = combine(signature, high[i]);
    m->root = tuple_less(mine, theirs, 4);
  }
  if (!m->root) return;
  m->has_signature = m->has_key = 1;
  m->signature = signature;
  m->key = hm_root_key();
  m->default_phase = 0;
  hm_rule_place place;
  memset(&place, 0, sizeof place);
  place.root = 1;
  place.children = m->used_count;
  place.subtree_height = first;
  place.parent_connector = place.own_connector = HM_NO_CONNECTOR;
  place.orientation = m->imu;
  set_place(m, &place);
  for (uint8_t c = 0; c < HM_CONNECTORS; ++c)
    if (m->ports[c].linked) send_tree_head(m, c);
}

static void follow_tree_head(hm_module* m) {
  for (uint8_t in = 0; in < HM_CONNECTORS; ++in) {
    const hm_port* parent = &m->ports[in];
    if (!parent->linked) continue;
    for (uint8_t i = 0; i < parent->inbox_count; ++i) {
      const hm_frame* f = &parent->inbox[i];
      if (f->type != HM_FRAME_TREE_HEAD) continue;
      m->has_signature = m->has_key = 1;
      m->signature = read_le(f->payload, 8);
      m->key = hm_child_key(read_le(f->payload + 8, 6), parent->remote, in, parent->rotation);
      const uint16_t phase = (uint16_t)read_le(f->payload + 14, 2);
      const hm_rule_place place = child_place(m, in);
      set_place(m, &place);
      /* tree_protocol::childPhase: the parent's phase and the lag, in 1/65536 turns */
      const long step = m->rule ? lroundf(m->rule_outputs.lag_deg / 360.0f * 65536.0f) : 0;
      m->default_phase = (uint16_t)(phase + (uint16_t)step);
      for (uint8_t out = 0; out < HM_CONNECTORS; ++out)
        if (out != in && m->ports[out].linked) send_tree_head(m, out);
      return;
    }
  }
}

/* ---- the oscillator ---- */

static float wrapped(float phase) {
  const float w = fmodf(phase, TURN);
  return w < 0 ? w + TURN : w;
}

/* Into [-π, π]. */
static float wrapped_half(float angle) {
  return angle - TURN * roundf(angle / TURN);
}

static float clamp_joint(float degrees) {
  return degrees > HM_JOINT_LIMIT_DEG    ? HM_JOINT_LIMIT_DEG
         : degrees < -HM_JOINT_LIMIT_DEG ? -HM_JOINT_LIMIT_DEG
                                         : degrees;
}

uint8_t hm_module_shared_phase(const hm_module* m, float now, float* phase) {
  if (!m->running || m->model == HM_MODEL_SINUSOID || !m->started) return 0;
  *phase = wrapped(m->psi + TURN * m->frequency_hz * (now - m->psi_time));
  return 1;
}

static void hear(hm_port* port, float omega, float phase, float at) {
  if (port->heard) {
    const float predicted = port->heard_phase + omega * (at - port->heard_at);
    const float surprise = wrapped_half(phase - predicted);
    if (fabsf(surprise) < BLEND_WINDOW_RAD) {
      port->heard_phase = wrapped(predicted + BLEND * surprise);
      port->heard_at = at;
      return;
    }
  }
  port->heard = 1;
  port->heard_phase = wrapped(phase);
  port->heard_at = at;
}

static void gait_communicate(hm_module* m, int32_t step, float now) {
  if (!m->running) return;
  const float omega = TURN * m->frequency_hz;
  for (uint8_t c = 0; c < HM_CONNECTORS; ++c) {
    hm_port* port = &m->ports[c];
    for (uint8_t i = 0; i < port->inbox_count; ++i) {
      const hm_frame* f = &port->inbox[i];
      if (f->type != HM_FRAME_PHASE) continue;
      if (m->model != HM_MODEL_SINUSOID)
        hear(port, omega, (float)read_le(f->payload, 2) * (TURN / 65536.0f), f->arrived - m->link_latency);
      port->last_heard = step;
    }
    if (port->last_heard != HM_NO_STEP && step - port->last_heard >= HM_LINK_TIMEOUT_STEPS) {
      port->heard = 0;
      port->last_heard = HM_NO_STEP;
    }
  }
  float phase;
  if (hm_module_shared_phase(m, now, &phase)) {
    long turns = lroundf(phase / TURN * 65536.0f);
    uint8_t p[2];
    write_le(p, (uint64_t)(turns & 0xffff), 2);
    for (uint8_t c = 0; c < HM_CONNECTORS; ++c) send(m, c, HM_FRAME_PHASE, p, sizeof p);
  }
}

static void gait_set(hm_module* m, float amplitude, float offset, float phase_deg, float coupling, float frequency,
                     uint8_t origin, float now) {
  m->origin = origin;
  if (m->running && m->amplitude == amplitude && m->offset == offset && m->phase_deg == phase_deg &&
      m->coupling == coupling && m->frequency_hz == frequency)
    return;
  /* A new table goes on from the phase the old one had, else from the power-on phase. */
  m->has_start_phase = hm_module_shared_phase(m, now, &m->start_phase);
  if (!m->has_start_phase && m->has_power_on_phase) {
    m->has_start_phase = 1;
    m->start_phase = m->power_on_phase;
  }
  m->amplitude = amplitude;
  m->offset = offset;
  m->phase_deg = phase_deg;
  m->coupling = coupling;
  m->frequency_hz = frequency;
  m->running = 1;
  m->started = 0;
  for (uint8_t c = 0; c < HM_CONNECTORS; ++c) {
    m->ports[c].heard = 0;
    m->ports[c].last_heard = HM_NO_STEP;
  }
}

static void gait_clear(hm_module* m) {
  m->running = 0;
  m->origin = HM_ORIGIN_NONE;
}

float hm_module_control(hm_module* m, float now) {
  if (!m->running) return 0.0f;
  const float omega = TURN * m->frequency_hz;
  const float phi = m->phase_deg * (TURN / 360.0f);
  if (m->model == HM_MODEL_SINUSOID) return clamp_joint(m->amplitude * sinf(omega * now + phi) + m->offset);
  if (!m->started) {
    m->psi = wrapped(m->has_start_phase ? m->start_phase : omega * now);
    m->psi_time = now;
    m->started = 1;
  } else if (now > m->psi_time) {
    float pull = 0;
    uint8_t heard = 0;
    for (uint8_t c = 0; c < HM_CONNECTORS; ++c) {
      const hm_port* port = &m->ports[c];
      if (!port->heard) continue;
      pull += wrapped_half(port->heard_phase + omega * (m->psi_time - port->heard_at) - m->psi);
      ++heard;
    }
    const float rate = omega + (heard ? m->coupling * pull / heard : 0.0f);
    m->psi = wrapped(m->psi + rate * (now - m->psi_time));
    m->psi_time = now;
  }
  return clamp_joint(m->amplitude * sinf(m->psi + phi) + m->offset);
}

/* ---- the gait tables ---- */

/* The rule's parameters at the module's place (TreeProgram::setParameters). */
static void rule_gait(hm_module* m, uint8_t origin, int32_t step, float now) {
  const hm_rule_outputs* r = &m->rule_outputs;
  gait_set(m, r->amplitude_deg, r->offset_deg, (float)m->default_phase * (360.0f / 65536.0f), r->coupling,
           m->rule_frequency_hz, origin, now);
  if (m->discovered_step == HM_NO_STEP) m->discovered_step = step;
}

static void set_parameters(hm_module* m, int32_t step, float now) {
  if (!m->has_signature || !m->has_key || !m->gaits) return;
  if (m->model == HM_MODEL_RULE) {
    if (m->has_place && m->rule)
      rule_gait(m, HM_ORIGIN_RULE, step, now);
    else
      gait_clear(m);
    return;
  }
  const hm_gait_folder* folder = m->gaits;
  for (uint16_t i = 0; i < folder->configuration_count; ++i) {
    const hm_gait_configuration configuration = folder->configurations[i];
    if (configuration.signature != m->signature) continue;
    for (uint16_t j = 0; j < configuration.entry_count; ++j) {
      const hm_gait_entry entry = folder->entries[configuration.first_entry + j];
      if (entry.key != m->key) continue;
      gait_set(m, entry.amplitude, entry.offset, entry.phase_deg, entry.coupling, configuration.frequency_hz,
               HM_ORIGIN_TABLE, now);
      if (m->discovered_step == HM_NO_STEP) m->discovered_step = step;
      return;
    }
    gait_clear(m); /* the configuration has a table without this module: hold still */
    return;
  }
  if (!m->default_gait || !m->has_place || !m->rule) {
    gait_clear(m);
    return;
  }
  rule_gait(m, HM_ORIGIN_DEFAULT, step, now);
}

void hm_module_communicate(hm_module* m, int32_t step, float now) {
  read_pings(m, step);
  if (m->has_local_id) {
    /* A branch is what its connector last said. */
    for (uint8_t c = 0; c < HM_CONNECTORS; ++c) {
      hm_port* port = &m->ports[c];
      if (!port->linked) continue;
      for (uint8_t i = 0; i < port->inbox_count; ++i)
        if (port->inbox[i].type == HM_FRAME_SUBTREE) {
          port->has_branch = 1;
          port->branch_hash = read_le(port->inbox[i].payload, 8);
          port->branch_height = (uint16_t)read_le(port->inbox[i].payload + 8, 2);
        }
    }
    /* Out of each used connector: our side, once every other used connector has told us its side. */
    for (uint8_t out = 0; out < HM_CONNECTORS; ++out) {
      if (!m->ports[out].linked) continue;
      uint16_t height = 0;
      uint8_t complete = 1;
      for (uint8_t c = 0; c < HM_CONNECTORS; ++c) {
        if (c == out || !m->ports[c].linked) continue;
        if (!m->ports[c].has_branch)
          complete = 0;
        else if (m->ports[c].branch_height + 1 > height)
          height = (uint16_t)(m->ports[c].branch_height + 1);
      }
      if (complete) send_subtree(m, out, side_hash(m, out), height);
    }
    find_root(m);
    if (!m->root) follow_tree_head(m);
  }
  const uint8_t ping[3] = {m->imu.roll, m->imu.pitch, m->imu.yaw};
  for (uint8_t c = 0; c < HM_CONNECTORS; ++c) send(m, c, HM_FRAME_PING, ping, sizeof ping);
  gait_communicate(m, step, now);
  for (uint8_t c = 0; c < HM_CONNECTORS; ++c) m->ports[c].inbox_count = 0;
  set_parameters(m, step, now);
}
