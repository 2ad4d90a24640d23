/* SPDX-License-Identifier: GPL-3.0-or-later */
/* The gait tables and the module rule compiled into a module's flash: module_gaits.c, written by
 * `hormodular module-firmware --gaits DIR` from a tree-protocol gait folder and the rule it runs
 * (the shipped default rule, or the `--gait-model rule:FILE` rule). */
#ifndef HORMODULAR_MODULE_GAITS_H
#define HORMODULAR_MODULE_GAITS_H

#include "module.h"

extern const hm_gait_folder hm_module_gaits;
extern const uint8_t hm_module_gait_model; /* HM_MODEL_SINUSOID, HM_MODEL_CPG or HM_MODEL_RULE */
extern const hm_rule hm_module_rule;

#endif
