#!/usr/bin/python3
"""Debian's OWSLib (python3-owslib 0.27) against the daemon, with its default headers.

  owslib_client.py URL TOKEN_URL TOKEN

Processes(URL) reads the landing page (OWSLib sends Accept: */*: the daemon must answer JSON,
not the browser UI), then conformance, the process list, the flight process's description and
api() (which follows the landing page's service-desc link of type
application/vnd.oai.openapi+json;version=3.0).  OWSLib 0.27 has no execute or job calls
(owslib/ogcapi/processes.py: processes() and process() only), so execution is not driven
through it.  Last, a daemon with a token through OWSLib's headers argument.

Prints "ok NAME" / "FAIL NAME: why" lines (run.sh counts them).
"""
import json
import sys
import urllib.request

from owslib.ogcapi.processes import Processes

URL, TOKEN_URL, TOKEN = sys.argv[1:4]
failures = 0


def check(name, cond, why=""):
    global failures
    if cond:
        print("ok   owslib: " + name, flush=True)
    else:
        failures += 1
        print("FAIL owslib: %s: %s" % (name, str(why)[:500]), flush=True)


def attempt(name, f):
    try:
        return f()
    except Exception as e:  # an OWSLib call that raises is a failure of the daemon's answer
        check(name, False, "%s: %s" % (type(e).__name__, e))
        return None


p = attempt("Processes(url) reads the landing page", lambda: Processes(URL + "/"))
if p is not None:
    check("landing page: JSON with the OGC links", isinstance(p.response, dict) and
          {l["rel"] for l in p.links} >= {"service-desc", "http://www.opengis.net/def/rel/ogc/1.0/conformance",
                                          "http://www.opengis.net/def/rel/ogc/1.0/processes"},
          p.response if not isinstance(p.response, dict) else [l["rel"] for l in p.links])
    conf = attempt("conformance()", p.conformance)
    if conf is not None:
        check("conformance: OGC API - Processes core and job-list",
              "http://www.opengis.net/spec/ogcapi-processes-1/1.0/conf/core" in conf.get("conformsTo", [])
              and "http://www.opengis.net/spec/ogcapi-processes-1/1.0/conf/job-list" in conf["conformsTo"], conf)
    procs = attempt("processes()", p.processes)
    if procs is not None:
        ids = [x.get("id") for x in procs.get("processes", [])]
        check("processes: flight is listed", "flight" in ids, ids)
        for pid in ids:
            d = attempt("process(%r)" % pid, lambda pid=pid: p.process(pid))
            if d is not None:
                check("process(%r): a description with inputs, outputs and an example" % pid,
                      d.get("id") == pid and d.get("inputs") and d.get("outputs") and
                      isinstance(d.get("example", {}).get("inputs"), dict), sorted(d))
    api = attempt("api() finds the service-desc link", p.api)
    if api is not None:
        with urllib.request.urlopen(URL + "/api") as r:
            direct = json.load(r)
        check("api(): the OpenAPI document (3.0.3 variant of GET /api)",
              api.get("openapi") == "3.0.3" and dict(api, openapi="3.1.0") == direct, api.get("openapi"))
        check("api(): it describes the flight process's execution",
              "post" in api.get("paths", {}).get("/processes/flight/execution", {}))

# OWSLib keeps its default headers in a module-level dict that headers= updates in place, so
# the token is given last.
t = attempt("Processes(token daemon, headers={Authorization}) reads the landing page",
            lambda: Processes(TOKEN_URL + "/", headers={"Authorization": "Bearer " + TOKEN}))
if t is not None:
    procs = attempt("token daemon: processes() with the token", t.processes)
    check("token daemon: processes() with the token lists flight",
          procs is not None and "flight" in [x.get("id") for x in procs.get("processes", [])])
    t.headers = {"User-Agent": "OWSLib"}
    try:
        t.processes()
        check("token daemon: processes() without the token is refused", False, "no error")
    except RuntimeError as e:
        body = json.loads(str(e))
        check("token daemon: processes() without the token is refused (401 problem)",
              body.get("status") == 401 and body.get("type") == "/problems/unauthorized", body)

print("owslib: %d failed" % failures)
sys.exit(1 if failures else 0)
