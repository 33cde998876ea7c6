"""Fuzzing of onbeat_native's Python entry points (issue 8): generated calls of rhythm,
features, match_points, transfer, gpdm_fit, gpdm_predict, model_channels and
basis_channels with arrays of odd shapes, dtypes, strides and values (NaN, inf, huge,
empty), bad scalars and bad types, mostly small so that a call takes microseconds.

A call may raise any ``Exception`` (OnbeatError for bad values, TypeError/OverflowError
from argument conversion); a finding is:
- a ``BaseException`` that is no ``Exception`` (pyo3's PanicException: a panic outside
  the binding's guard),
- an OnbeatError saying "internal error" (a panic caught by the guard),
- a crash of the process (abort, segfault, an allocation past the memory limit),
- a hang (no progress for ``--hang`` seconds), or a call slower than ``--slow`` seconds.

Run as a script it supervises a worker process: the worker writes the index of the call
it is in to a small file, so a crash or hang is pinned to its input, recorded, and the
worker restarted after it. Inputs depend only on (seed, function, index): a finding is
replayed with ``--replay FUNCTION INDEX``. The short CI run is tests/test_fuzz_binding.py.

    python tests/fuzz_binding.py [--calls N] [--seed S] [--findings DIR] [FUNCTION...]
"""

import argparse
import json
import os
import random
import resource
import struct
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

# Numbers that break numeric code.
ODD_FLOATS = [
    0.0,
    -0.0,
    1.0,
    -1.0,
    1e-300,
    1e300,
    1e308,
    -1e308,
    float("nan"),
    float("inf"),
    -float("inf"),
    5e-324,
    0.5,
    2.0,
    30.0,
    120.0,
    1e9,
]
ODD_INTS = [0, 1, 2, 3, -1, 7, 64, 1000, 2**31, 2**63 - 1, 2**64, -(2**63), 10**12]
AXES = ["x", "y", "z", "-z", "Z", "w", "", "xyz", "\0"]
DTYPES = [np.float64, np.float32, np.int64, np.int8, np.bool_, np.complex128, np.uint16]


def odd_float(r):
    return r.choice(ODD_FLOATS) if r.random() < 0.3 else r.uniform(-200, 200)


def odd_int(r, typical):
    return r.choice(ODD_INTS) if r.random() < 0.2 else typical


def rate(r):
    return r.choice(ODD_FLOATS) if r.random() < 0.2 else r.choice([24.0, 30.0, 60.0, 120.0])


def junk(r):
    """A value of the wrong kind."""
    return r.choice([None, "text", b"bytes", [1, "a"], {"a": 1}, object(), 1.5, -3, [[[]]]])


def array(r, shape, scale=1.0):
    """A float array of `shape`, usually smooth-ish, sometimes with odd values, dtypes or
    strides, sometimes not an array of that shape at all."""
    roll = r.random()
    if roll < 0.03:
        return junk(r)
    if roll < 0.08:
        shape = tuple(max(0, s + r.choice([-1, 1, 2])) for s in shape)
        if r.random() < 0.5 and shape:
            shape = shape[:-1] if r.random() < 0.5 else shape + (r.randint(0, 3),)
    size = int(np.prod(shape)) if shape else 1
    rng = np.random.default_rng(r.getrandbits(32))
    a = (np.cumsum(rng.normal(size=shape), axis=0) if shape else rng.normal()) * scale
    a = np.asarray(a, dtype=np.float64)
    if size and r.random() < 0.15:
        flat = a.reshape(-1)
        for _ in range(r.randint(1, 3)):
            flat[r.randrange(size)] = r.choice(ODD_FLOATS)
    if r.random() < 0.08:
        dtype = r.choice(DTYPES)
        with np.errstate(all="ignore"):
            a = a.astype(dtype)
    if r.random() < 0.05 and a.ndim >= 2:
        a = np.asfortranarray(a)
    if r.random() < 0.05 and a.ndim >= 1 and a.shape[0] > 1:
        a = np.repeat(a, 2, axis=0)[::2]  # non-contiguous view
    if r.random() < 0.03:
        a = a.tolist()
    return a


def names(r, joints):
    roll = r.random()
    if roll < 0.6:
        return None
    if roll < 0.75:
        pool = ["Hips", "LeftFoot", "RightFoot", "LeftHand", "RightHand", "Head", "", "é"]
        return [r.choice(pool) for _ in range(joints)]
    if roll < 0.9:
        return [f"j{k}" for k in range(max(0, joints + r.choice([-1, 1])))]
    return junk(r)


