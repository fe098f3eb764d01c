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

"""make bench's simulation benchmark keeps working: the step timing, on a few steps."""

import sys

import pytest
from support import ROOT

pytest.importorskip('mujoco')
sys.path.insert(0, str(ROOT / 'benchmarks'))
bench_sim = pytest.importorskip('bench_sim')
targets = pytest.importorskip('targets')


def test_the_step_is_timed_beside_mj_step_and_the_miss_ratio_has_a_target():
    summary = bench_sim.step_times(rounds=2, steps=50)
    assert summary['sim_step_us'] > 0 and summary['sim_mj_step_us'] > 0
    assert targets.TARGETS['sim_deadline_miss_ratio'] == 0.001
    summary.update(sim_steps=1000, sim_deadline_misses=2, sim_deadline_miss_ratio=0.002,
                   sim_late_max_us=150.0, sim_real_time_factor=1.0, sim_resyncs=0,
                   sim_command_timeouts=0, sim_step_time_mean_us=90.0,
                   sim_deadline_miss_ratio_normal=0.01, sim_steps_normal=300)
    table = bench_sim.format_table(summary)
    assert '2 (0.00200)' in table and 'SimulatedArm.step' in table
    verdict = [line for line in targets.format_targets(summary).splitlines()
               if line.startswith('sim_deadline_miss_ratio')]
    assert verdict and verdict[0].endswith('MISSES')
