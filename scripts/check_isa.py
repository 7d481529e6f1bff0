#!/usr/bin/env python3
"""Check that an object file built for a wider instruction set keeps it to its own functions.

golden/tracer_packets_avx2.cpp switches to AVX2 with a target pragma after its shared headers,
so that no out-of-line copy of a shared inline function (which the linker may pick for every
translation unit) is built for AVX2: a processor without AVX2 would then crash in code that
never asked for it. This script disassembles the object files given (objdump) and fails if a
function whose name matches none of the --allow patterns uses an AVX register or a
VEX-encoded, BMI or POPCNT instruction.

    check_isa.py --allow Avx2Lanes --allow tracePacketAvx2 OBJECT...
"""
import argparse
import re
import subprocess
import sys

# VEX-encoded SIMD mnemonics start with 'v' (vmovaps, vaddps, vpxor, vzeroupper, ...);
# the few scalar x86 mnemonics that also do are listed so they are not mistaken for AVX.
_NOT_VEX = {"verr", "verw"}
# The bit-manipulation and population-count instructions the kernel's target adds (BMI1,
# BMI2, POPCNT, LZCNT), beyond the x86-64 baseline.
_BEYOND_BASELINE = {"andn", "bextr", "blsi", "blsmsk", "blsr", "tzcnt", "bzhi", "mulx", "pdep",
                    "pext", "rorx", "sarx", "shlx", "shrx", "popcnt", "lzcnt"}
_FUNC = re.compile(r"^[0-9a-f]+ <(.*)>:$")
_INSN = re.compile(r"^\s*[0-9a-f]+:\s+([a-z][a-z0-9]*)\b(.*)$")


def wide_functions(disassembly):
    """Names of the functions in objdump output that use AVX registers or VEX instructions."""
    found, current = set(), None
    for line in disassembly.splitlines():
        m = _FUNC.match(line)
        if m:
            current = m.group(1)
            continue
        m = _INSN.match(line)
        if not m or current is None:
            continue
        mnemonic, operands = m.group(1), m.group(2)
        if (mnemonic.startswith("v") and mnemonic not in _NOT_VEX) or "%ymm" in operands \
                or "%zmm" in operands or mnemonic in _BEYOND_BASELINE:
            found.add(current)
    return found


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("objects", nargs="+",
                    help="object files (an argument may hold several, separated by ';', as "
                         "CMake's $<TARGET_OBJECTS> gives them)")
    ap.add_argument("--allow", action="append", default=[],
                    help="a substring of the names of the functions meant to use the wider set")
    ap.add_argument("--only", default="",
                    help="check only the objects whose path contains this (others are skipped)")
    args = ap.parse_args(argv)
    objects = [o for arg in args.objects for o in arg.split(";") if o and args.only in o]
    if not objects:
        print(f"check_isa: no object file matches {args.only!r}", file=sys.stderr)
        return 2
    bad = []
    allowed_seen = 0
    for obj in objects:
        out = subprocess.run(["objdump", "-d", "--no-show-raw-insn", "-C", obj],
                             capture_output=True, text=True, check=True).stdout
        for name in sorted(wide_functions(out)):
            if any(a in name for a in args.allow):
                allowed_seen += 1
            else:
                bad.append((obj, name))
    for obj, name in bad:
        print(f"{obj}: {name} uses AVX, BMI or POPCNT but is not one of the kernel's own functions")
    if allowed_seen == 0:
        print("check_isa: no allowed function uses the wider set (the kernel was not built for "
              "it?)", file=sys.stderr)
        return 1
    if bad:
        return 1
    print(f"check_isa: {allowed_seen} kernel functions use the wider set, no other function does")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
