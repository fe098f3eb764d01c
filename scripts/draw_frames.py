#!/usr/bin/env python3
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
Draw the seed arm's frames and offsets: which robot-file key is which length, and the axes.

Left, the arm seen from the side (the base x-z plane) at q = 0: every joint frame's origin at
its ``origin_xyz`` in the previous joint's frame, each link's centre of mass at its ``com`` in
its joint's frame, the joint axes, and the document's symbols (a1, d1, a2, b1, b2, b4z, b5z,
b6z) next to the keys that hold them. Right, the view along the joint axes (base z) at
q1 = 40 deg, q2 = 50 deg, with the angles and the gravity of the shipped file. Every position
comes from config/seed_robot.yaml through the package's forward kinematics; the figure is
drawn with matplotlib's Agg backend (no display).

Run: ``python scripts/draw_frames.py OUTPUT.png`` (doc/frames.png is its output).
"""

import argparse
import math
from pathlib import Path
import sys

from inverse_dynamics import forward_kinematics, load_model
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
ROBOT = ROOT / 'config' / 'seed_robot.yaml'
DPI = 100
SIZE = (11.0, 10.6)  # [in]
MINUS = '\N{MINUS SIGN}'
TOP_VIEW_Q = (math.radians(20.0), math.radians(60.0), 0.0, 0.0, 0.0, 0.0)
X_COLOUR, Y_COLOUR, Z_COLOUR = '#d62728', '#2ca02c', '#1f77b4'
AXIS_COLOUR, LINK_COLOUR, COM_COLOUR = '#9467bd', '#7f7f7f', '#000000'
GRAVITY_COLOUR, DIMENSION_COLOUR = '#8c564b', '#444444'


def symbols(model):
    """
    Return the seed document's symbols for the keys that hold them, with their values.

    :param model: the seed robot.
    :return: ``{(joint, key): (symbolic vector, value)}``, each value read from the model.
    :raises ValueError: if the file no longer has the document's layout (a symbol's place
        holds something else).
    """
    joints = {joint.name: joint for joint in model.joints}
    values = {'a1': joints['joint2'].origin_xyz[0], 'd1': joints['joint2'].origin_xyz[2],
              'a2': joints['joint3'].origin_xyz[0], 'b1': joints['joint1'].com[2],
              'b2': joints['joint2'].com[0], 'b4z': -joints['joint5'].origin_xyz[2],
              'b5z': -joints['joint6'].origin_xyz[2], 'b6z': -joints['joint6'].com[2]}
    layout = {
        ('joint1', 'origin_xyz'): '0, 0, 0', ('joint2', 'origin_xyz'): 'a1, 0, d1',
        ('joint3', 'origin_xyz'): 'a2, 0, 0', ('joint4', 'origin_xyz'): '0, 0, 0',
        ('joint5', 'origin_xyz'): '0, 0, -b4z', ('joint6', 'origin_xyz'): '0, 0, -b5z',
        ('joint1', 'com'): '0, 0, b1', ('joint2', 'com'): 'b2, 0, 0',
        ('joint3', 'com'): '0, 0, 0', ('joint4', 'com'): '0, 0, -b4z',
        ('joint5', 'com'): '0, 0, -b5z', ('joint6', 'com'): '0, 0, -b6z',
    }
    found = {}
    for (name, key), text in layout.items():
        expected = [(-1.0 if item.startswith('-') else 1.0) * values.get(item.lstrip('-'), 0.0)
                    for item in text.split(', ')]
        actual = getattr(joints[name], key)
        if not np.allclose(actual, expected, rtol=0, atol=1e-12):
            raise ValueError(f'{model.source}: {name}.{key}: the drawing expects [{text}] = '
                             f'{expected}, got {actual.tolist()}')
        found[(name, key)] = ('[' + text.replace('-', MINUS) + ']', actual)
    return found, values


def _number(value: float) -> str:
    return f'{value:g}'.replace('-', MINUS)


def _vector(values) -> str:
    return '[' + ', '.join(_number(float(value)) for value in values) + ']'


def _arrow(axes, start, direction, colour, width=1.5):
    axes.annotate('', xy=(start[0] + direction[0], start[1] + direction[1]),
                  xytext=(start[0], start[1]),
                  arrowprops={'arrowstyle': '-|>', 'color': colour, 'lw': width,
                              'shrinkA': 0, 'shrinkB': 0, 'mutation_scale': 12})


def _label(axes, text, point, place, colour='black'):
    axes.annotate(text, xy=point, xytext=place, fontsize=10, color=colour, va='center',
                  ha='left' if place[0] >= point[0] else 'right',
                  arrowprops={'arrowstyle': '-', 'color': '#bbbbbb', 'lw': 0.8,
                              'shrinkA': 3, 'shrinkB': 4})


def _dimension(axes, start, end, text, offset):
    """Draw a dimension line from start to end, shifted by offset, labelled with text."""
    start, end, offset = (np.asarray(value, dtype=float) for value in (start, end, offset))
    a, b = start + offset, end + offset
    axes.annotate('', xy=b, xytext=a, arrowprops={'arrowstyle': '<|-|>', 'color':
                                                  DIMENSION_COLOUR, 'lw': 0.9, 'shrinkA': 0,
                                                  'shrinkB': 0, 'mutation_scale': 7})
    for point, moved in ((start, a), (end, b)):
        axes.plot(*zip(point, moved), color='#aaaaaa', lw=0.6, ls=':')
    middle = (a + b) / 2
    if abs(b[1] - a[1]) > abs(b[0] - a[0]):  # vertical: the text to the left of the line
        axes.text(middle[0] - 0.012, middle[1], text, fontsize=10, color=DIMENSION_COLOUR,
                  ha='right', va='center')
    else:
        axes.text(middle[0], middle[1] + 0.015, text, fontsize=10, color=DIMENSION_COLOUR,
                  ha='center', va='bottom')


def _triad(axes, corner, labels, colours):
    """Draw a small key of the view's two base axes at ``corner``."""
    for direction, label, colour in zip(((0.07, 0.0), (0.0, 0.07)), labels, colours):
        _arrow(axes, corner, direction, colour, 1.2)
        axes.text(corner[0] + 1.25 * direction[0], corner[1] + 1.25 * direction[1], label,
                  color=colour, fontsize=10, ha='center', va='center')


