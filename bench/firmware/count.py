#!/usr/bin/env python3
"""Counts the instructions a bare-metal image executes between its markers, in QEMU.

    count.py --elf IMAGE.elf --machine mps2-an386 --core m4 --harness REGEX --out RESULT.json

How: QEMU's TCG runs the image with one guest instruction per translation block
(`-accel tcg,one-insn-per-tb=on`, `-singlestep` before QEMU 8.1) and without chaining blocks
(`-d nochain`), and logs every block it executes (`-d exec`): one log line per executed
instruction, with its address. `-dfilter` keeps the log to the code outside the harness (the
image's printing and state set-up, matched by --harness). A window opens at the entry of
`dynsimp_measure_begin` and closes at the entry of `dynsimp_measure_end`; the instructions in
it, less the marker's own, are the measured call's. Each address is classified from the
ELF's disassembly (arm-none-eabi-objdump) and priced with cycles.tsv; a branch is taken when
the next logged address is not the next instruction.

From the ELF alone (static): the flash of the measured function (the symbol the window
entered first) and of everything it reaches through direct calls and tail calls, and its
stack (pushes, vpushes and `sub sp` of each function, the largest sum along the call graph).

The image prints (semihosting) `case ID FUNCTION INPUT` before window ID, and `out`,
`bound`, `state` lines that are passed through to the result for the agreement check.
"""

import argparse
import json
import re
import subprocess
import sys
from collections import Counter, defaultdict
from pathlib import Path

HERE = Path(__file__).resolve().parent

# ---- the ELF ------------------------------------------------------------------------------


def symbols(elf, nm):
    """Function symbols: (address, size, name), sorted; demangled."""
    out = subprocess.run([nm, "-C", "-S", "-n", "--defined-only", elf], check=True,
                         capture_output=True, text=True).stdout
    syms = []
    for line in out.splitlines():
        parts = line.split(None, 3)
        if len(parts) == 4 and parts[2] in "tTwW":
            syms.append((int(parts[0], 16), int(parts[1], 16), strip_hash(parts[3])))
    return syms


def strip_hash(name):
    # Rust's legacy mangling ends in `::h` and 16 hex digits
    return re.sub(r"::h[0-9a-f]{16}$", "", name)


INSN = re.compile(r"^\s*([0-9a-f]+):\s+(\S+)(?:\s+(.*))?$")


def disassembly(elf, objdump):
    """address -> (mnemonic, operands), in address order."""
    out = subprocess.run([objdump, "-d", "--no-show-raw-insn", elf], check=True,
                         capture_output=True, text=True).stdout
    insns = {}
    for line in out.splitlines():
        m = INSN.match(line)
        if m and not m.group(2).startswith("."):
            insns[int(m.group(1), 16)] = (m.group(2), (m.group(3) or "").split(";")[0].split("@")[0].strip())
    return insns


def sections(elf, objdump):
    out = subprocess.run([objdump, "-h", elf], check=True, capture_output=True, text=True).stdout
    result = {}
    for line in out.splitlines():
        parts = line.split()
        if len(parts) >= 6 and parts[0].isdigit():
            result[parts[1]] = (int(parts[3], 16), int(parts[2], 16))
    return result


class Image:
    def __init__(self, elf, nm, objdump):
        self.syms = symbols(elf, nm)
        self.insns = disassembly(elf, objdump)
        self.addresses = sorted(self.insns)
        self.next_address = {a: b for a, b in zip(self.addresses, self.addresses[1:])}
        self.starts = [s[0] for s in self.syms]
        self.by_name = {}
        for s in self.syms:
            self.by_name.setdefault(s[2], s)
        self.sections = sections(elf, objdump)

    def symbol_at(self, address):
        import bisect
        i = bisect.bisect_right(self.starts, address) - 1
        while i >= 0:
            start, size, name = self.syms[i]
            if start <= address < start + max(size, 2):
                return self.syms[i]
            if start + size <= address and size > 0:
                return None
            i -= 1
        return None

    def instructions_of(self, sym):
        import bisect
        start, size, _ = sym
        i = bisect.bisect_left(self.addresses, start)
        while i < len(self.addresses) and self.addresses[i] < start + size:
            yield self.addresses[i], self.insns[self.addresses[i]]
            i += 1


