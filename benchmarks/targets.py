# Copyright 2026 The inverse_dynamics Authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""The targets of make bench's headline figures (issues 5, 10 to 13, 20 to 22), their verdicts."""

TARGETS = {
    'tau_ratio_vs_pinocchio': 10.0,
    'tau_actuated_ratio_vs_plain': 1.1,
    'tau_actuated_ratio_vs_pinocchio': 2.0,
    'mcg_ratio_vs_pinocchio': 10.0,
    'e2e_loss_1khz': 0.0,
    'e2e_p50_ratio_vs_relay': 1.2,
    'e2e_p99_ratio_vs_relay': 1.5,
    'cpu_ratio_vs_relay': 1.3,
    'rss_growth_mb': 5.0,
    'trajectory_p50_ratio_vs_relay': 1.5,
    'trajectory_lost': 0,
    'profile_bag_ratio_vs_reader': 1.5,
    'identify_seconds_20k': 30.0,
    'sim_deadline_miss_ratio': 0.001,
    'observer_ratio_vs_tau': 3.0,
    'observer_cpu_ratio_vs_relay': 1.3,
    'observer_p50_ratio_vs_relay': 1.2,
    # start-up, node start to its first joint_torques and one compute_torques run [s]: cold is
    # the first run after an install (no numba cache), warm every run after it
    'node_first_torque_cold_s': 20.0,
    'node_first_torque_warm_s': 1.5,
    'compute_torques_cold_s': 20.0,
    'compute_torques_warm_s': 1.5,
}
# Figures for which higher is better.
MINIMUM_TARGETS = {
    'profile_csv_samples_per_s': 500_000.0,
}


def format_targets(summary):
    """
    Return the headline figures beside their targets.

    :param summary: the merged summary.
    :return: a multi-line string.
    """
    lines = [f'{"figure":<32}{"value":>10}{"target":>12}  verdict']
    targets = [(key, target, '<=') for key, target in TARGETS.items()]
    targets += [(key, target, '>=') for key, target in MINIMUM_TARGETS.items()]
    for key, target, direction in targets:
        value = summary.get(key)
        bound = f'{direction} {target:g}'
        if value is None:
            lines.append(f'{key:<32}{"-":>10}{bound:>12}  not measured')
            continue
        meets = value <= target if direction == '<=' else value >= target
        lines.append(f'{key:<32}{value:>10.4g}{bound:>12}  {"meets" if meets else "MISSES"}')
    return '\n'.join(lines)