def _side_view(axes, model):
    """Draw the base x-z view at q = 0."""
    kinematics = forward_kinematics(model, np.zeros(model.dof))
    origins = kinematics.origins[:, [0, 2]]
    centres = kinematics.centres_of_mass[:, [0, 2]]
    keys, value = symbols(model)
    # Each origin_xyz drawn as its x and z legs from the previous joint's origin.
    previous = np.zeros(2)
    for origin in origins:
        corner = np.array([previous[0], origin[1]])
        axes.plot(*zip(previous, corner, origin), color=LINK_COLOUR, lw=5, alpha=0.3,
                  solid_capstyle='round')
        previous = origin
    axes.plot(*zip(origins[-1], centres[-1]), color=LINK_COLOUR, lw=5, alpha=0.3,
              solid_capstyle='round')
    for index, (origin, axis) in enumerate(zip(origins, kinematics.axes[:, [0, 2]])):
        # joint3's axis beside the wrist's, which start at the same point or on its path
        beside = (0.03, 0.0) if model.joints[index].is_prismatic else (0.0, 0.0)
        _arrow(axes, origin + beside, axis * 0.1, AXIS_COLOUR, 2.2)
    for origin in origins:
        axes.plot(*origin, 'o', color='white', mec=AXIS_COLOUR, mew=1.6, ms=8, zorder=5)
    for centre in centres:
        axes.plot(*centre, 'o', color=COM_COLOUR, ms=5.5, zorder=6)
    # The lengths: the document's symbols, the values of the file.
    o1, o2, o3 = origins[:3]
    elbow = (o1[0], o2[1])
    for start, end, name, offset in (
            (o1, elbow, 'd1', (-0.06, 0.0)), (elbow, o2, 'a1', (0.0, 0.13)),
            (o2, o3, 'a2', (0.0, 0.13)), (o1, (o1[0], centres[0][1]), 'b1', (-0.2, 0.0)),
            (o2, centres[1], 'b2', (0.0, -0.075)), (origins[3], origins[4], 'b4z', (-0.06, 0.0)),
            (origins[4], origins[5], 'b5z', (-0.06, 0.0)),
            (origins[5], centres[5], 'b6z', (-0.06, 0.0))):
        _dimension(axes, start, end, f'{name} = {_number(value[name])}', offset)

    def key(name, item):
        return f'{name}.{item} = {keys[(name, item)][0]}'

    left, right = -0.3, 0.63
    _label(axes, key('joint1', 'origin_xyz') + '\n(in the base frame)', o1, (left, 0.1))
    _label(axes, key('joint1', 'com'), centres[0], (left, 0.45))
    _label(axes, key('joint2', 'origin_xyz') + "  (in joint1's frame)", o2, (-0.05, 0.95))
    _label(axes, key('joint2', 'com'), centres[1], (0.16, 0.86))
    _label(axes, key('joint3', 'origin_xyz') + "  (in joint2's frame)", o3, (right, 0.84))
    _label(axes, f'joint3.axis = {_vector(model.joints[2].axis)}: prismatic,\nq3 > 0 moves '
           'the wrist down', o3 + (0.03, -0.07), (right, 0.72), AXIS_COLOUR)
    _label(axes, key('joint4', 'origin_xyz') + ',  ' + key('joint3', 'com'), o3 + (0.01, 0.0),
           (right, 0.61))
    _label(axes, key('joint5', 'origin_xyz') + ',  ' + key('joint4', 'com'), origins[4],
           (right, 0.5))
    _label(axes, key('joint6', 'origin_xyz') + ',  ' + key('joint5', 'com'), origins[5],
           (right, 0.4))
    _label(axes, key('joint6', 'com'), centres[5], (right, 0.3))
    axes.text(right, 0.14, 'joint1, joint2, joint4, joint5, joint6: axis = [0, 0, 1],\n'
              'revolute about z (right-handed: q > 0 turns x towards y)', fontsize=10,
              color=AXIS_COLOUR, va='center')
    axes.text(o1[0] + 0.02, o1[1] - 0.035, "base frame = joint1's frame at q = 0", fontsize=10,
              va='top')
    _triad(axes, (-0.72, -0.1), ('x', 'z'), (X_COLOUR, Z_COLOUR))
    axes.set_title(f"Side view (base x{MINUS}z), q = 0: joint i's origin_xyz is in joint "
                   f"i{MINUS}1's frame, its com in its own frame", fontsize=11)
    axes.set_xlim(-0.78, 1.55)
    axes.set_ylim(-0.16, 1.02)