# ---- classification and the cycle model -----------------------------------------------------

CONDITIONS = ("eq", "ne", "cs", "cc", "hs", "lo", "mi", "pl", "vs", "vc", "hi", "ls", "ge", "lt",
              "gt", "le", "al")


def base_mnemonic(m):
    """`vfma.f32` -> ('vfma', 'f32'); `addeq.w` -> ('add', ''); `bne.n` -> ('b', '')."""
    parts = m.lower().split(".")
    root = parts[0]
    types = [p for p in parts[1:] if p not in ("w", "n")]
    return root, types[0] if types else ""


def register_count(operands):
    """Registers in a `{…}` list, a doubleword d-register counting two."""
    m = re.search(r"\{([^}]*)\}", operands)
    if not m:
        return 0
    n = 0
    for item in m.group(1).split(","):
        item = item.strip()
        r = re.fullmatch(r"([rsd])(\d+)-[rsd](\d+)", item)
        if r:
            k = int(r.group(3)) - int(r.group(2)) + 1
        else:
            k = 1
        n += 2 * k if item.startswith("d") else k
    return n


ALU = {"add", "adds", "adc", "adcs", "sub", "subs", "sbc", "sbcs", "rsb", "rsbs", "mov", "movs",
       "movw", "movt", "mvn", "mvns", "and", "ands", "orr", "orrs", "orn", "eor", "eors", "bic",
       "bics", "lsl", "lsls", "lsr", "lsrs", "asr", "asrs", "ror", "rors", "rrx", "cmp", "cmn",
       "tst", "teq", "neg", "negs", "adr", "addw", "subw", "ubfx", "sbfx", "bfi", "bfc", "clz",
       "rbit", "rev", "rev16", "revsh", "uxtb", "uxth", "sxtb", "sxth", "uxtab", "uxtah", "sxtab",
       "sxtah", "it", "ite", "itt", "itee", "itet", "itte", "ittt", "iteee", "iteet", "itete",
       "itett", "ittee", "ittet", "ittte", "itttt", "nop", "ssat", "usat", "sel", "uadd8", "usub8",
       "qadd", "qsub", "pkhbt", "pkhtb", "mrs", "msr", "cpsid", "cpsie"}
MUL = {"mul", "muls", "umull", "smull", "umlal", "smlal", "smulbb", "smmul", "umaal"}
MLA = {"mla", "mls", "smmla", "smlabb"}
IT = re.compile(r"^it[te]{0,3}$")


def strip_condition(root):
    """`addeq` -> `add`, `bne` -> `b`, `vmoveq` -> `vmov` (an IT block's conditional forms)."""
    for c in CONDITIONS:
        if root.endswith(c) and len(root) > len(c):
            stem = root[: -len(c)]
            if stem in ALU or stem in MUL or stem in MLA or stem in (
                    "b", "bl", "bx", "blx", "ldr", "str", "ldrd", "strd", "ldm", "stm", "pop",
                    "push", "ldrb", "ldrh", "strb", "strh", "ldrsb", "ldrsh") or stem.startswith("v"):
                return stem
    return root


