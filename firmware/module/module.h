/* SPDX-License-Identifier: GPL-3.0-or-later */
/* The module program in C: what one module's microcontroller runs (docs/spec.md §8.6).
 *
 * The tree protocol (src/hormones/tree_program.hpp explains it; this is the same protocol, step
 * for step and hash for hash), the lookup of the module's own gait parameters in the gait tables
 * compiled into its flash, the module rule (include/hormodular/gait/module_rule.hpp: the default
 * gait, and every module's gait under `--gait-model rule:FILE`) and the `sinusoid` and `cpg` gait
 * models. Hormones come in and go out as frames (frame.h), one byte at a time, on one link per
 * connector.
 *
 * One source for both builds: avr-gcc builds it for the module's ATmega2560 (firmware/module/
 * avr_main.c drives the UARTs, the timer and the servo pulse), the host compiler for the simulator,
 * where `simulate --program firmware` runs it in every module (src/hormones/firmware_program.cpp).
 * Numbers are float, as on the MCU. */
#ifndef HORMODULAR_MODULE_H
#define HORMODULAR_MODULE_H

#include <stdint.h>

#include "frame.h"

#ifdef __cplusplus
extern "C" {
#endif

#if defined(__AVR__) && !defined(__cplusplus)
#define HM_FLASH __flash
#else
#define HM_FLASH
#endif

#define HM_CONNECTORS 4
/* The module's clock: a control step each 20 ms servo frame, a communication step each fifth
 * (t_comm = 100 ms); the C++ side holds the same (EmulatedModules::kCommunicationPeriod). */
#define HM_SERVO_FRAME_MS 20
#define HM_FRAMES_PER_COMMUNICATION 5
#define HM_INBOX_FRAMES 8 /* frames a connector holds between two communication steps */
#define HM_OUTBOX_BYTES 64
#define HM_LINK_TIMEOUT_STEPS 8 /* kLinkTimeoutSteps */
/* The joint's limit (±), as the C++ programs have it: kJointLimitDeg (static_assert in firmware_program.cpp). */
#define HM_JOINT_LIMIT_DEG 90.0f
#define HM_NO_STEP (-1L)

/* HM_MODEL_RULE: every module runs the rule, whatever the tables say, on the cpg oscillator
 * (`--gait-model rule:FILE`). */
enum { HM_MODEL_SINUSOID = 0, HM_MODEL_CPG = 1, HM_MODEL_RULE = 2 };
enum { HM_ORIGIN_NONE = 0, HM_ORIGIN_TABLE = 1, HM_ORIGIN_DEFAULT = 2, HM_ORIGIN_RULE = 3 };

/* An IMU reading rounded to quarter turns: roll, pitch, yaw, each 0..3
 * (the module frame in the world is Rx(yaw) Ry(pitch) Rz(roll)). */
typedef struct {
  uint8_t roll, pitch, yaw;
} hm_orientation;

/* The gait tables, as the build step writes them (hormodular module-firmware). */
typedef struct {
  uint64_t key; /* < 2^48 */
  float amplitude, offset, phase_deg;
  float coupling; /* cpg's K, 1/s */
} hm_gait_entry;
typedef struct {
  uint64_t signature;
  float frequency_hz;
  uint16_t first_entry, entry_count;
} hm_gait_configuration;
typedef struct {
  const HM_FLASH hm_gait_configuration* configurations;
  uint16_t configuration_count;
  const HM_FLASH hm_gait_entry* entries;
} hm_gait_folder;

/* The module rule (version 1 of module_rule.hpp; static_asserts in firmware_program.cpp): its
 * parameters as ModuleRule::parameters() orders them: the frequency's weight, each hidden unit's row (the
 * inputs' weights, then its bias), each output's row (the hidden units' weights, the inputs', the
 * bias). On the AVR they are in flash, written by `hormodular module-firmware`. */
#define HM_RULE_INPUTS 18
#define HM_RULE_OUTPUTS 4
#define HM_RULE_MAX_HIDDEN 32
typedef struct {
  uint8_t hidden; /* 0..HM_RULE_MAX_HIDDEN */
  const HM_FLASH float* parameters;
} hm_rule;

/* What a module knows of its place once the tree protocol has settled (RulePlace). */
#define HM_NO_CONNECTOR 4
typedef struct {
  uint8_t root;
  uint8_t children;                        /* used connectors other than the parent's */
  uint16_t subtree_height;                 /* edges to the farthest module below */
  uint16_t rest_height;                    /* edges to the farthest module through the parent (root: 0) */
  uint8_t parent_connector, own_connector; /* 0..3; HM_NO_CONNECTOR at the root */
  uint8_t rotation;                        /* the mating rotation, quarter turns */
  hm_orientation orientation;              /* the IMU's */
} hm_rule_place;

typedef struct {
  float amplitude_deg, offset_deg, lag_deg, coupling;
} hm_rule_outputs;

void hm_rule_inputs(const hm_rule_place* place, float inputs[HM_RULE_INPUTS]);
hm_rule_outputs hm_rule_evaluate(const hm_rule* rule, const float inputs[HM_RULE_INPUTS]);
float hm_rule_frequency(const hm_rule* rule);

typedef struct {
  /* what the pings said */
  uint8_t linked, remote, rotation;
  hm_orientation remote_orientation;
  int32_t last_ping;
  /* the side behind this connector, from its Subtree hormone */
  uint8_t has_branch;
  uint16_t branch_height;
  uint64_t branch_hash;
  /* cpg: the neighbour's phase */
  uint8_t heard;
  float heard_phase, heard_at;
  int32_t last_heard;
  /* the link */
  hm_frame_reader reader;
  uint8_t inbox_count;
  hm_frame inbox[HM_INBOX_FRAMES];
  uint8_t outbox_length;
  uint8_t outbox[HM_OUTBOX_BYTES];
} hm_port;

/* A free-running count of CPU cycles (it may wrap), where the platform has one. */
typedef uint32_t (*hm_cycle_counter)(void);

typedef struct {
  const hm_gait_folder* gaits; /* NULL: discovery only */
  const hm_rule* rule;         /* the default gait's, or every module's under HM_MODEL_RULE */
  uint8_t model;
  uint8_t default_gait;
  float link_latency;      /* s */
  hm_cycle_counter cycles; /* NULL: the rule's cost is not counted */

  hm_orientation imu;
  hm_port ports[HM_CONNECTORS];
  uint8_t used_count;
  uint8_t has_local_id;
  uint32_t local_id;
  uint8_t root;
  uint8_t has_signature, has_key;
  uint64_t signature, key;
  uint16_t default_phase; /* 1/65536 turns */
  int32_t discovered_step;

  /* the rule: evaluated when the module's place changes */
  uint8_t has_place;
  hm_rule_place place;
  hm_rule_outputs rule_outputs;
  float rule_frequency_hz;
  uint32_t rule_evaluations, busiest_rule_cycles;

  /* the gait */
  uint8_t origin;
  uint8_t running;
  float amplitude, offset, phase_deg, frequency_hz, coupling;
  uint8_t started, has_start_phase, has_power_on_phase;
  float psi, psi_time, start_phase, power_on_phase;

  /* counters */
  uint32_t frames_dropped;  /* corrupt or cut off */
  uint32_t frames_overflow; /* more than HM_INBOX_FRAMES in one step */
  uint32_t frames_ignored;  /* whole frames of a type or size this program does not use */
} hm_module;

/* What the module knows, in a fixed little-endian layout: the MCU keeps one up to date after every
 * communication step, and tells where it is in GPIOR1 (low byte) and GPIOR2 (high byte), so that an
 * emulator (or a debugger) reads the module's key without a line of output. */
#define HM_STATUS_MAGIC 0x4D48 /* "HM" */
#define HM_STATUS_LOCAL_ID 0x01
#define HM_STATUS_ROOT 0x02
#define HM_STATUS_SIGNATURE 0x04
#define HM_STATUS_KEY 0x08
#define HM_STATUS_RUNNING 0x10
typedef struct __attribute__((packed)) {
  uint16_t magic;
  uint8_t flags;
  uint8_t origin;
  uint8_t used_count;
  uint32_t local_id;
  uint64_t signature;
  uint64_t key;
  int32_t discovered_step;
  int32_t step;
  uint32_t frames_dropped, frames_overflow, frames_ignored;
  uint32_t busiest_communication_cycles; /* the longest communication step so far, CPU cycles */
  uint32_t busiest_control_cycles;       /* the longest control step so far */
  uint32_t busiest_rule_cycles;          /* the longest evaluation of the rule so far */
  uint32_t rule_evaluations;
  float amplitude, offset, phase_deg, frequency_hz; /* what it runs (HM_STATUS_RUNNING) */
} hm_status;
void hm_module_status(const hm_module* m, hm_status* status);

/* `rule` may be NULL only without gaits (discovery only). */
void hm_module_init(hm_module* m, const hm_gait_folder* gaits, const hm_rule* rule, uint8_t model, uint8_t default_gait,
                    float link_latency);
/* Where a free-running oscillator starts (radians; its power-on state under --random-phase). */
void hm_module_set_start_phase(hm_module* m, float radians);
void hm_module_set_orientation(hm_module* m, hm_orientation imu);

/* A byte from connector c's link at time `now` (s); a link silent for a byte time: quiet. */
void hm_module_receive(hm_module* m, uint8_t c, uint8_t byte, float now);
void hm_module_link_quiet(hm_module* m, uint8_t c);

/* One communication step: reads the frames received since the last one and fills every
 * connector's outbox (the caller sends ports[c].outbox, then sets outbox_length to 0). */
void hm_module_communicate(hm_module* m, int32_t step, float now);
/* One control step: the joint target, degrees (0 until the module has its parameters). */
float hm_module_control(hm_module* m, float now);
/* cpg: the phase shared with the neighbours (radians); returns 0 when there is none. */
uint8_t hm_module_shared_phase(const hm_module* m, float now, float* phase);

/* Exposed for the tests: the protocol's keys and orientation arithmetic. */
uint64_t hm_root_key(void);
uint64_t hm_child_key(uint64_t parent, uint8_t parent_connector, uint8_t own_connector, uint8_t rotation);
/* 0..3, or -1 when no mating rotation gives the neighbour's orientation. */
int8_t hm_relative_rotation(uint8_t local, hm_orientation own, hm_orientation remote);

#ifdef __cplusplus
}
#endif

#endif
