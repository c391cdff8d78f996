#!/usr/bin/env python3
"""Static instruction mix of the measured `f32` functions on thumbv7em-none-eabihf.

Disassembles the staticlib with llvm-objdump (or arm-none-eabi-objdump), and for each
`m4_*` wrapper lists the functions it reaches through `bl`/`b` to another symbol, the
instructions of each by class, the stack frame (`push`, `vpush`, `sub sp`) and the bytes
of code. Usage: count.py path/to/libm4_static.a
"""
import re
import shutil
import subprocess
import sys

CLASSES = [
    ("vldr", re.compile(r"^vldr|^vldmia|^vldmdb|^vld1")),
    ("vstr", re.compile(r"^vstr|^vstmia|^vstmdb|^vst1")),
    ("vmov", re.compile(r"^vmov")),
    ("vpush/vpop", re.compile(r"^vpush|^vpop")),
    ("fpu arith", re.compile(r"^v(add|sub|mul|nmul|fma|fms|fnma|fnms|mla|mls|nmla|nmls|div|sqrt|neg|abs|cvt|cmp|cmpe|rint|sel|max|min)")),
    ("vmrs", re.compile(r"^vmrs")),
    ("ldr", re.compile(r"^ldr|^ldm|^pop")),
    ("str", re.compile(r"^str|^stm|^push")),
    ("branch", re.compile(r"^(b|bl|blx|bx|cb|cbz|cbnz|it|tbb|tbh)(\.|$|[a-z]{2}(\.|$))")),
]


def classify(mn):
    for name, pat in CLASSES:
        if pat.match(mn):
            return name
    return "int"


def disassemble(lib):
    """Functions by name: their instructions (address, mnemonic, operands) and their size in
    bytes, literal pools (`$d`) included in the size but not in the instructions."""
    tool = shutil.which("llvm-objdump") or shutil.which("arm-none-eabi-objdump")
    out = subprocess.run([tool, "-d", "-r", "--no-show-raw-insn", lib], capture_output=True, text=True, check=True).stdout
    funcs, cur, data = {}, None, False
    for line in out.splitlines():
        if line.startswith("Disassembly of section"):
            cur = None
            continue
        m = re.match(r"^([0-9a-f]+) <(.+)>:$", line)
        if m:
            name = m.group(2)
            if name.startswith("$"):
                data = name.startswith("$d")
            else:
                cur, data = name, False
                funcs[cur] = {"insns": [], "calls": [], "end": int(m.group(1), 16), "start": int(m.group(1), 16)}
            continue
        m = re.match(r"^\s*[0-9a-f]+:\s+R_ARM_(THM_CALL|THM_JUMP24)\s+(\S+)", line)
        if m and cur is not None:
            funcs[cur]["calls"].append(m.group(2))
            continue
        m = re.match(r"^\s*([0-9a-f]+):\s+(\S+)\s*(.*)$", line)
        if m and cur is not None:
            addr = int(m.group(1), 16)
            mn = m.group(2)
            width = {".word": 4, ".short": 2, ".byte": 1}.get(mn, 2 if data else None)
            if not data and not mn.startswith("."):
                funcs[cur]["insns"].append((addr, mn, m.group(3)))
            funcs[cur]["end"] = max(funcs[cur]["end"], addr + (width or 2))
            funcs[cur].setdefault("last", addr)
            funcs[cur]["last"] = addr
    for f in funcs.values():
        # the last instruction's width is unknown from its address alone: Thumb-2 wide forms
        # dominate, take 4
        f["bytes"] = (f["last"] - f["start"] + 4) if "last" in f else 0
    return funcs


def callees(funcs, name):
    seen, todo = [], [name]
    while todo:
        f = todo.pop()
        if f in seen or f not in funcs:
            continue
        seen.append(f)
        todo.extend(funcs[f]["calls"])
    return seen


def frame(insns):
    push = vpush = sub = 0
    for _, mn, ops in insns:
        regs = ops.count(",") + 1
        if mn.startswith("push"):
            # r4-r7 style ranges count as their span
            push = 4 * sum(span(r) for r in ops.strip("{}").split(","))
        elif mn.startswith("vpush"):
            vpush = 4 * sum(span(r) for r in ops.strip("{}").split(","))
        elif mn.startswith("sub") and "sp, sp" in ops or (mn.startswith("sub") and ops.startswith("sp")):
            m = re.search(r"#(\d+)", ops)
            if m:
                sub += int(m.group(1))
    return push, vpush, sub


def span(r):
    r = r.strip()
    m = re.match(r"[rsd](\d+)-[rsd](\d+)", r)
    if m:
        n = int(m.group(2)) - int(m.group(1)) + 1
        return n * (2 if r.startswith("d") else 1)
    return 2 if r.startswith("d") else 1


def own(name):
    """Whether a function is the generated code's own (not libm's or compiler-builtins')."""
    return name.startswith("m4_") or "m4_static" in name


def main():
    funcs = disassemble(sys.argv[1])
    for w in sorted(f for f in funcs if f.startswith("m4_")):
        reach = callees(funcs, w)
        total = sum(funcs[f]["bytes"] for f in reach)
        print(f"== {w}: {len(reach)} functions reachable, {total} B of code in all")
        other = [f for f in reach if not own(f)]
        for f in [f for f in reach if own(f)]:
            insns = funcs[f]["insns"]
            counts = {}
            for _, mn, _ in insns:
                c = classify(mn)
                counts[c] = counts.get(c, 0) + 1
            push, vpush, sub = frame(insns)
            mix = ", ".join(f"{k} {v}" for k, v in sorted(counts.items(), key=lambda kv: -kv[1]))
            print(f"  {f[:70]}: {len(insns)} insns, {funcs[f]['bytes']} B; frame push {push} + vpush {vpush} + sub {sub} = {push + vpush + sub} B")
            print(f"    {mix}")
        if other:
            b = sum(funcs[f]["bytes"] for f in other)
            n = sum(len(funcs[f]["insns"]) for f in other)
            print(f"  libm and compiler-builtins: {len(other)} functions, {n} insns, {b} B")


main()