def frames_joints(r, max_frames=150, max_joints=8):
    return r.choice([0, 1, 2, r.randint(3, max_frames)]), r.choice([0, 1, r.randint(2, max_joints)])


def call_rhythm(nat, r, ctx):
    f, j = frames_joints(r)
    kwargs = dict(input_fps=rate(r))
    if r.random() < 0.3:
        kwargs["fps"] = rate(r)
    if r.random() < 0.2:
        kwargs["window"] = odd_int(r, r.randint(1, 80))
    if r.random() < 0.2:
        kwargs["tempo_range"] = (odd_float(r), odd_float(r))
    if r.random() < 0.2:
        kwargs["up"] = r.choice(AXES)
    if r.random() < 0.2:
        kwargs["root"] = odd_int(r, r.randrange(max(j, 1)))
    kwargs["names"] = names(r, j)
    return nat.rhythm(array(r, (f, j, 3)), **kwargs)


def call_features(nat, r, ctx):
    f, j = frames_joints(r)
    kwargs = dict(input_fps=rate(r))
    if r.random() < 0.3:
        kwargs["fps"] = rate(r)
    if r.random() < 0.3:
        kwargs["preset"] = r.choice(["walk", "run", "dance", "", "WALK", "jump"])
    if r.random() < 0.3:
        kwargs["weights"] = [odd_float(r) for _ in range(r.choice([3, 3, 2, 4]))]
    if r.random() < 0.2:
        kwargs["up"] = r.choice(AXES)
    if r.random() < 0.2:
        kwargs["root"] = odd_int(r, 0)
    kwargs["names"] = names(r, j)
    return nat.features(array(r, (f, j, 3)), **kwargs)


def int_list(r, n, span):
    values = sorted(r.randrange(span) for _ in range(n))
    if r.random() < 0.2 and values:
        values[r.randrange(len(values))] = odd_int(r, 0)
    if r.random() < 0.1:
        r.shuffle(values)
    return values


def call_match_points(nat, r, ctx):
    span = r.choice([10, 100, 10000, 10**9])
    beats = int_list(r, r.randint(0, 30), span)
    points = int_list(r, r.randint(0, 30), span)
    kwargs = {}
    if r.random() < 0.5:
        kwargs["extend_beats"] = r.random() < 0.7
    if r.random() < 0.6:
        kwargs["period"] = r.choice([None, odd_float(r), r.uniform(1, 40)])
    return nat.match_points(beats, points, **kwargs)


def skeleton(r, j):
    parents = [-1] + [r.randrange(k) for k in range(1, j)]
    if r.random() < 0.05 and j:
        parents[r.randrange(j)] = odd_int(r, j + 1)
    return [f"j{k}" for k in range(j)], parents


def unit_quaternions(r, shape):
    q = np.asarray(
        array(r, shape + (4,))
        if r.random() < 0.1
        else np.random.default_rng(r.getrandbits(32)).normal(size=shape + (4,))
    )
    if isinstance(q, np.ndarray) and q.dtype == np.float64 and q.shape == shape + (4,):
        with np.errstate(all="ignore"):
            q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    return q


def bouncing(r, frames, joints, fps):
    """Positions of joints bobbing at a random tempo: a clip the analysis accepts."""
    t = np.arange(frames)[:, None, None] / fps
    bpm = r.uniform(70, 150)
    base = np.random.default_rng(r.getrandbits(32)).normal(size=(1, joints, 3))
    return base + 0.1 * np.sin(2 * np.pi * bpm / 60 * t + np.arange(3))


def valid_transfer(nat, r):
    """A well-formed call (about one in ten), so that the stages past the checks run."""
    j = r.randint(2, 4)
    joint_names, parents = skeleton(r, j)
    sf, tf = r.randint(70, 150), r.randint(70, 150)
    kwargs = {}
    if r.random() < 0.5:
        kwargs["interpolation"] = r.choice(["steady", "linear", "cubic", "quintic"])
    if r.random() < 0.3:
        kwargs["extend_beats"] = True
    if r.random() < 0.2:
        kwargs["output_fps"] = r.choice([24.0, 60.0, odd_float(r)])
    if r.random() < 0.5:
        # The target's own span: its random channels are not the FK of its positions, so
        # a loop found on them has no key moments half the time.
        kwargs["length"] = "target"
    return nat.transfer(
        bouncing(r, sf, j, 30.0),
        bouncing(r, tf, j, 30.0),
        unit_quaternions(r, (tf, j)),
        np.zeros((tf, j, 3)),
        source_fps=30.0,
        target_fps=30.0,
        joint_names=joint_names,
        parents=parents,
        offsets=np.ones((j, 3)),
        **kwargs,
    )


