#!/usr/bin/env python3
"""Mutation-fuzzing campaign against the illum binary (docs/testing.md, "Fuzzing").

Seeds are the scenes in scenes/ (TOML), tests/data/cbox-area (OBJ + MTL) and tests/data/gltf
(glTF JSON, and a GLB packed from it here). Each run copies a seed with its companion files to a
fresh folder, mutates the seed (and for OBJ sometimes its MTL) by bytes, tokens or numbers,
and runs one of `illum info`, `illum render --mode global` (16x16, 1 spp) or `--mode local`
under a wall-clock timeout and an address-space limit. Each outcome is counted as one of:

  clean-error  exit 1 or 2 with a message on stderr
  success      exit 0
  panic        exit 101 or "panicked" on stderr
  abort        killed by a signal (SIGABRT, SIGSEGV, ...)
  hang         still running at the timeout
  over-memory  peak RSS above the limit, or an allocation refused by the limit
  unclear      any other exit (e.g. exit 1 with nothing on stderr)

Inputs of every class but clean-error and success are kept under --out/<class>/<n>/ with the
command line, exit status and stderr. The counts are printed at the end (and every 60 s).

  python3 scripts/fuzz-campaign.py --binary target/release/illum --duration 600
"""

import argparse
import base64
import json
import os
import random
import re
import resource
import shutil
import signal
import struct
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
NASTY = [b"0", b"-0", b"1", b"-1", b"1e-45", b"1e-30", b"1e30", b"3.4e38", b"1e39", b"-1e39",
         b"nan", b"inf", b"-inf", b"4294967295", b"18446744073709551615", b"65536", b"16385",
         b"2147483648", b"0.5", b"", b"x", b"\"\"", b"[]", b"{}", b"[0, 0, 0]", b"\xff\xfe",
         b"true", b"null", b"/", b"//", b"-2147483649"]
NUMBER = re.compile(rb"-?\d+(\.\d+)?([eE][-+]?\d+)?")
CLASSES = ["clean-error", "success", "panic", "abort", "hang", "over-memory", "unclear"]


def seeds():
    """(name, files {relative name: bytes}, the file to mutate, companion to mutate or None)."""
    out = []
    scenes = {p.relative_to(ROOT / "scenes").as_posix(): p.read_bytes()
              for p in (ROOT / "scenes").rglob("*") if p.is_file() and p.suffix != ".md"}
    for name in sorted(scenes):
        if name.endswith(".toml") and "/" not in name:
            out.append((name, scenes, name, None))
    cbox = ROOT / "tests/data/cbox-area"
    files = {p.name: p.read_bytes() for p in cbox.iterdir() if p.suffix in (".obj", ".mtl")}
    for p in sorted(cbox.glob("*.obj")):
        out.append((p.name, files, p.name, "cbox.mtl"))
    for p in sorted((ROOT / "tests/data/gltf").glob("*.gltf")):
        text = p.read_bytes()
        out.append((p.name, {p.name: text}, p.name, None))
        glb = pack_glb(text)
        if glb:
            out.append((p.stem + ".glb", {p.stem + ".glb": glb}, p.stem + ".glb", None))
    return out


def pack_glb(gltf_text):
    """The document with its first data: URI buffer moved into a GLB BIN chunk."""
    doc = json.loads(gltf_text)
    uri = doc.get("buffers", [{}])[0].get("uri", "")
    if ";base64," not in uri:
        return None
    blob = base64.b64decode(uri.split(";base64,", 1)[1])
    doc["buffers"][0] = {"byteLength": len(blob)}
    chunk = json.dumps(doc).encode()
    chunk += b" " * (-len(chunk) % 4)
    blob += b"\0" * (-len(blob) % 4)
    body = struct.pack("<II", len(chunk), 0x4E4F534A) + chunk
    body += struct.pack("<II", len(blob), 0x004E4942) + blob
    return struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body


def mutate(data, rng):
    """One to four edits: byte flips/inserts/deletes, token swaps, number changes, lines."""
    data = bytearray(data)
    for _ in range(rng.randint(1, 4)):
        kind = rng.randrange(6)
        at = rng.randrange(len(data) + 1)
        if kind == 0 and data:
            data[min(at, len(data) - 1)] = rng.randrange(256)
        elif kind == 1:
            data[at:at] = bytes(rng.randrange(256) for _ in range(rng.randint(1, 4)))
        elif kind == 2:
            del data[at:at + rng.randint(1, 16)]
        elif kind in (3, 4):
            numbers = list(NUMBER.finditer(data))
            if not numbers:
                continue
            m = rng.choice(numbers)
            if kind == 3:
                new = rng.choice(NASTY)
            else:
                try:
                    x = float(m.group()) * rng.choice([-1, 0, 1e-30, 1e30, 2, 1e10])
                    new = repr(x).encode()
                except (ValueError, OverflowError):
                    new = b"0"
            data[m.start():m.end()] = new
        else:
            lines = bytes(data).split(b"\n")
            i = rng.randrange(len(lines))
            op = rng.randrange(3)
            if op == 0:
                lines.insert(i, lines[rng.randrange(len(lines))])
            elif op == 1 and len(lines) > 1:
                del lines[i]
            else:
                lines[i] = lines[i] * rng.randint(2, 50)
            data = bytearray(b"\n".join(lines))
    return bytes(data)


