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

"""make bench's scripts keep working: its verdicts, the offline and start-up benchmarks, small."""

import os
import sys

import pytest
from support import ROOT

sys.path.insert(0, str(ROOT / 'benchmarks'))
targets = pytest.importorskip('targets')
bench_offline = pytest.importorskip('bench_offline')
bench_startup = pytest.importorskip('bench_startup')


def test_targets_are_judged_in_their_direction():
    summary = dict(targets.TARGETS)
    summary.update(targets.MINIMUM_TARGETS)
    summary['tau_ratio_vs_pinocchio'] = targets.TARGETS['tau_ratio_vs_pinocchio'] * 1.01
    summary['profile_csv_samples_per_s'] = targets.MINIMUM_TARGETS[
        'profile_csv_samples_per_s'] * 0.99
    del summary['rss_growth_mb']
    verdicts = {line.split()[0]: line.split()[-2:] for line in
                targets.format_targets(summary).splitlines()[1:]}
    assert verdicts.pop('tau_ratio_vs_pinocchio')[-1] == 'MISSES'
    assert verdicts.pop('profile_csv_samples_per_s')[-1] == 'MISSES'
    assert verdicts.pop('rss_growth_mb') == ['not', 'measured']
    assert {verdict[-1] for verdict in verdicts.values()} == {'meets'}


def test_offline_benchmark_runs_on_a_small_input():
    summary = bench_offline.run(samples=3000, messages=300, rounds=1, log=lambda line: None)
    assert summary['profile_samples'] == 3000
    assert summary['profile_csv_samples_per_s'] > 0
    assert summary['profile_bag_ratio_vs_reader'] > 0
    assert 'bag of 300 JointState' in bench_offline.format_table(summary)


@pytest.mark.dds
def test_startup_benchmark_runs_warm_on_a_short_hold():
    # Warm only (the package's own cache, which the other tests have filled): a cold round
    # compiles for a minute. The node runs on this test run's domain, on this machine only.
    domain = int(os.environ.get('ROS_DOMAIN_ID') or 11 + os.getpid() % 9)
    summary = bench_startup.run(hold=0.5, rounds=1, cold=False, domain_id=domain,
                                log=lambda line: None)
    assert summary['errors'] == []
    assert summary['node_first_torque_warm_s'] > 0
    assert summary['node_rss_mb'] > 0
    assert summary['compute_torques_warm_s'] > 0
    assert summary['node_first_torque_cold_s'] is None
    table = bench_startup.format_table(summary)
    assert table.splitlines()[1].startswith('node start -> first joint_torques [s]')
