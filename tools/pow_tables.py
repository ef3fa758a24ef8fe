#!/usr/bin/env python3
# tools/pow_tables.py: prints the tables of ut__pow_pos (src/shade/pow.h), each value the
# double nearest the exact one (mpmath at 200 bits).  Not part of the build: the output is
# pasted into pow.h, and test_pow_c and test_kernel_pow (test/unit/test_cl_ray.c) check the
# function against the C library's pow() over every table entry.
#   invc[i], logc[i]: bucket i of z in [0.75, 1.5), 128 runs of equal bit patterns
#   (z's bits minus 0.75's, shifted right by 45); c the bucket's midpoint, invc the double
#   nearest 1/c, logc the double nearest -log(invc) (so log z = logc + log1p(z invc - 1)).
#   exp2t[j] = 2^(j/32).  Cody-Waite splits: ln 2 with 32 significant bits in its high part,
#   ln 2 / 32 with 37.
import struct
import mpmath

mpmath.mp.prec = 200


def bits(d):
    return struct.unpack('<Q', struct.pack('<d', d))[0]


def from_bits(b):
    return struct.unpack('<d', struct.pack('<Q', b))[0]


def split(v, zero_bits):
    hi = from_bits(bits(float(v)) & ~((1 << zero_bits) - 1))
    return hi, float(v - mpmath.mpf(hi))


def table(name, vals):
    out = '__constant double %s[%d] = {\n' % (name, len(vals))
    for i in range(0, len(vals), 3):
        out += '    ' + ', '.join(float.hex(v) for v in vals[i:i + 3]) + ',\n'
    return out + '};\n'


OFF = bits(0.75)
invc, logc = [], []
for i in range(128):
    c = (mpmath.mpf(from_bits(OFF + (i << 45))) + mpmath.mpf(from_bits(OFF + ((i + 1) << 45)))) / 2
    ic = float(1 / c)
    invc.append(ic)
    logc.append(float(-mpmath.log(mpmath.mpf(ic))))
exp2t = [float(mpmath.mpf(2) ** (mpmath.mpf(j) / 32)) for j in range(32)]
ln2 = mpmath.log(2)
print(table('pow_invc', invc) + table('pow_logc', logc) + table('pow_exp2t', exp2t))
print('#define POW_LN2_HI %s\n#define POW_LN2_LO %s' % tuple(float.hex(v) for v in split(ln2, 21)))
print('#define POW_L32_HI %s\n#define POW_L32_LO %s' % tuple(float.hex(v) for v in split(ln2 / 32, 16)))
print('#define POW_INV_L32 %s' % float.hex(float(32 / ln2)))
