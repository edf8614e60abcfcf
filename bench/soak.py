#!/usr/bin/env python3
"""Soak of a running flexascentd (bench/soak.sh starts one): CLIENTS threads for SECONDS, each
submitting a job, polling it to its end, reading its results (JSON, and every fifth time CSV
and a figure), again and again, on keep-alive connections.  Every SAMPLE seconds the daemon's
RSS is read from /proc/PID/status.  Prints one line a sample, then the least-squares slope of
RSS over time (MB per hour, and % of the mean per hour) over the second half (the first half
is the warm-up: caches, arenas, the job index filling up to the retention limit), and the
counts of requests and errors.  Figures, not assertions.

  soak.py PORT PID CLIENTS SECONDS BODYFILE [SAMPLE]
"""
import http.client
import json
import sys
import threading
import time

port, pid, clients, seconds = int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3]), float(sys.argv[4])
body = open(sys.argv[5], "rb").read()
sample = float(sys.argv[6]) if len(sys.argv) > 6 else 10.0
stop = time.monotonic() + seconds
lock = threading.Lock()
counts = {"requests": 0, "errors": 0, "jobs": 0}
errors = []


def note(ok, what=""):
    with lock:
        counts["requests"] += 1
        if not ok:
            counts["errors"] += 1
            if len(errors) < 10:
                errors.append(what)


def client(k):
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=60)
    n = 0
    while time.monotonic() < stop:
        try:
            conn.request("POST", "/processes/flight/execution", body,
                         {"Content-Type": "application/json", "Prefer": "respond-async"})
            r = conn.getresponse()
            data = r.read()
            note(r.status == 201, "POST %d %s" % (r.status, data[:120]))
            if r.status != 201:
                time.sleep(0.5)
                continue
            jid = json.loads(data)["jobID"]
            st = "accepted"
            while st in ("accepted", "running") and time.monotonic() < stop + 30:
                time.sleep(0.2)
                conn.request("GET", "/jobs/" + jid)
                r = conn.getresponse()
                d = r.read()
                note(r.status == 200, "GET job %d" % r.status)
                st = json.loads(d).get("status", "?") if r.status == 200 else "?"
            paths = ["/jobs/%s/results" % jid]
            if n % 5 == 0:
                paths += ["/jobs/%s/results?format=csv&stride=5" % jid,
                          "/jobs/%s/figures/trajectory.png?width=320&height=240" % jid]
            for p in paths:
                conn.request("GET", p)
                r = conn.getresponse()
                r.read()
                note(r.status == 200, "GET %s %d" % (p, r.status))
            with lock:
                counts["jobs"] += 1
            n += 1
        except (OSError, http.client.HTTPException, ValueError) as e:
            note(False, "%s: %s" % (type(e).__name__, e))
            conn.close()
            conn = http.client.HTTPConnection("127.0.0.1", port, timeout=60)
            time.sleep(0.5)
    conn.close()


def rss_mb():
    with open("/proc/%d/status" % pid) as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    return float("nan")


threads = [threading.Thread(target=client, args=(k,), daemon=True) for k in range(clients)]
t0 = time.monotonic()
for t in threads:
    t.start()
samples = []
while time.monotonic() < stop:
    time.sleep(min(sample, max(0.0, stop - time.monotonic())))
    t = time.monotonic() - t0
    r = rss_mb()
    samples.append((t, r))
    with lock:
        c = dict(counts)
    print("t %6.0f s  RSS %7.1f MB  jobs %6d  requests %7d  errors %d" % (t, r, c["jobs"], c["requests"], c["errors"]),
          flush=True)
for t in threads:
    t.join(timeout=90)
half = [s for s in samples if s[0] >= samples[-1][0] / 2] if samples else []
if len(half) >= 2:
    n = len(half)
    mt = sum(s[0] for s in half) / n
    mr = sum(s[1] for s in half) / n
    slope = sum((s[0] - mt) * (s[1] - mr) for s in half) / sum((s[0] - mt) ** 2 for s in half)
    print("RSS slope over the second half (%d samples, %.0f..%.0f s): %+.2f MB/h = %+.1f %% of the mean %.1f MB per hour"
          % (n, half[0][0], half[-1][0], slope * 3600, 100 * slope * 3600 / mr, mr))
    print("RSS first/last sample of the second half: %.1f / %.1f MB (%+.1f %%)"
          % (half[0][1], half[-1][1], 100 * (half[-1][1] - half[0][1]) / half[0][1]))
print("clients %d, %.0f s: %d jobs, %d requests, %d errors%s" % (
    clients, seconds, counts["jobs"], counts["requests"], counts["errors"],
    ("; first: " + " | ".join(errors)) if errors else ""))
