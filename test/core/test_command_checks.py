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

"""
The node's commands beyond joint states, without ROS: the tip wrench's bound and the throttle.

A tip wrench is refused beyond the bound of every model number (MAGNITUDE_LIMIT, 1e9 N and
N m), as a payload value is; within it the efforts stay finite and equal the core's J^T w,
without a numpy warning. Rejected payloads and wrenches share a throttle of their own: a burst
of a thousand gives one line, and the counts are in the diagnostics.
"""

import array
import math
from types import SimpleNamespace
import warnings

from inverse_dynamics import inverse_dynamics, load_model
from inverse_dynamics.mathematics.differentiation import Differentiator
from inverse_dynamics.mathematics.dynamics import wrench_efforts
from inverse_dynamics.mathematics.model import MAGNITUDE_LIMIT
import inverse_dynamics.node.joint_step as joint_step
from inverse_dynamics.node.joint_step import JointStep, Statistics, TipWrench, WRENCH_FIELDS
from inverse_dynamics.node.options import NODE_OPTIONS
import numpy as np
import pytest
from seed_case import Q, QD, SEED_FILE

MODEL = load_model(SEED_FILE)
OPTIONS = dict({option.name: option.default for option in NODE_OPTIONS},
               acceleration_source='zero')
BOUND_TEXT = 'must be at most 1e9 in magnitude (SI units; larger values overflow the dynamics)'


def wrench_message(values, frame=''):
    force = SimpleNamespace(x=values[0], y=values[1], z=values[2])
    torque = SimpleNamespace(x=values[3], y=values[4], z=values[5])
    return SimpleNamespace(wrench=SimpleNamespace(force=force, torque=torque),
                           header=SimpleNamespace(frame_id=frame))


def joint_state():
    return SimpleNamespace(name=list(MODEL.joint_names), position=array.array('d', Q),
                           velocity=array.array('d', QD), effort=array.array('d'),
                           header=SimpleNamespace(stamp=SimpleNamespace(sec=1, nanosec=0)))


def step_with(wrench):
    buffers = [array.array('d', bytes(8 * MODEL.dof)) for _ in range(4)]
    step = JointStep(MODEL, OPTIONS, *buffers)
    problem = step.compute(joint_state(), Differentiator(MODEL.dof, 0.0, 0.0), wrench)
    return problem, np.array(buffers[2])


@pytest.mark.parametrize('value, message', [
    (1e308, f'{BOUND_TEXT}, got 1e+308'), (-1e308, f'{BOUND_TEXT}, got -1e+308'),
    (1.000001e9, f'{BOUND_TEXT}, got 1000001000.0'),
    (math.nan, 'must be finite, got nan'), (-math.inf, 'must be finite, got -inf'),
])
@pytest.mark.parametrize('field', range(6), ids=WRENCH_FIELDS)
def test_an_absurd_wrench_is_refused_naming_its_field_and_the_old_one_stays(field, value,
                                                                            message):
    wrench = TipWrench()
    assert wrench.take(MODEL, wrench_message([1.0, 2.0, 3.0, 0.1, 0.2, 0.3]), 5.0) is None
    values = [0.0] * 6
    values[field] = value
    with warnings.catch_warnings():
        warnings.simplefilter('error')
        assert wrench.take(MODEL, wrench_message(values), 6.0) == \
            f'{WRENCH_FIELDS[field]}: {message}'
    np.testing.assert_array_equal(wrench.wrench, [1.0, 2.0, 3.0, 0.1, 0.2, 0.3])
    assert wrench.received_at == 5.0


def test_the_bound_is_the_model_s_and_a_wrench_at_it_gives_finite_core_efforts():
    assert MAGNITUDE_LIMIT == 1e9
    values = [MAGNITUDE_LIMIT, -MAGNITUDE_LIMIT, MAGNITUDE_LIMIT] * 2
    with warnings.catch_warnings():
        warnings.simplefilter('error')  # no overflow anywhere, numpy's warnings included
        for frame, axes in (('', 'tip'), ('base', 'base')):
            wrench = TipWrench()
            assert wrench.take(MODEL, wrench_message(values, frame), 1.0) is None
            problem, effort = step_with(wrench)
            assert problem is None
            expected = (inverse_dynamics(MODEL, Q, QD, np.zeros(6))
                        + wrench_efforts(MODEL, Q, values, axes))
            assert np.isfinite(expected).all()
            np.testing.assert_allclose(effort, expected, rtol=1e-12, atol=0)
            statistics = Statistics()
            statistics.report(MODEL, OPTIONS, wrench=wrench)


def test_joint_states_go_on_after_a_refused_wrench_without_a_warning():
    wrench = TipWrench()
    with warnings.catch_warnings():
        warnings.simplefilter('error')
        assert wrench.take(MODEL, wrench_message([1e308] * 6), 1.0) is not None
        problem, effort = step_with(None)  # the node passes no wrench: none is in force
        assert problem is None
        np.testing.assert_allclose(effort, inverse_dynamics(MODEL, Q, QD, np.zeros(6)),
                                   rtol=1e-12, atol=1e-12)
        Statistics().report(MODEL, OPTIONS, wrench=None)


@pytest.fixture
def clock(monkeypatch):
    now = [100.0]
    monkeypatch.setattr(joint_step.time, 'monotonic', lambda: now[0])
    return now


def test_a_burst_of_rejections_gives_one_line_and_counts_them_all(clock):
    statistics = Statistics()
    lines = [statistics.reject_wrench(f'wrench.force.x: {BOUND_TEXT}, got 1e+308')
             for _ in range(1000)]
    lines += [statistics.reject_payload('payload.mass: must be >= 0, got -1.0')
              for _ in range(1000)]
    logged = [line for line in lines if line is not None]
    assert logged == [f'tip_wrench rejected (keeping the previous one): wrench.force.x: '
                      f'{BOUND_TEXT}, got 1e+308 (at most one warning per 5 s; totals on '
                      '/diagnostics)']
    values = dict(statistics.report(MODEL, OPTIONS)[2])
    assert values['tip_wrench.rejected'] == '1000'
    assert values['payload_topic.rejected'] == '1000'
    clock[0] += joint_step.WARNING_PERIOD
    assert statistics.reject_payload('payload.mass: must be >= 0, got -2.0') == (
        'payload rejected (keeping the previous one): payload.mass: must be >= 0, got -2.0; '
        'also since the last warning: tip wrenches rejected 999, payloads rejected 1000 (at '
        'most one warning per 5 s; totals on /diagnostics)')


def test_rejections_and_joint_state_drops_do_not_hide_each_other(clock):
    statistics = Statistics()
    assert statistics.drop('non_finite', 'non-finite position') is not None
    assert statistics.drop('non_finite', 'again') is None
    assert statistics.reject_wrench("frame 'camera' is neither fixed ...") is not None
    assert statistics.reject_payload('payload.mass: must be >= 0, got -1.0') is None
    assert statistics.drop('missing_joint', 'missing model joints: joint3') is None
