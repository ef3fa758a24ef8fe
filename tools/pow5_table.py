#!/usr/bin/env python3
# tools/pow5_table.py: prints src/io/pow5.h, the 128-bit powers of five of the Eisel-Lemire
# number parser (src/io/lex.c): for q in [-342, 308], 5^q scaled by a power of two into
# [2^127, 2^128) and truncated (q >= 0), or 2^b / 5^-q + 1 so scaled (q < 0), as two 64-bit
# words (Lemire, "Number Parsing at a Gigabyte per Second", 2021, and fast_float's table).
# Not part of the build: its output is the header; test_io_numbers checks the parser
# against strtod.
LO, HI = -342, 308


def entry(q):
    if q >= 0:
        p = 5 ** q
        while p < (1 << 127):
            p *= 2
        while p >= (1 << 128):
            p //= 2
        return p
    p = 5 ** -q
    z = 0
    while (1 << z) < p:
        z += 1
    b = z + 127 if q >= -27 else 2 * z + 2 * 64
    c = 2 ** b // p + 1
    while c >= (1 << 128):
        c //= 2
    return c


print("/* src/io/pow5.h: made by tools/pow5_table.py (do not edit): for q in [%d, %d], "
      "5^q as a" % (LO, HI))
print(" * 128-bit fraction in [2^127, 2^128), high word then low word, for the Eisel-Lemire"
      " path */")
print("#define UT__POW5_MIN (%d)" % LO)
print("#define UT__POW5_MAX %d" % HI)
print("static const uint64_t ut__pow5_128[%d] = {" % (2 * (HI - LO + 1)))
vals = []
for q in range(LO, HI + 1):
    c = entry(q)
    vals += [c >> 64, c & ((1 << 64) - 1)]
for i in range(0, len(vals), 4):
    print("    " + ", ".join("0x%016xu" % v for v in vals[i:i + 4]) + ",")
print("};")