def _top_view(axes, model):
    """Draw the view along base z at TOP_VIEW_Q, with the angles and gravity."""
    q = np.array(TOP_VIEW_Q)
    kinematics = forward_kinematics(model, q)
    origins = kinematics.origins[:, :2]
    centres = kinematics.centres_of_mass[:, :2]
    axes.plot(*zip(*origins[:3]), color=LINK_COLOUR, lw=5, alpha=0.3, solid_capstyle='round')
    for index in (0, 1):  # frame i's x axis, turned by q1 .. qi
        direction = kinematics.rotations[index][:2, 0]
        _arrow(axes, origins[index], direction * 0.09, X_COLOUR, 1.4)
        tip = origins[index] + direction * 0.09 + (-0.03, 0.02)
        axes.text(*tip, f'x{chr(0x2081 + index)}', color=X_COLOUR, fontsize=10, ha='center',
                  va='center')
    for origin in origins[:3]:
        axes.plot(*origin, 'o', color='white', mec=AXIS_COLOUR, mew=1.6, ms=8, zorder=5)
    for centre in centres[1:2]:
        axes.plot(*centre, 'o', color=COM_COLOUR, ms=5.5, zorder=6)
    axes.plot([0.0, 0.34], [0.0, 0.0], color='#aaaaaa', lw=0.8, ls='--')
    axes.plot(*zip(origins[1], origins[1] + 0.2 * kinematics.rotations[0][:2, 0]),
              color='#aaaaaa', lw=0.8, ls='--')
    # q1 from the base x axis; q2 from joint1's x axis (the direction of a1).
    for centre, start, angle, name, radius in ((origins[0], 0.0, q[0], 'q1', 0.29),
                                               (origins[1], q[0], q[1], 'q2', 0.13)):
        steps = np.linspace(start, start + angle, 30)
        axes.plot(centre[0] + radius * np.cos(steps), centre[1] + radius * np.sin(steps),
                  color=DIMENSION_COLOUR, lw=0.9)
        middle = start + angle / 2
        axes.text(centre[0] + (radius + 0.03) * math.cos(middle),
                  centre[1] + (radius + 0.03) * math.sin(middle),
                  f'{name} = {math.degrees(angle):.0f}\N{DEGREE SIGN}', fontsize=10,
                  ha='left', va='center')
    gravity = model.gravity[:2] / np.linalg.norm(model.gravity)
    _arrow(axes, (0.52, 0.34), gravity * 0.16, GRAVITY_COLOUR, 2.0)
    axes.text(0.55, 0.26, f'gravity = {_vector(model.gravity)} m/s\N{SUPERSCRIPT TWO}\n(as '
              'the document prints it:\nthe arm lies on its side,\nso q3 carries no weight)',
              fontsize=10, color=GRAVITY_COLOUR, va='center')
    axes.text(origins[2][0] + 0.03, origins[2][1] + 0.02, 'joint3 .. joint6\n(the wrist, '
              'below)', fontsize=10, va='bottom')
    axes.text(origins[1][0] + 0.01, origins[1][1] - 0.04, 'joint2', fontsize=10, va='top')
    axes.text(origins[0][0] - 0.02, origins[0][1] - 0.03, 'joint1', fontsize=10, ha='right',
              va='top')
    _triad(axes, (-0.3, -0.16), ('x', 'y'), (X_COLOUR, Y_COLOUR))
    axes.set_title(f'Along the joint axes (base z), q1 = {math.degrees(q[0]):.0f}'
                   f'\N{DEGREE SIGN}, q2 = {math.degrees(q[1]):.0f}\N{DEGREE SIGN}', fontsize=11)
    axes.set_xlim(-0.36, 1.05)
    axes.set_ylim(-0.22, 0.62)