def classify(mnemonic, operands):
    root, ftype = base_mnemonic(mnemonic)
    if IT.match(root):
        return "alu"
    root = strip_condition(root)
    f64 = ftype == "f64"
    if root.startswith("v"):
        if root in ("vadd", "vsub"):
            return "vadd"
        if root in ("vmul", "vnmul"):
            return "vmul"
        if root in ("vfma", "vfms", "vfnma", "vfnms"):
            return "vfma"
        if root in ("vmla", "vmls", "vnmla", "vnmls"):
            return "vmla"
        if root == "vdiv":
            return "vdiv_f64" if f64 else "vdiv"
        if root == "vsqrt":
            return "vsqrt_f64" if f64 else "vsqrt"
        if root in ("vabs", "vneg"):
            return "vabs_vneg"
        if root in ("vcmp", "vcmpe"):
            return "vcmp"
        if root.startswith("vcvt"):
            return "vcvt"
        if root in ("vmrs", "vmsr"):
            return "vmrs_vmsr"
        if root == "vmov":
            ops = [o.strip() for o in operands.split(",")]
            core = sum(1 for o in ops if re.fullmatch(r"r\d+|ip|lr|sl|fp|sb", o))
            return "vmov_pair" if core == 2 or (core == 1 and any(o.startswith("d") for o in ops)) else "vmov"
        if root == "vldr":
            return "vldr"
        if root == "vstr":
            return "vstr"
        if root.startswith("vldm") or root == "vpop":
            return "vldm"
        if root.startswith("vstm") or root == "vpush":
            return "vstm"
        return "vother"
    if root in ALU:
        return "alu"
    if root in MUL:
        return "mul"
    if root in MLA:
        return "mla"
    if root in ("sdiv", "udiv"):
        return "div"
    if root in ("ldrd",):
        return "load_pair"
    if root in ("strd",):
        return "store_pair"
    if root.startswith("ldr"):
        return "load"
    if root.startswith("str"):
        return "store"
    if root == "pop" or root.startswith("ldm"):
        return "pop_pc" if "pc" in operands else "load_multiple"
    if root == "push" or root.startswith("stm"):
        return "store_multiple"
    if root in ("tbb", "tbh"):
        return "table_branch"
    if root in ("b", "bl", "bx", "blx", "cbz", "cbnz"):
        return "branch"
    return "other"


def load_model(path):
    """class -> {core: (base, per_register, refill)}; refill P is per core."""
    model = {}
    for line in Path(path).read_text().splitlines():
        if not line.strip() or line.startswith("#"):
            continue
        cls, m4, m7 = line.split()[:3]
        model[cls] = {"m4": parse_cost(m4), "m7": parse_cost(m7)}
    return model


REFILL = {"m4": 2, "m7": 1}


def parse_cost(text):
    if text == "-":
        return None
    base, per_reg, refill = text, 0, 0
    terms = text.split("+")
    base = int(terms[0])
    for t in terms[1:]:
        if t == "N":
            per_reg = 1
        elif t == "P":
            refill = 1
    return base, per_reg, refill


def price(model, core, cls, registers, taken):
    cost = model[cls][core]
    if cost is None:
        raise SystemExit(f"count.py: {cls} executed on the {core}, which cycles.tsv gives no cost")
    base, per_reg, refill = cost
    return base + per_reg * registers + (refill * REFILL[core] if taken or cls == "pop_pc" else 0)


# ---- static analysis: flash and stack along the call graph ------------------------------------

CALL = re.compile(r"^(bl|blx|b|b\.w)$")
TARGET = re.compile(r"^([0-9a-f]+)\b")


def frame_bytes(insns):
    """Stack bytes a function's own instructions reserve: push, vpush, stmdb sp!, sub sp."""
    total = 0
    for _, (mnemonic, operands) in insns:
        root, _ = base_mnemonic(mnemonic)
        if root == "push" or (root == "stmdb" and operands.startswith("sp!")) or (
                root == "str" and re.search(r"\[sp, #-\d+\]!", operands)):
            total += 4 * register_count(operands) if "{" in operands else 4
        elif root == "vpush" or (root == "vstmdb" and operands.startswith("sp!")):
            total += 4 * register_count(operands)
        elif root in ("sub", "subw") and re.match(r"sp, (sp, )?#\d+", operands):
            total += int(re.search(r"#(\d+)", operands).group(1))
    return total


def call_targets(image, sym):
    """Direct calls and branches out of `sym`; and whether it has an indirect call."""
    targets, indirect = set(), False
    start, size, _ = sym
    for _, (mnemonic, operands) in image.instructions_of(sym):
        root = strip_condition(base_mnemonic(mnemonic)[0])
        if root in ("bl", "b"):
            m = TARGET.match(operands)
            if m:
                t = int(m.group(1), 16)
                if not start <= t < start + size:
                    callee = image.symbol_at(t)
                    if callee:
                        targets.add(callee)
        elif root == "blx" and not TARGET.match(operands):
            indirect = True
    return targets, indirect


# libm and the software floating point of the compiler's runtime (memcpy and memset stay in)
LIBRARY = re.compile(r"^(libm::|compiler_builtins::float|compiler_builtins::int|__aeabi_(d[a-z0-9]*|f2d|i2d|ui2d|l2d|ul2d)$|"
                     r"__(add|sub|mul|div)[sd]f3|__[a-z]+[sd]f2$|__kernel_|__ieee754_|(sin|cos|floor|fabs|scalbn)f?$)")


