#!/usr/bin/env python3
"""An independent BVH reader for the tests (no numpy, no project code).

  python3 bvh_check.py FILE.bvh JOINT FRAME

Parses HIERARCHY and MOTION as the BVH format describes them (channels in the listed
order, rotations in degrees applied left to right, a position channel replacing that
component of the joint's OFFSET), checks that every frame line has one value per
channel, and prints one JSON object: frames, frame_time, joints (names, file order),
channels, and the global position of JOINT at FRAME (0-based) by its own forward
kinematics. Exit code 1 with a message on a malformed file.
"""
import json
import math
import sys


def fail(message):
    print(message, file=sys.stderr)
    sys.exit(1)


def rotation(axis, degrees):
    c, s = math.cos(math.radians(degrees)), math.sin(math.radians(degrees))
    if axis == 'X':
        return [[1, 0, 0], [0, c, -s], [0, s, c]]
    if axis == 'Y':
        return [[c, 0, s], [0, 1, 0], [-s, 0, c]]
    return [[c, -s, 0], [s, c, 0], [0, 0, 1]]


def multiply(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def apply(m, v):
    return [sum(m[i][k] * v[k] for k in range(3)) for i in range(3)]


def main():
    path, wanted, frame = sys.argv[1], sys.argv[2], int(sys.argv[3])
    with open(path) as f:
        text = f.read()
    if 'MOTION' not in text:
        fail(path + ': no MOTION section')
    head, motion = text.split('MOTION', 1)
    tokens = head.split()
    if tokens[:1] != ['HIERARCHY']:
        fail(path + ': does not start with HIERARCHY')
    joints = []  # (name, parent, offset, channels)
    stack = []
    i = 1
    while i < len(tokens):
        t = tokens[i]
        if t in ('ROOT', 'JOINT'):
            name = tokens[i + 1]
            if tokens[i + 2] != '{' or tokens[i + 3] != 'OFFSET':
                fail(path + ': joint ' + name + ' lacks { OFFSET')
            offset = [float(x) for x in tokens[i + 4:i + 7]]
            if tokens[i + 7] != 'CHANNELS':
                fail(path + ': joint ' + name + ' lacks CHANNELS')
            n = int(tokens[i + 8])
            channels = tokens[i + 9:i + 9 + n]
            joints.append((name, stack[-1] if stack else -1, offset, channels))
            stack.append(len(joints) - 1)
            i += 9 + n
        elif t == 'End':
            if tokens[i + 1:i + 4] != ['Site', '{', 'OFFSET'] or tokens[i + 7] != '}':
                fail(path + ': malformed End Site')
            i += 8
        elif t == '}':
            stack.pop()
            i += 1
        else:
            fail(path + ': unexpected token ' + t)
    if stack:
        fail(path + ': unbalanced braces')
    lines = [l for l in motion.strip().split('\n') if l.strip()]
    if not lines[0].startswith('Frames:') or not lines[1].startswith('Frame Time:'):
        fail(path + ': expected Frames: and Frame Time:')
    frames = int(lines[0].split()[1])
    frame_time = float(lines[1].split()[2])
    total = sum(len(j[3]) for j in joints)
    values = []
    for line in lines[2:]:
        row = [float(x) for x in line.split()]
        if len(row) != total:
            fail(path + ': a frame has %d values, expected %d' % (len(row), total))
        values.append(row)
    if len(values) != frames:
        fail(path + ': %d frame lines, Frames: says %d' % (len(values), frames))
    positions, rotations = [], []
    row, c = values[frame], 0
    for name, parent, offset, channels in joints:
        local = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
        translation = list(offset)
        for channel in channels:
            v = row[c]
            c += 1
            axis = channel[0].upper()
            if channel.lower().endswith('position'):
                translation['XYZ'.index(axis)] = v
            else:
                local = multiply(local, rotation(axis, v))
        if parent < 0:
            positions.append(translation)
            rotations.append(local)
        else:
            moved = apply(rotations[parent], translation)
            positions.append([positions[parent][k] + moved[k] for k in range(3)])
            rotations.append(multiply(rotations[parent], local))
    names = [j[0] for j in joints]
    if wanted not in names:
        fail(path + ': no joint ' + wanted)
    print(json.dumps({'frames': frames, 'frame_time': frame_time, 'joints': names,
                      'channels': total, 'position': positions[names.index(wanted)]}))


if __name__ == '__main__':
    main()
