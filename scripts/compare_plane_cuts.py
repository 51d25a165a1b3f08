#!/usr/bin/env python3
# Compares two skullcut binaries on a list of planar cuts: each cut's above/below files byte for byte
# (SHA-256) and its report.json with timings_ms dropped and the diagnostics object folded into the top
# level (so a report from before and after the diagnostics moved compares equal). A refusal must be the
# same refusal. Usage:
#   scripts/compare_plane_cuts.py OLD_SKULLCUT NEW_SKULLCUT CUTS.txt   (JOBS=2 by default)
# CUTS.txt: one cut a line, "MESH RHO PX,PY,PZ NX,NY,NZ" (MESH a file or a named input such as skull);
# scripts/property_test_planes.cpp prints the property test's cuts in that form.
import hashlib, json, os, subprocess, sys, tempfile, concurrent.futures as cf
old, new, cuts = sys.argv[1], sys.argv[2], sys.argv[3]
jobs = int(os.environ.get('JOBS', '2'))
lines = [l.split() for l in open(cuts) if l.strip()]
work = tempfile.mkdtemp(prefix='compare-plane-cuts-')
env = dict(os.environ)
def norm(j):
    if isinstance(j, dict):
        out = {}
        for k, v in j.items():
            if k in ('timings_ms',): continue
            if k == 'diagnostics' and isinstance(v, dict):
                out.update(norm(v)); continue
            out[k] = norm(v)
        return out
    if isinstance(j, list): return [norm(x) for x in j]
    return j
def run(binary, i, l, tag):
    d = f'{work}/{i}-{tag}'
    mesh, rho, p, n = l
    r = subprocess.run([binary, 'cut-plane', mesh, '--point', p, '--normal', n, '--rho', rho, '-o', d],
                       capture_output=True, env=env, text=True)
    files = {}
    if os.path.isdir(d):
        for f in sorted(os.listdir(d)):
            data = open(f'{d}/{f}', 'rb').read()
            if f == 'report.json':
                files[f] = json.dumps(norm(json.loads(data)), sort_keys=True)
            else:
                files[f] = hashlib.sha256(data).hexdigest()
        subprocess.run(['rm', '-rf', d])
    return r.returncode, (r.stderr.strip() if r.returncode else ''), files
def one(i):
    l = lines[i]
    a = run(old, i, l, 'old'); b = run(new, i, l, 'new')
    return i, a, b
same = diff = refused = 0
with cf.ThreadPoolExecutor(jobs) as ex:
    for i, a, b in ex.map(one, range(len(lines))):
        if a == b:
            same += 1
            refused += a[0] != 0
        else:
            diff += 1
            print('DIFF', i, ' '.join(lines[i]), a[0], b[0], a[1][:200], b[1][:200],
                  [k for k in set(a[2]) | set(b[2]) if a[2].get(k) != b[2].get(k)], flush=True)
print(f'{len(lines)} cuts: {same} identical ({refused} of them refused the same way), {diff} differ')
os.rmdir(work)
sys.exit(1 if diff else 0)