def static_costs(image, root, skip_library=False):
    """(flash bytes, stack bytes, reached symbol names, indirect call seen) from `root`;
    with `skip_library`, the calls into libm and the compiler's runtime are not followed."""
    frames, graph, indirect = {}, {}, False
    todo, seen = [root], {root}
    while todo:
        sym = todo.pop()
        frames[sym] = frame_bytes(list(image.instructions_of(sym)))
        targets, ind = call_targets(image, sym)
        indirect |= ind
        graph[sym] = targets
        if skip_library:
            targets = {t for t in targets if not LIBRARY.search(t[2])}
            graph[sym] = targets
        for t in targets:
            if t not in seen:
                seen.add(t)
                todo.append(t)
    depth = {}

    def deepest(sym, path):
        if sym in depth:
            return depth[sym]
        if sym in path:  # recursion: counted once, flagged by the caller's sum
            return frames[sym]
        path.add(sym)
        d = frames[sym] + max((deepest(t, path) for t in graph[sym]), default=0)
        path.discard(sym)
        depth[sym] = d
        return d

    flash = sum(s[1] for s in seen)
    return flash, deepest(root, set()), sorted(s[2] for s in seen), indirect


SOFT_DOUBLE = re.compile(r"^(__aeabi_d|__aeabi_[fi]2d|__aeabi_d2|__(add|sub|mul|div)df3|__(eq|ne|lt|le|gt|ge|un)df2|"
                         r"__float(un)?sidf|__fix(uns)?dfsi|__extendsfdf2|__truncdfsf2|compiler_builtins::float)")


# ---- running QEMU -----------------------------------------------------------------------------


def qemu_version(qemu):
    out = subprocess.run([qemu, "--version"], check=True, capture_output=True, text=True).stdout
    m = re.search(r"version (\d+)\.(\d+)", out)
    return (int(m.group(1)), int(m.group(2))) if m else (0, 0)


def dfilter(image, harness):
    """Address ranges of every function the harness pattern does not match."""
    keep = [(s, n) for s, n, name in image.syms if n > 0 and not harness.search(name)]
    ranges = []
    for start, size in sorted(keep):
        if ranges and start <= ranges[-1][1]:
            ranges[-1][1] = max(ranges[-1][1], start + size)
        else:
            ranges.append([start, start + size])
    return ",".join(f"0x{a:x}+0x{b - a:x}" for a, b in ranges)


def run_qemu(qemu, machine, elf, log, filter_ranges, timeout):
    one_insn = (["-accel", "tcg,one-insn-per-tb=on"] if qemu_version(qemu) >= (8, 1)
                else ["-singlestep"])
    cmd = [qemu, "-M", machine, "-nographic", "-monitor", "none", "-serial", "none",
           "-semihosting-config", "enable=on,target=native", "-kernel", str(elf), *one_insn,
           "-d", "exec,nochain", "-dfilter", filter_ranges, "-D", str(log)]
    # semihosting writes to QEMU's own standard output, which must be a file (through a pipe
    # QEMU 7.2 loses it)
    output = Path(str(log) + ".out")
    with open(output, "w") as out:
        done = subprocess.run(cmd, stdout=out, stderr=subprocess.STDOUT, timeout=timeout)
    text = output.read_text()
    output.unlink()
    if done.returncode != 0:
        sys.stderr.write(text[-3000:])
        raise SystemExit(f"count.py: {machine} exited with {done.returncode} running {elf}")
    return text


TRACE = re.compile(r"^Trace \d+: \S+ \[[0-9a-f]+/([0-9a-f]+)/")


def executed(log):
    with open(log) as f:
        for line in f:
            m = TRACE.match(line)
            if m:
                yield int(m.group(1), 16)


def windows(image, log):
    """Per window in order: the list of executed addresses between the markers."""
    begin = image.by_name["dynsimp_measure_begin"]
    end = image.by_name["dynsimp_measure_end"]
    current, result = None, []
    for pc in executed(log):
        if pc == begin[0]:
            current = []
            continue
        if pc == end[0]:
            if current is not None:
                result.append(current)
            current = None
            continue
        if current is not None and not begin[0] <= pc < begin[0] + begin[1]:
            current.append(pc)
    return result