def run(cmd, cwd, timeout_s, mem_bytes):
    """(class, exit status text, stderr) for one command under the limits."""
    def limits():
        resource.setrlimit(resource.RLIMIT_AS, (mem_bytes, mem_bytes))
        os.setsid()

    err_path = Path(cwd) / "stderr.txt"
    with open(err_path, "wb") as err, open(os.devnull, "wb") as null:
        proc = subprocess.Popen(cmd, cwd=cwd, stdout=null, stderr=err, preexec_fn=limits)
        deadline = time.monotonic() + timeout_s
        hung = False
        while True:
            pid, status, usage = os.wait4(proc.pid, os.WNOHANG)
            if pid:
                break
            if time.monotonic() > deadline:
                hung = True
                os.killpg(proc.pid, signal.SIGKILL)
                pid, status, usage = os.wait4(proc.pid, 0)
                break
            time.sleep(0.01)
        proc.returncode = 0  # reaped above; keep Popen from waiting again
    stderr = err_path.read_bytes().decode("utf-8", "replace")
    peak = usage.ru_maxrss * 1024
    if hung:
        return "hang", "timeout", stderr
    alloc_failed = "memory allocation of" in stderr or "out of memory" in stderr.lower()
    if peak > mem_bytes or (alloc_failed and not os.WIFEXITED(status)):
        return "over-memory", f"peak {peak} bytes", stderr
    if os.WIFSIGNALED(status):
        return "abort", f"signal {os.WTERMSIG(status)}", stderr
    code = os.WEXITSTATUS(status)
    if code == 101 or "panicked" in stderr:
        return "panic", f"exit {code}", stderr
    if code == 0:
        return "success", "exit 0", stderr
    if code in (1, 2) and stderr.strip():
        return "clean-error", f"exit {code}", stderr
    return "unclear", f"exit {code}", stderr


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--binary", default=str(ROOT / "target/release/illum"))
    ap.add_argument("--duration", type=float, default=600, help="seconds (default 600)")
    ap.add_argument("--timeout", type=float, default=20, help="seconds per run (default 20)")
    ap.add_argument("--mem-gb", type=float, default=3, help="address-space limit (default 3)")
    ap.add_argument("--out", default="fuzz-findings", help="folder for failing inputs")
    ap.add_argument("--seed", type=int, default=None, help="random seed (default: time)")
    ap.add_argument("--modes", default="info,global,local",
                    help="comma-separated subset of info,global,local")
    args = ap.parse_args()
    binary = str(Path(args.binary).resolve())
    if not os.access(binary, os.X_OK):
        sys.exit(f"{binary}: not an executable (build it: cargo build --release)")
    seed = args.seed if args.seed is not None else int(time.time())
    rng = random.Random(seed)
    modes = args.modes.split(",")
    mem = int(args.mem_gb * (1 << 30))
    out = Path(args.out)
    pool = seeds()
    counts = {c: 0 for c in CLASSES}
    by_mode = {m: 0 for m in modes}
    print(f"fuzz-campaign: {len(pool)} seeds, {args.duration:.0f} s, seed {seed}, "
          f"{args.timeout:.0f} s and {args.mem_gb:g} GB per run, binary {binary}", flush=True)
    start = last = time.monotonic()
    n = 0
    while time.monotonic() - start < args.duration:
        name, files, target, companion = rng.choice(pool)
        mode = rng.choice(modes)
        with tempfile.TemporaryDirectory(prefix="illum-fuzz-") as tmp:
            for rel, data in files.items():
                p = Path(tmp) / rel
                p.parent.mkdir(parents=True, exist_ok=True)
                p.write_bytes(data)
            (Path(tmp) / target).write_bytes(mutate(files[target], rng))
            if companion and rng.random() < 0.5:
                (Path(tmp) / companion).write_bytes(mutate(files[companion], rng))
            if mode == "info":
                cmd = [binary, "info", target]
            else:
                ext = "exr" if rng.random() < 0.5 else "png"
                cmd = [binary, "render", target, "--mode", mode, "--width", "16",
                       "--height", "16", "-o", f"out.{ext}", "-q"]
                if mode == "global":
                    cmd += ["--spp", "1"]
            cls, status, stderr = run(cmd, tmp, args.timeout, mem)
            counts[cls] += 1
            by_mode[mode] += 1
            n += 1
            if cls not in ("clean-error", "success"):
                keep = out / cls / f"{n:06d}-{name}"
                shutil.copytree(tmp, keep)
                (keep / "command.txt").write_text(" ".join(cmd[1:]) + f"\n{status}\n")
                print(f"  {cls}: {keep} ({status}) {stderr.strip().splitlines()[-1:]}",
                      flush=True)
        if time.monotonic() - last > 60:
            last = time.monotonic()
            print(f"  {n} runs: " + ", ".join(f"{c} {counts[c]}" for c in CLASSES), flush=True)
    elapsed = time.monotonic() - start
    print(f"fuzz-campaign: {n} runs in {elapsed:.0f} s (seed {seed}; "
          + ", ".join(f"{m} {by_mode[m]}" for m in modes) + ")")
    for c in CLASSES:
        print(f"  {c:12} {counts[c]}")
    bad = sum(counts[c] for c in ("panic", "abort", "hang", "over-memory", "unclear"))
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