def call_transfer(nat, r, ctx):
    if r.random() < 0.1:
        return valid_transfer(nat, r)
    # Real clips only now and then: a full transfer takes milliseconds.
    sf = r.choice([0, 1, r.randint(2, 40), r.randint(40, 240) if r.random() < 0.1 else 5])
    tf = r.choice([0, 1, r.randint(2, 40), r.randint(40, 240) if r.random() < 0.1 else 5])
    j = r.choice([1, r.randint(2, 6)])
    joint_names, parents = skeleton(r, j)
    kwargs = dict(
        source_fps=rate(r),
        target_fps=rate(r),
        joint_names=joint_names if r.random() > 0.05 else junk(r),
        parents=parents,
        offsets=array(r, (j, 3)),
    )
    if r.random() < 0.3:
        kwargs["method"] = (
            r.choice(["warp", "gpdm", "GPDM", "none"]) if r.random() < 0.2 else "warp"
        )
    if r.random() < 0.3:
        kwargs["interpolation"] = r.choice(["steady", "linear", "cubic", "quintic", "spline"])
    if r.random() < 0.2:
        kwargs["preset"] = r.choice(["walk", "run", "dance", "x"])
    if r.random() < 0.2:
        kwargs["window"] = odd_int(r, r.randint(1, 40))
    if r.random() < 0.2:
        kwargs["fps"] = rate(r)
    if r.random() < 0.2:
        kwargs["output_fps"] = rate(r)
    if r.random() < 0.2:
        kwargs["tempo_range"] = (odd_float(r), odd_float(r))
    if r.random() < 0.3:
        kwargs["extend_beats"] = r.random() < 0.5
    if r.random() < 0.2:
        kwargs["seed"] = odd_int(r, r.randint(0, 99))
    if r.random() < 0.1:
        kwargs["up"] = r.choice(AXES)
        kwargs["motion_up"] = r.choice(AXES)
    if r.random() < 0.1:
        kwargs["source_root"] = odd_int(r, 0)
        kwargs["target_root"] = odd_int(r, 0)
    if r.random() < 0.2:
        kwargs["length"] = r.choice(
            ["source", "target", "Target", "7.5", "-1", "x"] + [odd_float(r)]
        )
    if r.random() < 0.2:
        kwargs["match_cost"] = r.choice(["pace", "distance", "area"])
    if r.random() < 0.2:
        kwargs["min_speed"] = odd_float(r)
    if r.random() < 0.2:
        kwargs["max_speed"] = odd_float(r)
    return nat.transfer(
        array(r, (sf, j, 3)),
        array(r, (tf, j, 3)),
        unit_quaternions(r, (tf, j)),
        array(r, (tf, j, 3)),
        **kwargs,
    )


def call_gpdm_fit(nat, r, ctx):
    n = r.choice([0, 1, 2, 3, r.randint(4, 25)])
    d = r.choice([0, 1, r.randint(2, 8)])
    kwargs = {}
    if r.random() < 0.5:
        kwargs["latent_dim"] = odd_int(r, r.randint(0, 4))
    if r.random() < 0.3:
        kwargs["balanced"] = r.random() < 0.5
    kwargs["max_iterations"] = odd_int(r, r.randint(0, 15)) if r.random() < 0.95 else 200
    if r.random() < 0.3:
        kwargs["tolerance"] = odd_float(r)
    if r.random() < 0.2:
        kwargs["max_training_frames"] = odd_int(r, r.randint(0, 30))
    return nat.gpdm_fit(array(r, (n, d)), **kwargs)


def mutate_json(r, text):
    """A model text with a number swapped, a key dropped, an array cut, or truncated."""
    roll = r.random()
    if roll < 0.2:
        return text[: r.randrange(len(text) + 1)]
    try:
        model = json.loads(text)
    except ValueError:
        return text
    keys = list(model)
    key = r.choice(keys)
    if roll < 0.4:
        del model[key]
    elif roll < 0.7:
        model[key] = r.choice([None, -1, 0, 1e308, "x", [], [[1.0]], {"a": 1}, [float("nan")]])
    else:
        value = model[key]
        if isinstance(value, list) and value:
            cut = value[: r.randrange(len(value))]
            model[key] = cut if r.random() < 0.5 else value + value[:1]
        elif isinstance(value, dict) and value:
            model[key][r.choice(list(value))] = r.choice([-1.0, 0.0, 1e308, None, "x"])
    return json.dumps(model, allow_nan=True)


