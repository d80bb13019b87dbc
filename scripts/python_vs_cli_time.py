#!/usr/bin/env python3
"""Interleaved A/B: `metrolux render` against metrolux.render in a fresh interpreter, same settings
and seeds. Prints the medians of each process's wall and CPU seconds (os.wait4 rusage), of the stats
record's timings.total, and the CPU of the Python render call alone against the CLI process's.

    python3 scripts/python_vs_cli_time.py [SCENE WIDTH HEIGHT RAYS]    (PAIRS=6 pairs by default)
"""
import json, os, pathlib, subprocess, sys, tempfile, time, statistics
ROOT = pathlib.Path(__file__).resolve().parents[1]
B = str(ROOT / "build" / "release" / "metrolux")
TMP = tempfile.mkdtemp()
args = sys.argv[1:] or ["cornell", "256", "192", "1000000"]
scene, w, h, rays = args
env = dict(os.environ, PYTHONPATH=str(ROOT / "build" / "release" / "python"))
py = ("import metrolux, json, sys, time; c0 = time.process_time(); r = metrolux.render(%r, width=%s, height=%s, rays=%s, seed=int(sys.argv[1]), stats=True);"
      "t = r['stats']['timings']; t['call_cpu'] = time.process_time() - c0; print(json.dumps(t))" % (scene, w, h, rays))
def run(cmd):
    t0 = time.monotonic()
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, env=env, text=True)
    out = p.stdout.read()
    _, status, ru = os.wait4(p.pid, 0)
    return time.monotonic() - t0, ru.ru_utime + ru.ru_stime, out
res = {"cli": [], "py": []}
calls = []
for i in range(int(os.environ.get("PAIRS", 6))):
    seed = str(i + 1)
    order = ["cli", "py"] if i % 2 == 0 else ["py", "cli"]
    for kind in order:
        if kind == "cli":
            wall, cpu, _ = run([B, "render", scene, "-q", "--width", w, "--height", h, "--rays", rays, "--seed", seed,
                                "-o", TMP + "/t.exr", "--stats", TMP + "/t.json"])
            total = json.load(open(TMP + "/t.json"))["timings"]["total"]
        else:
            wall, cpu, out = run([sys.executable, "-c", py, seed])
            t = json.loads(out)
            total = t["total"]
            calls.append(t["call_cpu"])
        res[kind].append((wall, cpu, total))
for kind, rows in res.items():
    print(kind, "wall %.3f cpu %.3f total %.3f (medians of %d)" % tuple(
        [statistics.median(r[i] for r in rows) for i in range(3)] + [len(rows)]))
print("py/cli: wall %.4f cpu %.4f total %.4f" % tuple(
    statistics.median(p[i] for p in res["py"]) / statistics.median(c[i] for c in res["cli"]) for i in range(3)))
print("python: CPU of the render call alone %.3f s (median); CLI process CPU %.3f s: ratio %.4f" % (
    statistics.median(calls), statistics.median(c[1] for c in res["cli"]),
    statistics.median(calls) / statistics.median(c[1] for c in res["cli"])))