def draw(output: Path):
    """Draw the figure of config/seed_robot.yaml into ``output`` (the suffix picks the format)."""
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    model = load_model(ROBOT)
    figure = Figure(figsize=SIZE, dpi=DPI)
    grid = figure.add_gridspec(2, 2, height_ratios=[1.3, 1.0], width_ratios=[1.55, 1.0])
    side = figure.add_subplot(grid[0, :])
    top = figure.add_subplot(grid[1, 0])
    key = figure.add_subplot(grid[1, 1])
    _side_view(side, model)
    _top_view(top, model)
    for axes in (side, top):
        axes.set_aspect('equal')
        axes.set_xticks([])
        axes.set_yticks([])
        for spine in axes.spines.values():
            spine.set_color('#dddddd')
    key.axis('off')
    legend = [
        Line2D([], [], marker='o', color='white', mec=AXIS_COLOUR, mew=1.6, ms=8, ls='',
               label="joint frame's origin"),
        Line2D([], [], color=AXIS_COLOUR, lw=2.2, label="joint axis (axis, in the joint's "
               'frame)'),
        Line2D([], [], marker='o', color=COM_COLOUR, ms=5.5, ls='',
               label="link centre of mass (com, in its joint's frame)"),
        Line2D([], [], color=LINK_COLOUR, lw=5, alpha=0.3, label='origin_xyz offsets'),
        Line2D([], [], color=X_COLOUR, lw=1.2, label="a joint frame's x axis"),
        Line2D([], [], color=DIMENSION_COLOUR, lw=0.9, label="the document's lengths [m]"),
    ]
    key.legend(handles=legend, loc='upper left', fontsize=10, frameon=False)
    key.text(0.02, 0.3, 'Joint i carries link i: its frame is fixed to that\nlink and '
             "turns (or slides) with q_i. The link's\ncom and inertia are in that frame. "
             'b5x, b5y\nof the document are not in joint5.com (they\ndrop out of M, C and g; '
             'see the file).', fontsize=10, va='top', transform=key.transAxes)
    figure.suptitle(f'{ROBOT.relative_to(ROOT)}: frames and offsets', fontsize=13)
    figure.subplots_adjust(left=0.01, right=0.99, top=0.94, bottom=0.01, hspace=0.08,
                           wspace=0.02)
    figure.savefig(output, metadata={'Software': None})


def main(argv=None) -> int:
    """Draw the figure into the file given."""
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('output', type=Path, help='the image to write (e.g. doc/frames.png)')
    output = parser.parse_args(argv).output
    draw(output)
    print(f'wrote {output}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
