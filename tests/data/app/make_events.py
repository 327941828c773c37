#!/usr/bin/env python3
"""Writes the review app's replay flows (events files, README "Events file") from the sketch scenarios' strokes
(tests/data/sketch, made with a hand's drift and wobble) and a circle drawn the same way. Run from the repository
root:
    python3 tests/data/app/make_events.py
The files are committed; this script says how they were made."""
import json, math, random, sys

sys.path.insert(0, 'tests/data/sketch')
from make_strokes import hand  # noqa: E402

SAMPLE_MS = 5.0     # a tablet's report interval (200 Hz): every report is an event
PAUSE_MS = 400.0    # between actions, as a person pauses


class Flow:
    def __init__(self):
        self.t = 0.0
        self.lines = []

    def add(self, **e):
        e = {'t_ms': round(self.t, 2), **e}
        self.lines.append(json.dumps(e))

    def wait(self, ms=PAUSE_MS):
        self.t += ms

    def stroke(self, points):
        """points: [[x, y, t_ms, ...]] on the plane: hover to the start, tip down, every sample, tip up."""
        x0, y0 = points[0][0], points[0][1]
        self.add(type='pen', u_mm=x0, v_mm=y0, tip=False, pressure=0.0)
        self.wait(30)
        t0 = points[0][2]
        start = self.t
        for i, p in enumerate(points):
            self.t = max(self.t, start + (p[2] - t0))
            pressure = round(0.35 + 0.5 * math.sin(math.pi * (i + 0.5) / len(points)), 3)
            self.add(type='pen', u_mm=p[0], v_mm=p[1], tip=True, pressure=pressure)
        self.wait(SAMPLE_MS)
        self.add(type='pen', u_mm=points[-1][0], v_mm=points[-1][1], tip=False, pressure=0.0)
        self.wait()

    def click(self, button):
        """A barrel-button click with the pen hovering where it is."""
        self.add(type='pen', **self.hover, tip=False, **{button: True})
        self.wait(80)
        self.add(type='pen', **self.hover, tip=False)
        self.wait()

    def command(self, name, value=None):
        self.add(type='command', name=name, **({} if value is None else {'value': value}))
        self.wait()

    def shot(self, name):
        self.add(type='shot', name=name)
        self.wait(20)

    def write(self, path, header):
        with open(path, 'w') as f:
            f.write('\n'.join(['# ' + h for h in header] + self.lines) + '\n')


def strokes_of(name):
    return json.load(open('tests/data/sketch/%s.json' % name))['strokes']


def fig9():
    """Fig. 9: offsets of the hood's boundaries joined by two connections; the first offset typed as 15 mm in the
    ImGui field (a tap on the field's shortcut E, then text and Enter); barrel clicks cycle the readings."""
    f = Flow()
    s = strokes_of('hood_loop')
    f.stroke(s[0]['points'])
    f.hover = {'u_mm': s[0]['points'][-1][0], 'v_mm': s[0]['points'][-1][1]}
    f.shot('fig9_stroke0')
    f.click('barrel1')
    f.shot('fig9_stroke0_next')
    f.click('barrel2')
    f.add(type='key', key='E')  # the offset field's shortcut (as a tap on the field)
    f.wait(50)
    f.add(type='text', text='15')
    f.wait(50)
    f.add(type='key', key='Enter')
    f.wait()
    f.shot('fig9_offset15')
    for k in (1, 2, 3):
        f.stroke(s[k]['points'])
    f.command('accept')
    f.shot('fig9_closed')
    f.command('cut')
    f.command('move_out', 40.0)
    f.wait(600)  # the move-out animation (400 mm/s) has ended
    f.shot('fig9_moved_out')
    f.command('orbit')
    f.shot('fig9_orbit')
    f.write('tests/data/app/fig9_hood.jsonl',
            ['Fig. 9 flow on the bundled panel (made by make_events.py from tests/data/sketch/hood_loop.json)'])


def fig11():
    """Fig. 11: a circle drawn on a flat face of the panel becomes a circle and cuts an air vent."""
    rng = random.Random(11)
    cx, cy, r = 420.0, 215.0, 45.0
    n = int(2 * math.pi * r * 1.08)
    circle = [(cx + r * math.cos(2 * math.pi * i / n), cy + r * math.sin(2 * math.pi * i / n)) for i in range(n + 1)]
    f = Flow()
    f.stroke(hand(circle, rng))
    f.shot('fig11_circle')
    f.command('cut')
    f.command('move_out', 25.0)
    f.wait(600)
    f.shot('fig11_vent')
    f.write('tests/data/app/fig11_vent.jsonl',
            ['Fig. 11: an air vent from a circle on a flat face (made by make_events.py)'])


def undo_redo():
    """The Fig. 9 loop cut and moved out, then three undos (move-out, cut, the last stroke) and three redos."""
    f = Flow()
    s = strokes_of('hood_loop')
    for k in range(4):
        f.stroke(s[k]['points'])
    f.command('cut')
    f.command('move_out', 30.0)
    f.shot('undo_before')
    f.add(type='key', key='Z', mods=['ctrl'])
    f.wait()
    f.command('undo')
    f.command('undo')
    f.wait(600)
    f.shot('undo_after_three')
    f.command('redo')
    f.add(type='key', key='Y', mods=['ctrl'])
    f.wait()
    f.command('redo')
    f.wait(600)
    f.shot('undo_redone')
    f.write('tests/data/app/undo_redo.jsonl',
            ['Undo and redo across a cut (made by make_events.py from tests/data/sketch/hood_loop.json)'])


def open_loop():
    """Two of the Fig. 9 strokes accepted: the loop does not close, its free ends are marked."""
    f = Flow()
    s = strokes_of('hood_loop')
    for k in (0, 1):
        f.stroke(s[k]['points'])
    f.command('accept')
    f.shot('open_loop')
    f.write('tests/data/app/open_loop.jsonl',
            ['Two strokes that do not close a loop (made by make_events.py from tests/data/sketch/hood_loop.json)'])


if __name__ == '__main__':
    open_loop()
    fig9()
    fig11()
    undo_redo()
