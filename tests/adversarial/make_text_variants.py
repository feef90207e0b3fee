# Regenerates the hand-made text variants of the adversarial corpus (valid inputs that
# must be accepted, and their broken twins). Run from tests/adversarial/:
#   python3 make_text_variants.py
import math, random

lines = open('files/35_81.amc').read().split('\n')
# The first 60 frames of 35_81 (header: 3 lines, 30 lines per frame).
short = lines[:3 + 60 * 30]
text = '\n'.join(short) + '\n'
open('files/35_94_bom.amc', 'w', newline='').write('\ufeff' + text)
open('files/35_95_cr.amc', 'w', newline='').write(text.replace('\n', '\r'))
# Frame 30 missing (frames 29 then 31): refused, naming the line and the gap.
frames = [short[3 + 30 * k: 3 + 30 * (k + 1)] for k in range(60)]
gap = short[:3] + [l for k, f in enumerate(frames) if k != 29 for l in f]
open('files/35_96_gap.amc', 'w').write('\n'.join(gap) + '\n')

# A second-order system with an input, 400 rows: y(t) = 1.5 y(t-1) - 0.7 y(t-2) + u(t-1) + e.
random.seed(1)
u = [random.gauss(0, 1) for _ in range(400)]
y = [0.0, 0.0]
for t in range(2, 400):
    y.append(1.5 * y[t - 1] - 0.7 * y[t - 2] + u[t - 1] + 0.05 * random.gauss(0, 1))
rows = ['%.7E %.7E' % (a, b) for a, b in zip(u, y)]
open('files/sysid_dexp.dat', 'w').write('\n'.join(r.replace('E', 'D') for r in rows) + '\n')
open('files/sysid_header.dat', 'w').write('u y\n' + '\n'.join(rows) + '\n')
open('files/sysid_bom.dat', 'w', newline='').write('\ufeff' + '\n'.join(rows) + '\n')

# ASF variants of the shipped skeleton: limits written (max min) are the same interval
# (accepted); a length dof "l" and a translation on a bone are refused with the reason.
asf = open('../../data/cmu/35.asf').read()
open('files/35_reversed_limits.asf', 'w').write(
    asf.replace('limits (-160.0 20.0)', 'limits (20.0 -160.0)', 1)
       .replace('limits (-10.0 170.0)', 'limits (170.0 -10.0)', 1))
open('files/35_dof_l.asf', 'w').write(asf.replace('dof rx\n    limits (-10.0 170.0)',
                                                  'dof rx l\n    limits (-10.0 170.0)\n'
                                                  '           (0 10)', 1))
open('files/35_dof_tx.asf', 'w').write(asf.replace('dof rx\n    limits (-10.0 170.0)',
                                                   'dof rx tx\n    limits (-10.0 170.0)\n'
                                                   '           (-1 1)', 1))
# A chain of 1001 bones: above the 1000-bone bound.
chain = [':version 1.10', ':name chain', ':units', '  mass 1.0', '  length 1.0', '  angle deg',
         ':root', '   order TX TY TZ RX RY RZ', '   axis XYZ', '   position 0 0 0',
         '   orientation 0 0 0', ':bonedata']
for k in range(1001):
    chain += ['  begin', '     id %d' % (k + 1), '     name b%d' % k,
              '     direction 0 1 0', '     length 1', '     axis 0 0 0 XYZ', '     dof rx',
              '  end']
chain += [':hierarchy', '  begin', '    root b0'] + \
         ['    b%d b%d' % (k, k + 1) for k in range(1000)] + ['  end']
open('files/chain_1001.asf', 'w').write('\n'.join(chain) + '\n')

# Flagfiles: one that names itself (followed at most 100 times), one with a line that
# is not a flag.
open('files/self.flags', 'w').write('--steps=3\n--flagfile=self.flags\n')
open('files/bad_line.flags', 'w').write('# a comment\n--steps=3\nsteps=4\n')
open('files/good.flags', 'w').write('# walker\r\n--steps=3\r\n\r\n--csv_out=f.csv\r\n')