def measure(image, model, pcs, harness):
    classes, mnemonics = Counter(), Counter()
    cycles = {"m4": 0, "m7": 0}
    counted, root, libraries = 0, None, set()
    for i, pc in enumerate(pcs):
        sym = image.symbol_at(pc)
        if sym is None or harness.search(sym[2]):
            continue
        if root is None:
            root = sym
        if pc not in image.insns:
            raise SystemExit(f"count.py: executed address 0x{pc:x} is not in the disassembly")
        mnemonic, operands = image.insns[pc]
        cls = classify(mnemonic, operands)
        following = pcs[i + 1] if i + 1 < len(pcs) else None
        taken = following is not None and following != image.next_address.get(pc)
        regs = register_count(operands)
        for core in cycles:
            if model[cls][core] is not None:
                cycles[core] += price(model, core, cls, regs, taken and cls in ("branch", "table_branch"))
            else:
                cycles[core] = None if cycles[core] is None else cycles[core]
        counted += 1
        classes[cls] += 1
        mnemonics[base_mnemonic(mnemonic)[0]] += 1
        if SOFT_DOUBLE.search(sym[2]):
            libraries.add(sym[2])
    return {"instructions": counted, "classes": dict(classes), "cycles": cycles,
            "mnemonics": dict(mnemonics.most_common()), "root": root,
            "soft_double_executed": sorted(libraries)}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--elf", required=True)
    ap.add_argument("--machine", required=True, help="QEMU machine: mps2-an386 (M4F), mps2-an500 (M7)")
    ap.add_argument("--core", required=True, choices=["m4", "m7"], help="whose cycle column is the estimate")
    ap.add_argument("--harness", required=True, help="regex of the symbols that are not measured code")
    ap.add_argument("--out", required=True)
    ap.add_argument("--log", help="QEMU's execution log (default: next to --out)")
    ap.add_argument("--qemu", default="qemu-system-arm")
    ap.add_argument("--nm", default="arm-none-eabi-nm")
    ap.add_argument("--objdump", default="arm-none-eabi-objdump")
    ap.add_argument("--model", default=str(HERE / "cycles.tsv"))
    ap.add_argument("--timeout", type=int, default=900)
    args = ap.parse_args()

    harness = re.compile(args.harness)
    image = Image(args.elf, args.nm, args.objdump)
    model = load_model(args.model)
    log = Path(args.log or Path(args.out).with_suffix(".log"))
    stdout = run_qemu(args.qemu, args.machine, args.elf, log, dfilter(image, harness), args.timeout)
    lines = stdout.splitlines()
    if not any(l.startswith("done") for l in lines):
        raise SystemExit(f"count.py: the image did not finish:\n{stdout[-2000:]}")
    cases = [l.split()[1:] for l in lines if l.startswith("case ")]
    found = windows(image, log)
    if len(found) != len(cases):
        raise SystemExit(f"count.py: {len(cases)} cases printed, {len(found)} windows in the log")
    overhead = None
    result = {"elf": str(args.elf), "machine": args.machine, "core": args.core, "cases": [],
              "static": {}, "lines": [l for l in lines if l.split()[:1] in (["out"], ["bound"], ["state"], ["image"])]}
    for (cid, function, inp), pcs in zip(cases, found):
        m = measure(image, model, pcs, harness)
        root = m.pop("root")
        entry = {"id": int(cid), "function": function, "input": inp, **m,
                 "symbol": root[2] if root else None}
        if root and root[2] not in result["static"]:
            flash, stack, reached, indirect = static_costs(image, root)
            own_flash, own_stack, own, _ = static_costs(image, root, skip_library=True)
            result["static"][root[2]] = {
                "flash": flash, "stack": stack, "reached": reached, "indirect_call": indirect,
                "flash_without_library": own_flash, "stack_without_library": own_stack,
                "reached_without_library": own,
                "soft_double_linked": [r for r in reached if SOFT_DOUBLE.search(r)]}
        result["cases"].append(entry)
    Path(args.out).write_text(json.dumps(result, indent=1))
    log.unlink()
    print(f"count.py: {args.elf} on {args.machine}: {len(cases)} windows -> {args.out}")


if __name__ == "__main__":
    main()
