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
Draw doc/layout.svg: the package's subpackages, their modules and which imports which.

The picture is computed from the source (every ``import`` and ``from ... import`` of every
module, read with :mod:`ast`), so it cannot drift from the tree: ``test_layout_picture``
regenerates it and compares. Run ``python scripts/draw_layout.py [OUTPUT]`` after adding,
moving or removing a module.
"""

import ast
from pathlib import Path
import sys
from xml.sax.saxutils import escape

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / 'inverse_dynamics'
OUTPUT = ROOT / 'doc' / 'layout.svg'
# Rows from the top (what users run) to the bottom (what everything rests on).
ROWS = (('tools', 'testing'), ('node', 'offline'), ('robot_files', 'plant'), ('mathematics',))
ROS_PARTS = ('node', 'testing')
NOTES = {
    'tools': 'console tools: argparse shells',
    'testing': 'the test harness (rclpy)',
    'node': 'the ROS 2 node (rclpy in the node modules only)',
    'offline': 'recordings, profiles, identification',
    'plant': 'the physics plant (MuJoCo)',
    'robot_files': 'robot parameter YAML, URDF',
    'mathematics': 'model, dynamics, kinematics, regressor',
}
BOX_WIDTH, LINE, GAP_X, GAP_Y, MARGIN = 330, 17, 24, 24, 20


def parts():
    """Return {part: [module names]}: subpackages and the top-level harness."""
    found = {}
    for path in sorted(PACKAGE.rglob('*.py')):
        relative = path.relative_to(PACKAGE)
        if len(relative.parts) == 1:
            if relative.stem != '__init__':
                found[relative.stem] = [relative.name]
            continue
        if relative.stem != '__init__':
            found.setdefault(relative.parts[0], []).append(relative.name)
    return found


def imports_between_parts():
    """Return the set of (importer, imported) parts, from every module's import statements."""
    edges = set()
    for path in PACKAGE.rglob('*.py'):
        relative = path.relative_to(PACKAGE)
        if relative == Path('__init__.py'):
            continue  # the public API re-exports every part
        source = relative.parts[0] if len(relative.parts) > 1 else relative.stem
        for node in ast.walk(ast.parse(path.read_text())):
            names = []
            if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                names = [node.module] + [f'{node.module}.{alias.name}' for alias in node.names]
            elif isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            for name in names:
                pieces = name.split('.')
                if pieces[0] == 'inverse_dynamics' and len(pieces) > 1:
                    target = pieces[1]
                    if target != source and ((PACKAGE / target).is_dir()
                                             or (PACKAGE / f'{target}.py').is_file()):
                        edges.add((source, target))
    return edges


def draw() -> str:
    """Return the SVG text."""
    modules = parts()
    imports = {}
    for source, target in imports_between_parts():
        imports.setdefault(source, []).append(target)
    rows = [[part for part in row if part in modules] for row in ROWS]
    placed = {part for row in rows for part in row}
    extra = sorted(set(modules) - placed)
    if extra:
        rows.insert(1, extra)
    boxes = {}
    y = MARGIN + 2 * LINE + 10
    columns = max(len(row) for row in rows)
    width = 2 * MARGIN + columns * BOX_WIDTH + (columns - 1) * GAP_X
    for row in rows:
        height = max(LINE * (len(modules[part]) + 4) + 6 for part in row)
        x = MARGIN
        for part in row:
            boxes[part] = (x, y, BOX_WIDTH, height)
            x += BOX_WIDTH + GAP_X
        y += height + GAP_Y
    height = y - GAP_Y + MARGIN
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
           f'viewBox="0 0 {width} {height}" font-family="DejaVu Sans, Helvetica, Arial, '
           'sans-serif" font-size="12">',
           '  <title>inverse_dynamics: the subpackages and what they import</title>',
           f'  <rect width="{width}" height="{height}" fill="#ffffff"/>',
           f'  <text x="{MARGIN}" y="{MARGIN + 4}" font-size="14" font-weight="bold">'
           'inverse_dynamics/: a folder per role, each importing only the parts below it '
           '(robot_files also reads the names of the node options)</text>',
           f'  <text x="{MARGIN}" y="{MARGIN + LINE + 6}" fill="#555">The shaded parts import '
           'ROS; __init__.py (the public API) re-exports the others. Drawn from the source by '
           'scripts/draw_layout.py.</text>']
    for part, (x, y, w, h) in boxes.items():
        fill = '#fde9d9' if part in ROS_PARTS else '#e8f0fb'
        title = f'{part}/' if (PACKAGE / part).is_dir() else f'{part}.py'
        lines = [f'<tspan fill="#555">{escape(NOTES.get(part, ""))}</tspan>']
        if (PACKAGE / part).is_dir():
            lines += [f'<tspan font-family="DejaVu Sans Mono, monospace">{escape(name)}'
                      '</tspan>' for name in modules[part]]
        used = ', '.join(sorted(imports.get(part, ()))) or 'no other part'
        lines.append(f'<tspan font-style="italic" fill="#1f4e96">imports: {escape(used)}'
                     '</tspan>')
        out.append(f'  <rect x="{x}" y="{y}" width="{w}" height="{h}" rx="6" fill="{fill}" '
                   'stroke="#333"/>')
        out.append(f'  <text x="{x + 10}" y="{y + LINE}" font-weight="bold" font-size="13">'
                   f'{escape(title)}</text>')
        for number, line in enumerate(lines):
            indent = 18 if 0 < number < len(lines) - 1 else 10
            out.append(f'  <text x="{x + indent}" y="{y + LINE * (number + 2) + 2}">{line}'
                       '</text>')
    out.append('</svg>')
    return '\n'.join(out) + '\n'


def main(argv=None) -> int:
    """Write the picture to the path given, or to doc/layout.svg."""
    argv = sys.argv[1:] if argv is None else argv
    output = Path(argv[0]) if argv else OUTPUT
    output.write_text(draw())
    print(f'wrote {output}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
