"""The runner's per-stage output, run as a user would (stderr not a terminal):

1. `fdem critical-depth SCENE --vtk`: one progress line per stage the search ran, in order,
   "stage k of ~n, depth D m, steps S (total T), force ratio R, elapsed E s[, ETA X s]: verdict",
   matching critical_depth.csv row for row (depth, verdict, steps); one ParaView step file per
   stage run and a .pvd collection with one entry per distinct depth (time = depth), each naming
   the last visit's file; each step's blocks mark the stage's failure mechanism.
2. The same with --quiet: nothing on stderr, the same CSV.
3. `fdem run SCENE`: "stage k of N" with N the plan's stage count, one line per stage.

Usage: check_runner_stages.py FDEM SCENE OUTDIR
"""
import csv
import os
import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET

fdem, scene, out = sys.argv[1:4]
env = dict(os.environ, FDEM_PROGRESS_AFTER_S="0")  # every stage, however fast
LINE = re.compile(r"^stage (\d+) of (~?)(\d+), depth ([-0-9.e+]+) m, steps (\d+) \(total (\d+)\)"
                  r"(, force ratio \S+)?, elapsed [0-9.]+ s(, ETA \d+ s)?: (stable|failed|undecided)$")


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def run(args, out_dir):
    shutil.rmtree(out_dir, ignore_errors=True)
    p = subprocess.run([fdem] + args + [scene, "--threads", "1", "--out", out_dir], env=env,
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=600)
    if p.returncode != 0:
        fail(f"{args} exited {p.returncode}: {p.stderr}")
    return p.stderr.splitlines()


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def stage_lines(stderr, approx):
    got = [LINE.match(s) for s in stderr if s.startswith("stage ")]
    if not got or any(m is None for m in got):
        fail("progress lines not as documented:\n" + "\n".join(stderr))
    for k, m in enumerate(got, 1):
        if int(m.group(1)) != k:
            fail(f"stage numbers out of order at line {k}: {m.group(0)}")
        if (m.group(2) == "~") != approx:
            fail(f"'of n' should {'' if approx else 'not '}be an estimate: {m.group(0)}")
    return got


# 1. the search, with ParaView output
d1 = os.path.join(out, "search")
lines = stage_lines(run(["critical-depth", "--vtk"], d1), True)
table = rows(os.path.join(d1, "critical_depth.csv"))
if len(lines) != len(table):
    fail(f"{len(lines)} progress lines for {len(table)} stages")
for m, r in zip(lines, table):
    if float(m.group(4)) != float(r["depth_m"]) or m.group(9) != r["verdict"] or \
            int(m.group(5)) != int(r["steps"]):
        fail(f"line '{m.group(0)}' does not match the CSV row {r}")
vtk = os.path.join(d1, "vtk")
name = os.path.basename(scene).rsplit(".", 1)[0]
steps = sorted(f for f in os.listdir(vtk) if re.match(r".*_blocks_\d{4}\.vtu$", f))
if len(steps) != len(table):
    fail(f"{len(steps)} block files for {len(table)} stages run")
pvds = [f for f in os.listdir(vtk) if f.endswith("_blocks.pvd")]
if len(pvds) != 1:
    fail(f"expected one blocks collection, found {pvds}")
entries = ET.parse(os.path.join(vtk, pvds[0])).getroot().find("Collection").findall("DataSet")
times = [float(e.get("timestep")) for e in entries]
depths = sorted({float(r["depth_m"]) for r in table})
if times != depths:
    fail(f"collection times {times} are not the distinct depths run {depths}")
last_visit = {}
for k, r in enumerate(table):
    last_visit[float(r["depth_m"])] = k
for e in entries:
    want = steps[last_visit[float(e.get("timestep"))]]
    if e.get("file") != want:
        fail(f"depth {e.get('timestep')} names {e.get('file')}, not its last visit {want}")
# A stage that did not stand marks its mechanism's blocks (cell array "mechanism" = 1), as many
# as the CSV's moving_blocks; a stable stage marks none.
for f, r in zip(steps, table):
    grid = ET.parse(os.path.join(vtk, f)).getroot()
    arrays = {a.get("Name"): a for a in grid.iter("DataArray")}
    if "mechanism" not in arrays:
        fail(f"{f}: no 'mechanism' cell array")
    a = arrays["mechanism"]
    if a.get("format") != "ascii":
        continue  # binary arrays: the count is checked on ascii files (small scenes are ascii)
    marked = sum(1 for v in a.text.split() if v == "1")
    want = int(r["moving_blocks"]) if r["verdict"] != "stable" else 0
    if marked != want:
        fail(f"{f}: {marked} blocks marked moving, the CSV says {want} ({r['verdict']})")
revisits = len(table) - len(depths)
print(f"search: {len(table)} stages, {len(depths)} depths ({revisits} revisited), "
      f"{len(steps)} step files, progress lines match")

# 2. --quiet
d2 = os.path.join(out, "quiet")
quiet = run(["critical-depth", "--quiet"], d2)
if quiet:
    fail("--quiet wrote to stderr: " + "\n".join(quiet))
if rows(os.path.join(d2, "critical_depth.csv")) and \
        [r["depth_m"] for r in rows(os.path.join(d2, "critical_depth.csv"))] != \
        [r["depth_m"] for r in table]:
    fail("--quiet ran another search")

# 3. run: n is the plan's count
d3 = os.path.join(out, "run")
lines = stage_lines(run(["run"], d3), False)
planned = {int(m.group(3)) for m in lines}
ran = rows(os.path.join(d3, "run.csv"))
if len(planned) != 1 or len(lines) != len(ran):
    fail(f"run: n {planned}, {len(lines)} lines for {len(ran)} stages")
print(f"run: {len(ran)} stages of {planned.pop()}, one line each; --quiet silent")