def call_gpdm_predict(nat, r, ctx):
    models = ctx["models"]
    model = r.choice(models) if models else "{}"
    if r.random() < 0.5:
        model = mutate_json(r, model)
    elif r.random() < 0.02:
        model = junk(r)
    dim = r.choice([0, 1, 2, 3, 3, 3, 4])
    x = array(r, (r.choice([0, 1, r.randint(2, 20)]), dim))
    return nat.gpdm_predict(model, x)


def call_model_channels(nat, r, ctx):
    f, b = r.choice([0, 1, r.randint(2, 12)]), r.choice([0, 1, r.randint(2, 6)])
    j = r.choice([b, b + 1, max(0, b - 1), r.randint(0, 6)])
    bone_index = [r.randrange(-1, max(b, 1)) for _ in range(j)]
    if r.random() < 0.05 and j:
        bone_index[r.randrange(j)] = odd_int(r, b)
    basis = array(r, (f, b, 4, 4))
    if isinstance(basis, np.ndarray) and basis.shape == (f, b, 4, 4) and r.random() < 0.7:
        basis = np.broadcast_to(np.eye(4), (f, b, 4, 4)).copy() + 0.1 * basis
    return nat.model_channels(
        basis,
        bone_index=bone_index,
        rest_rotations=unit_quaternions(r, (j,)),
        offsets=array(r, (j, 3)),
    )


def call_basis_channels(nat, r, ctx):
    f, j = r.choice([0, 1, r.randint(2, 12)]), r.choice([0, 1, r.randint(2, 6)])
    return nat.basis_channels(
        unit_quaternions(r, (f, j)),
        array(r, (f, j, 3)),
        rest_rotations=unit_quaternions(r, (j if r.random() > 0.05 else j + 1,)),
        offsets=array(r, (j, 3)),
    )


FUNCTIONS = {
    "rhythm": call_rhythm,
    "features": call_features,
    "match_points": call_match_points,
    "transfer": call_transfer,
    "gpdm_fit": call_gpdm_fit,
    "gpdm_predict": call_gpdm_predict,
    "model_channels": call_model_channels,
    "basis_channels": call_basis_channels,
}


def context(nat):
    """Valid GPDM models for gpdm_predict to start from (fitted once, seeded)."""
    rng = np.random.default_rng(7)
    models = []
    for n, d, q in [(12, 4, 2), (20, 6, 3), (8, 2, 1)]:
        y = np.cumsum(rng.normal(size=(n, d)), axis=0)
        models.append(nat.gpdm_fit(y, latent_dim=q, max_iterations=10)["model"])
    return {"models": models}


def inputs_rng(seed, function, index):
    return random.Random(f"{seed}:{function}:{index}")


def classify(error):
    """None for an acceptable error, else the finding's description."""
    if not isinstance(error, Exception):
        return f"{type(error).__name__} (not an Exception): {error}"
    if "internal error" in str(error):
        return f"panic caught by the guard: {error}"
    return None


def one_call(nat, function, seed, index, ctx):
    """Runs one generated call; returns (finding or None, seconds, accepted)."""
    r = inputs_rng(seed, function, index)
    t = time.perf_counter()
    try:
        FUNCTIONS[function](nat, r, ctx)
        finding, accepted = None, True
    except BaseException as error:  # noqa: B036  (PanicException is a BaseException)
        if isinstance(error, KeyboardInterrupt):
            raise
        finding, accepted = classify(error), False
    return finding, time.perf_counter() - t, accepted


def run_in_process(nat, function, seed, calls, slow=1.0):
    """The short run: `calls` calls in this process; returns (findings, accepted)."""
    ctx = context(nat)
    findings, accepted = [], 0
    for i in range(calls):
        finding, seconds, ok = one_call(nat, function, seed, i, ctx)
        accepted += ok
        if finding is None and seconds > slow:
            finding = f"slow: {seconds:.2f} s"
        if finding:
            findings.append((i, finding))
    return findings, accepted


def worker(args):
    """Child process: runs calls start..end, writing progress and findings."""
    import onbeat_native as nat

    warnings.simplefilter("ignore")  # numpy's casting warnings for the odd dtypes
    limit = args.memory_gb << 30
    resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    ctx = context(nat)
    progress = os.open(args.progress, os.O_WRONLY | os.O_CREAT, 0o644)
    out = open(args.worker_out, "a")  # noqa: SIM115
    accepted = 0
    for i in range(args.start, args.end):
        os.pwrite(progress, struct.pack("<q", i), 0)
        finding, seconds, ok = one_call(nat, args.function, args.seed, i, ctx)
        accepted += ok
        if finding is None and seconds > args.slow:
            finding = f"slow: {seconds:.2f} s"
        if finding:
            out.write(json.dumps({"index": i, "finding": finding}) + "\n")
            out.flush()
    os.pwrite(progress, struct.pack("<q", args.end), 0)
    out.write(json.dumps({"accepted": accepted}) + "\n")
    return 0


def supervise(args, function):
    """Runs the worker over all calls, restarting it after a crash or a hang."""
    tmp = Path(tempfile.mkdtemp(prefix="onbeat-fuzz-"))
    progress, worker_out = tmp / "progress", tmp / "out.jsonl"
    findings, accepted, start = [], 0, 0
    t0 = time.time()
    while start < args.calls:
        progress.write_bytes(struct.pack("<q", start))
        cmd = [sys.executable, __file__, "--worker", "--function", function]
        cmd += ["--seed", str(args.seed), "--start", str(start), "--end", str(args.calls)]
        cmd += ["--progress", str(progress), "--worker-out", str(worker_out)]
        cmd += ["--slow", str(args.slow), "--memory-gb", str(args.memory_gb)]
        # Panics print their message (the finding records it); no backtraces.
        child = subprocess.Popen(cmd, env={**os.environ, "RUST_BACKTRACE": "0"})
        last, last_change = start, time.time()
        while child.poll() is None:
            time.sleep(0.2)
            now = struct.unpack("<q", progress.read_bytes()[:8])[0]
            if now != last:
                last, last_change = now, time.time()
            elif time.time() - last_change > args.hang:
                child.kill()
                child.wait()
                findings.append((now, f"hang: no progress for {args.hang} s"))
                print(f"  {function}: index {now}: {findings[-1][1]}", flush=True)
                break
        done = struct.unpack("<q", progress.read_bytes()[:8])[0]
        if child.returncode not in (0, -9) and done < args.calls:
            findings.append((done, f"crash: worker exit status {child.returncode}"))
            # Said at once, not only at the end: a long run's crashes can be replayed
            # (--replay FUNCTION INDEX) while it goes on.
            print(f"  {function}: index {done}: {findings[-1][1]}", flush=True)
        start = done + 1 if done < args.calls else done
    for line in worker_out.read_text().splitlines() if worker_out.exists() else []:
        item = json.loads(line)
        if "accepted" in item:
            accepted += item["accepted"]
        else:
            findings.append((item["index"], item["finding"]))
    seconds = time.time() - t0
    print(
        f"{function}: {args.calls} calls ({accepted} accepted) in {seconds:.1f} s = "
        f"{args.calls / max(seconds, 1e-9):.0f} calls/s; {len(findings)} findings",
        flush=True,
    )
    if findings and args.findings:
        Path(args.findings).mkdir(parents=True, exist_ok=True)
        with open(Path(args.findings) / "binding-findings.log", "a") as log:
            for index, finding in sorted(findings):
                log.write(f"{function} seed {args.seed} index {index}: {finding}\n")
    for index, finding in sorted(findings)[:20]:
        print(f"  finding: index {index}: {finding}", flush=True)
    return findings


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("functions", nargs="*", metavar="FUNCTION", help=", ".join(FUNCTIONS))
    p.add_argument("--calls", type=int, default=1_000_000)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--findings", default=None)
    p.add_argument("--slow", type=float, default=1.0)
    p.add_argument("--hang", type=float, default=30.0)
    p.add_argument("--memory-gb", type=int, default=4)
    p.add_argument("--replay", nargs=2, metavar=("FUNCTION", "INDEX"))
    p.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    p.add_argument("--function", help=argparse.SUPPRESS)
    p.add_argument("--start", type=int, help=argparse.SUPPRESS)
    p.add_argument("--end", type=int, help=argparse.SUPPRESS)
    p.add_argument("--progress", help=argparse.SUPPRESS)
    p.add_argument("--worker-out", help=argparse.SUPPRESS)
    args = p.parse_args()
    if args.worker:
        return worker(args)
    if args.replay:
        import onbeat_native as nat

        function, index = args.replay[0], int(args.replay[1])
        r = inputs_rng(args.seed, function, index)
        FUNCTIONS[function](nat, r, context(nat))
        print(f"{function} {index}: returned normally")
        return 0
    unknown = [f for f in args.functions if f not in FUNCTIONS]
    if unknown:
        p.error(f"unknown function(s) {unknown}; known: {', '.join(FUNCTIONS)}")
    total = 0
    for function in args.functions or list(FUNCTIONS):
        total += len(supervise(args, function))
    return 1 if total else 0


if __name__ == "__main__":
    sys.exit(main())
