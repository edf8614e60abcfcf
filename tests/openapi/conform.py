#!/usr/bin/python3
"""The daemon against its own OpenAPI document (GET /api), both ways.

  conform.py URL TOKEN_URL TOKEN CLI WORK_DIR REPO  (tests/openapi/run.sh starts the daemons)

1. The document itself: OpenAPI 3.1.0 (3.0.3 with ?version=3.0, otherwise the same bytes;
   that one valid against the official OpenAPI 3.0 schema, Debian's openapi-specification),
   every $ref resolves, every operation has responses with descriptions, path parameters
   declared and used alike, every schema a valid JSON Schema 2020-12 that keeps to the
   keywords OpenAPI 3.0 and 3.1 read alike (so the 3.0 variant is honest).
2. Every answer of the daemon -- success and error, on every documented operation -- is
   checked against the document: its status must be documented for that operation (or fall
   under `default`), its Content-Type one of that response's media types, its required headers
   present, and a JSON body valid against the response's schema (python3-jsonschema, Draft
   2020-12, $refs resolved inside the document).  Every documented operation must be probed
   and every status it documents observed (save the few listed in UNPROVOKED, with why).
3. The reverse: the route table of server/http.c and the document's paths are the same set
   (method and pattern), every process of GET /processes has its own two paths and is in
   ProcessID; every documented path answers 405 (with Allow = exactly the documented
   methods, plus HEAD with GET) to every other method, paths the document does not list answer
   404, and the token daemon asks for the token exactly on the operations whose `security`
   is not empty.
4. The job spec's schema against the validator (`flexascent validate`, the parser the daemon
   runs): the examples validate; removing a required member, adding an unknown one or giving
   a member the wrong type is refused by both; removing an optional member is accepted by
   both.

Prints "ok NAME" / "FAIL NAME: why" lines (run.sh counts them).
"""
import copy
import http.client
import json
import os
import re
import subprocess
import sys
import threading
import time
import urllib.parse

import jsonschema

URL, TOKEN_URL, TOKEN, CLI, WORK, ROOT = sys.argv[1:7]
failures = 0


def ok(name):
    print("ok   " + name, flush=True)


def fail(name, why):
    global failures
    failures += 1
    print("FAIL %s: %s" % (name, str(why)[:600]), flush=True)


def check(name, cond, why=""):
    if cond:
        ok(name)
    else:
        fail(name, why or "false")
    return cond


def request(base, method, path, headers=None, body=None, timeout=60, chunked=False):
    """(status, {lower-case header: value}, body bytes) of one request on its own connection.
    chunked: the body is sent in chunks of 64 KiB without a Content-Length (a body over the
    limit is then read before the 413, so the client can send it whole)."""
    u = urllib.parse.urlsplit(base)
    c = http.client.HTTPConnection(u.hostname, u.port, timeout=timeout)
    h = dict(headers or {})
    if body is not None and not isinstance(body, bytes):
        body = json.dumps(body).encode()
    if body is not None and "Content-Type" not in h:
        h["Content-Type"] = "application/json"
    if chunked:
        pieces = [body[i:i + 65536] for i in range(0, len(body), 65536)]
        c.request(method, path, body=iter(pieces), headers=h, encode_chunked=True)
    else:
        c.request(method, path, body=body, headers=h)
    r = c.getresponse()
    data = r.read()
    hdrs = {k.lower(): v for k, v in r.getheaders()}
    c.close()
    return r.status, hdrs, data


# ------------------------------------------------------------------------------------------
# 1. The document
# ------------------------------------------------------------------------------------------
st, hd, raw = request(URL, "GET", "/api")
doc = json.loads(raw)
st30, hd30, raw30 = request(URL, "GET", "/api?version=3.0")
check("document: openapi 3.1.0, served as the OpenAPI 3.1 media type",
      doc.get("openapi") == "3.1.0" and hd.get("content-type") == "application/vnd.oai.openapi+json;version=3.1",
      (doc.get("openapi"), hd.get("content-type")))
doc30 = json.loads(raw30)
check("document: ?version=3.0 is the same document as OpenAPI 3.0.3",
      doc30.get("openapi") == "3.0.3" and dict(doc30, openapi="3.1.0") == doc
      and hd30.get("content-type") == "application/vnd.oai.openapi+json;version=3.0")
# the official schema of OpenAPI 3.0 (Debian's openapi-specification; it has none of 3.1):
# the 3.0.3 variant validated against it; the 3.1.0 one differs only in its version string
OAS30 = "/usr/share/openapi-specification/schemas/v3.0/schema.json"
meta = json.load(open(OAS30))
errs = sorted(jsonschema.Draft4Validator(meta).iter_errors(doc30), key=lambda e: list(e.absolute_path))
check("document: the 3.0.3 variant is valid against the official OpenAPI 3.0 schema (%s)" % OAS30,
      not errs, ["%s: %s" % ("/".join(map(str, e.absolute_path)), e.message[:200]) for e in errs[:3]])
check("document: info.version is the daemon's version",
      doc["info"]["version"] == json.loads(request(URL, "GET", "/health")[2])["version"])

METHODS = ["get", "put", "post", "delete", "options", "head", "patch", "trace"]


def resolve(ref):
    assert ref.startswith("#/"), ref
    node = doc
    for part in ref[2:].split("/"):
        node = node[part.replace("~1", "/").replace("~0", "~")]
    return node


def walk(node, path=""):
    if isinstance(node, dict):
        yield path, node
        for k, v in node.items():
            yield from walk(v, path + "/" + k)
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from walk(v, path + "/" + str(i))


bad_refs = []
for where, node in walk(doc):
    if "$ref" in node:
        try:
            resolve(node["$ref"])
        except Exception:
            bad_refs.append("%s -> %s" % (where, node["$ref"]))
        if set(node) != {"$ref"}:
            bad_refs.append("%s: siblings of $ref (3.0 ignores them): %s" % (where, sorted(node)))
check("document: every $ref resolves and stands alone", not bad_refs, bad_refs[:5])

ops = []  # (method, template, operation)
problems = []
op_ids = set()
for template, item in doc["paths"].items():
    names = re.findall(r"\{([^}]+)\}", template)
    for m, op in item.items():
        if m not in METHODS:
            problems.append("%s: %s is not a method" % (template, m))
            continue
        ops.append((m.upper(), template, op))
        if not op.get("responses"):
            problems.append("%s %s: no responses" % (m, template))
        for code, r in op.get("responses", {}).items():
            r = resolve(r["$ref"]) if "$ref" in r else r
            if not r.get("description"):
                problems.append("%s %s %s: no description" % (m, template, code))
            if code != "default" and not re.fullmatch(r"[1-5][0-9][0-9]", code):
                problems.append("%s %s: status %s" % (m, template, code))
        if op.get("operationId") in op_ids or not op.get("operationId"):
            problems.append("%s %s: operationId missing or repeated" % (m, template))
        op_ids.add(op.get("operationId"))
        params = [resolve(p["$ref"]) if "$ref" in p else p for p in item.get("parameters", []) + op.get("parameters", [])]
        declared = sorted(p["name"] for p in params if p["in"] == "path")
        if declared != sorted(names):
            problems.append("%s %s: path parameters %s declared as %s" % (m, template, names, declared))
check("document: every operation has responses (described, valid statuses), a unique "
      "operationId and its path parameters declared", not problems and ops, problems[:5])

# every schema: valid JSON Schema 2020-12, within the keywords OpenAPI 3.0 and 3.1 share
COMMON = {"type", "properties", "required", "additionalProperties", "items", "enum", "minimum",
          "maximum", "minItems", "maxItems", "minLength", "maxLength", "pattern", "format",
          "description", "title", "default", "allOf", "anyOf", "oneOf", "not", "$ref",
          "minProperties", "maxProperties", "uniqueItems", "multipleOf"}
schemas = []
for where, node in walk(doc):
    if where.startswith("/components/schemas/") and where.count("/") == 3:
        schemas.append((where, node))
    elif "schema" in node and isinstance(node["schema"], dict) and "/properties/" not in where:
        schemas.append((where + "/schema", node["schema"]))
bad = []


def subset(s, where):
    if not isinstance(s, dict):
        bad.append("%s: not an object" % where)
        return
    extra = set(s) - COMMON
    if extra:
        bad.append("%s: keywords %s" % (where, sorted(extra)))
    if "type" in s and not isinstance(s["type"], str):
        bad.append("%s: type %r (3.0 takes one type name)" % (where, s["type"]))
    if s.get("type") == "null":
        bad.append("%s: type null" % where)
    for k, v in s.get("properties", {}).items():
        subset(v, where + "/properties/" + k)
    for k in ("items", "not"):
        if k in s:
            subset(s[k], where + "/" + k)
    if isinstance(s.get("additionalProperties"), dict):
        subset(s["additionalProperties"], where + "/additionalProperties")
    for k in ("allOf", "anyOf", "oneOf"):
        for i, v in enumerate(s.get(k, [])):
            subset(v, "%s/%s/%d" % (where, k, i))


for where, s in schemas:
    try:
        jsonschema.Draft202012Validator.check_schema(s)
    except jsonschema.SchemaError as e:
        bad.append("%s: %s" % (where, e.message))
    subset(s, where)
check("document: %d schemas, each valid Draft 2020-12 within the keywords of OpenAPI 3.0 "
      "and 3.1" % len(schemas), not bad and len(schemas) > 40, bad[:5])

schemes = doc["components"]["securitySchemes"]
sec_bad = [r for _, _, op in ops for req in op.get("security", doc.get("security", [])) for r in req
           if r not in schemes]
check("document: every security requirement names a scheme", not sec_bad, sec_bad)


# ------------------------------------------------------------------------------------------
# 2. Answers against the document
# ------------------------------------------------------------------------------------------
def validator(schema):
    return jsonschema.Draft202012Validator(schema, resolver=jsonschema.RefResolver("", doc))


def template_regex(t):
    return re.compile("^" + re.sub(r"\\\{[^}]+\\\}", "[^/]+", re.escape(t)) + "$")


TEMPLATES = sorted(doc["paths"], key=lambda t: (t.count("{"), t))  # concrete paths first


def find_template(path):
    p = urllib.parse.urlsplit(path).path
    for t in TEMPLATES:
        if template_regex(t).match(p):
            return t
    return None


def media_matches(got, key):
    g = [x.strip().lower() for x in got.split(";")]
    k = [x.strip().lower() for x in key.split(";")]
    return g[0] == k[0] and all(x in g[1:] for x in k[1:])


seen = {}  # (METHOD, template) -> set of statuses
# the refusals any route may give, which `default` covers (guard.c, out of memory, the store):
# every other status an operation answers must be listed for it
DEFAULT_ONLY = {403, 421, 431, 500, 503}


def conform(name, response, status, hdrs, body):
    """Check one answer against a response object of the document."""
    r = resolve(response["$ref"]) if "$ref" in response else response
    why = []
    for h, spec in r.get("headers", {}).items():
        if spec.get("required") and h.lower() not in hdrs:
            why.append("header %s missing" % h)
        elif h.lower() in hdrs and "schema" in spec:
            v = hdrs[h.lower()]
            if spec["schema"].get("type") == "integer":
                v = int(v) if v.isdigit() else v
            errs = [e.message for e in validator(spec["schema"]).iter_errors(v)]
            if errs:
                why.append("header %s: %s" % (h, errs[0]))
    content = r.get("content")
    ctype = hdrs.get("content-type", "")
    if content:
        keys = [k for k in content if media_matches(ctype, k)]
        if not keys:
            why.append("Content-Type %r is not one of %s" % (ctype, list(content)))
        else:
            schema = content[keys[0]].get("schema")
            essence = ctype.split(";")[0].strip()
            if schema is not None and (essence.endswith("/json") or essence.endswith("+json")):
                try:
                    inst = json.loads(body)
                except ValueError as e:
                    why.append("body is not JSON: %s" % e)
                else:
                    errs = sorted(validator(schema).iter_errors(inst), key=lambda e: list(e.absolute_path))
                    why += ["body%s: %s" % ("".join("[%r]" % p for p in e.absolute_path), e.message[:200])
                            for e in errs[:3]]
                    if isinstance(inst, dict) and essence.endswith("problem+json") and inst.get("status") != status:
                        why.append("problem status %s != %s" % (inst.get("status"), status))
            elif essence == "image/png" and not body.startswith(b"\x89PNG\r\n\x1a\n"):
                why.append("not a PNG")
    elif body and status != 204:
        why.append("a body where the document gives no content")
    if why:
        fail(name, "; ".join(why))
    else:
        ok(name)


def probe(name, method, path, want, headers=None, body=None, base=None, chunked=False):
    """One request: the status must be `want` and the answer must conform to the document."""
    base = base or URL
    status, hdrs, data = request(base, method, path, headers, body, chunked=chunked)
    if status != want:
        fail(name, "status %d, expected %d: %s" % (status, want, data[:300]))
        return status, hdrs, data
    t = find_template(path)
    if t is None:
        conform(name + " (404 of a path the document does not list)",
                doc["components"]["responses"]["NotFound"], status, hdrs, data)
        return status, hdrs, data
    item = doc["paths"][t]
    m = method.lower()
    if m == "head" and "head" not in item and "get" in item:
        m = "get"
        data = None
    if m not in item:
        conform(name + " (405 of %s)" % t, doc["components"]["responses"]["MethodNotAllowed"], status, hdrs, data)
        documented = [x.upper() for x in item if x in METHODS]
        if "GET" in documented:
            documented.append("HEAD")
        allow = sorted(x.strip() for x in hdrs.get("allow", "").split(","))
        check(name + ": Allow lists exactly the documented methods", allow == sorted(documented),
              (allow, sorted(documented)))
        return status, hdrs, data
    responses = item[m]["responses"]
    seen.setdefault((m.upper(), t), set()).add(status)
    resp = responses.get(str(status)) or responses.get("default")
    if resp is None or (str(status) not in responses and status not in DEFAULT_ONLY):
        fail(name, "status %d is not documented for %s %s" % (status, m.upper(), t))
    elif data is None:
        ok(name)
    else:
        conform("%s (%s %s %d)" % (name, m.upper(), t, status), resp, status, hdrs, data)
    return status, hdrs, data


def wait_status(job, want, seconds, base=None):
    end = time.time() + seconds
    while time.time() < end:
        s = json.loads(request(base or URL, "GET", "/jobs/" + job)[2]).get("status")
        if s == want:
            return True
        if s in ("successful", "failed", "dismissed"):
            return False
        time.sleep(0.05)
    return False


example = json.loads(subprocess.run([CLI, "example"], check=True, capture_output=True).stdout)
rigid = json.loads(subprocess.run([CLI, "example", "rigid"], check=True, capture_output=True).stdout)


def cli_valid(spec, tag):
    f = os.path.join(WORK, "spec-%s.json" % tag)
    with open(f, "w") as fh:
        json.dump(spec, fh)
    return subprocess.run([CLI, "validate", f], capture_output=True).returncode == 0


def variant(f):
    s = copy.deepcopy(example)
    f(s)
    return s


ALLOWABLES = {"factor_of_safety": 1.25, "line_load": [{"from": 0, "to": 180, "compression": 1e6}],
              "bending_moment": [{"from": 0, "to": 180, "value": 1e9}], "gimbal": 7, "q_alpha": 5000,
              "window": {"mach": [0.5, 2]}}
# a short flight with allowables (so that every figure, margins too, can be drawn)
short = variant(lambda s: (s["integration"].__setitem__("t_final", 2), s.__setitem__("allowables", ALLOWABLES)))
long_ = variant(lambda s: s["integration"].__setitem__("dt_max", 0.00002))
noliftoff = variant(lambda s: s["vehicle"]["propulsion"]["thrust"].__setitem__(
    "value", [v * 0.2 for v in s["vehicle"]["propulsion"]["thrust"]["value"]]))
failing = variant(lambda s: s["integration"].update({"dt_min": 0.0009, "rtol": 1e-13, "atol": 1e-14}))
ASYNC = {"Prefer": "respond-async"}
MISSING = "0b1d0e8a-0000-4000-8000-000000000000"

# capabilities
probe("landing page, no Accept", "GET", "/", 200)
probe("landing page, Accept */*", "GET", "/", 200, {"Accept": "*/*"})
probe("landing page, Accept application/json", "GET", "/", 200, {"Accept": "application/json"})
_, h, b = probe("landing page, a browser's Accept: the UI", "GET", "/", 200,
                {"Accept": "text/html,application/xhtml+xml,application/xml;q=0.9,*/*;q=0.8"})
check("a browser gets the HTML page", h.get("content-type", "").startswith("text/html") and b"<html" in b.lower())
probe("landing page, f=html", "GET", "/?f=html", 200)
probe("landing page, bad f", "GET", "/?f=xml", 400)
probe("landing page, HEAD", "HEAD", "/", 200)
probe("UI file", "GET", "/ui/app.js", 200)
probe("UI file, unknown", "GET", "/ui/nope.js", 404)
probe("API definition", "GET", "/api", 200)
probe("API definition 3.0", "GET", "/api?version=3.0", 200)
probe("API definition as application/json", "GET", "/api", 200, {"Accept": "application/json"})
_, h, _ = probe("API definition, Accept the 3.0 type", "GET", "/api", 200,
                {"Accept": "application/vnd.oai.openapi+json;version=3.0"})
check("Accept of the 3.0 type gets 3.0", h.get("content-type", "").endswith("version=3.0"), h.get("content-type"))
probe("API definition, bad version", "GET", "/api?version=2", 400)
probe("conformance", "GET", "/conformance", 200)
probe("processes", "GET", "/processes", 200)
_, _, pd = probe("process flight", "GET", "/processes/flight", 200)
probe("process, unknown", "GET", "/processes/nope", 404)
probe("health", "GET", "/health", 200)
probe("metrics", "GET", "/metrics", 200)
pdoc = json.loads(pd)
check("process description: the inputs are the job spec's top-level members",
      sorted(pdoc["inputs"]) == sorted(doc["components"]["schemas"]["FlightSpec"]["properties"]),
      (sorted(pdoc["inputs"]), sorted(doc["components"]["schemas"]["FlightSpec"]["properties"])))
fs = doc["components"]["schemas"]["FlightSpec"]


def schema_type(sch):
    """The JSON types a schema gives, in order: [type], or each anyOf alternative's (a process
    description names them the same way: {"type": T} or {"anyOf": [{"type": A}, ...]})."""
    while "$ref" in sch:
        sch = resolve(sch["$ref"])
    if "anyOf" in sch:
        return [t for alt in sch["anyOf"] for t in schema_type(alt)]
    return [sch.get("type")]


mism = [k for k, v in pdoc["inputs"].items() if k in fs["properties"] and
        ((v["minOccurs"] == 1) != (k in fs["required"]) or schema_type(v["schema"]) != schema_type(fs["properties"][k]))]
check("process description: each input's type and minOccurs agree with FlightSpec", not mism, mism)

# execution
_, h, b = probe("execute async", "POST", "/processes/flight/execution", 201, ASYNC, {"inputs": short})
OK = json.loads(b)["jobID"]
_, _, b = probe("execute async, rigid", "POST", "/processes/flight/execution", 201, ASYNC, {"inputs": rigid})
RIGID = json.loads(b)["jobID"]
probe("execute sync (the result document)", "POST", "/processes/flight/execution", 200, None,
      {"inputs": short, "response": "document", "outputs": {}})
probe("execute sync, the vehicle never lifts off", "POST", "/processes/flight/execution", 422, None, {"inputs": noliftoff})
probe("execute, bad JSON", "POST", "/processes/flight/execution", 400, None, b'{"inputs": ')
probe("execute, bad request", "POST", "/processes/flight/execution", 400, None, {"inputs": short, "extra": 1})
_, _, b = probe("execute, invalid spec", "POST", "/processes/flight/execution", 400, None,
                {"inputs": variant(lambda s: (s["vehicle"].__setitem__("length", -1), s.__setitem__("units", "XX")))})
check("invalid spec: every problem by path", {"vehicle.length", "units"} <= {e["path"] for e in json.loads(b).get("errors", [])}, b[:300])
probe("execute, not JSON", "POST", "/processes/flight/execution", 415, {"Content-Type": "text/plain"}, b"hello")
probe("execute, body over --body-max", "POST", "/processes/flight/execution", 413, None,
      b'{"inputs": "' + b"x" * (1 << 20) + b'"}', chunked=True)
probe("execute, unknown process", "POST", "/processes/nope/execution", 404, None, {"inputs": short})
probe("execute, unknown process, not JSON", "POST", "/processes/nope/execution", 415, {"Content-Type": "text/plain"}, b"x")
_, _, b = probe("execute async, never lifts off", "POST", "/processes/flight/execution", 201, ASYNC, {"inputs": noliftoff})
NOLIFT = json.loads(b)["jobID"]
_, _, b = probe("execute async, fails in flight", "POST", "/processes/flight/execution", 201, ASYNC, {"inputs": failing})
FAILING = json.loads(b)["jobID"]

# a synchronous request whose job is dismissed meanwhile: 410
def sync_dismissed(process, inputs):
    """A synchronous execution of `process` whose job is dismissed while the request waits:
    410; returns the dismissed job's ID (or None)."""
    answer = {}
    before = {j["jobID"] for j in json.loads(request(URL, "GET", "/jobs?limit=10000")[2])["jobs"]}

    def sync_long():
        answer["r"] = request(URL, "POST", "/processes/%s/execution" % process, None, {"inputs": inputs}, timeout=60)

    th = threading.Thread(target=sync_long)
    th.start()
    sync_job = None
    for _ in range(200):
        jobs = [j["jobID"] for j in json.loads(request(URL, "GET", "/jobs?status=accepted,running")[2])["jobs"]
                if j["jobID"] not in before and j["processID"] == process]
        if jobs:
            sync_job = jobs[0]
            break
        time.sleep(0.05)
    if sync_job:
        probe("dismiss the sync %s job" % process, "DELETE", "/jobs/" + sync_job, 200)
    th.join(60)
    if "r" in answer:
        s, h, b = answer["r"]
        t = "/processes/%s/execution" % process
        check("sync execute %s, dismissed meanwhile: 410" % process, s == 410, (s, b[:200]))
        if s == 410:
            seen.setdefault(("POST", t), set()).add(410)
            conform("sync execute %s, dismissed meanwhile (POST 410)" % process,
                    doc["paths"][t]["post"]["responses"]["410"], s, h, b)
    else:
        fail("sync execute %s, dismissed meanwhile" % process, "no answer")
    return sync_job


sync_dismissed("flight", long_)

# jobs
_, _, b = probe("execute async, long", "POST", "/processes/flight/execution", 201, ASYNC, {"inputs": long_})
LONG = json.loads(b)["jobID"]
check("long job runs", wait_status(LONG, "running", 30))
probe("job list", "GET", "/jobs", 200)
probe("job list, filtered", "GET", "/jobs?status=successful,failed&limit=5", 200)
probe("job list, bad parameters", "GET", "/jobs?limit=0&status=bogus", 400)
probe("status, running", "GET", "/jobs/" + LONG, 200)
probe("status, unknown", "GET", "/jobs/" + MISSING, 404)
probe("status, not a UUID", "GET", "/jobs/nope", 404)
probe("results, not ready", "GET", "/jobs/%s/results" % LONG, 404)
probe("figure, not ready", "GET", "/jobs/%s/figures/wind.png" % LONG, 404)
probe("dismiss, running", "DELETE", "/jobs/" + LONG, 200)
probe("dismiss, again", "DELETE", "/jobs/" + LONG, 200)
probe("dismiss, unknown", "DELETE", "/jobs/" + MISSING, 404)
probe("results, dismissed", "GET", "/jobs/%s/results" % LONG, 410)
probe("figure, dismissed", "GET", "/jobs/%s/figures/wind.png" % LONG, 410)
for job, want in [(OK, "successful"), (RIGID, "successful"), (NOLIFT, "failed"), (FAILING, "failed")]:
    check("job %s ends %s" % (job[:8], want), wait_status(job, want, 60))
probe("status, successful", "GET", "/jobs/" + OK, 200)
probe("status, failed", "GET", "/jobs/" + FAILING, 200)
probe("results", "GET", "/jobs/%s/results" % OK, 200)
probe("results, rigid", "GET", "/jobs/%s/results" % RIGID, 200)
probe("results, failed flight: its partial history", "GET", "/jobs/%s/results" % FAILING, 200)
probe("results, never flew", "GET", "/jobs/%s/results" % NOLIFT, 422)
probe("results as CSV", "GET", "/jobs/%s/results?format=csv&variables=t,altitude" % OK, 200)
probe("results as CSV (f)", "GET", "/jobs/%s/results?f=csv&stride=5" % OK, 200)
probe("results, selected and decimated", "GET", "/jobs/%s/results?variables=altitude,mode_q&stride=3" % OK, 200)
probe("results, bad parameters", "GET", "/jobs/%s/results?format=xml&stride=0" % OK, 400)
probe("results, unknown variable", "GET", "/jobs/%s/results?variables=nope" % OK, 400)
probe("results, unknown job", "GET", "/jobs/%s/results" % MISSING, 404)
for fig in doc["components"]["schemas"]["FlightFigureName"]["enum"]:
    probe("figure " + fig, "GET", "/jobs/%s/figures/%s?width=320&height=240" % (OK, fig), 200)
probe("figure, every parameter", "GET", "/jobs/%s/figures/deformed.png?width=200&height=150&time=1&exaggeration=50" % OK, 200)
probe("figure, bending window", "GET", "/jobs/%s/figures/bending.png?t0=0&t1=2&normalize=true" % OK, 200)
probe("figure, bad parameters", "GET", "/jobs/%s/figures/wind.png?width=1&time=x&normalize=2" % OK, 400)
probe("figure, unknown", "GET", "/jobs/%s/figures/nope.png" % OK, 404)
probe("figure, needs modes (rigid job)", "GET", "/jobs/%s/figures/modes.png" % RIGID, 400)
probe("figure, unknown job", "GET", "/jobs/%s/figures/wind.png" % MISSING, 404)
probe("figure, never flew", "GET", "/jobs/%s/figures/wind.png" % NOLIFT, 422)

# ------------------------------------------------------------------------------------------
# The campaign process: a campaign of two synthetic members of the short flight (t_final 2 s,
# allowables: every campaign figure can be drawn), one azimuth, a small bootstrap
# ------------------------------------------------------------------------------------------
camp_example = json.loads(subprocess.run([CLI, "campaign", "example"], check=True, capture_output=True).stdout)


def campaign(base, count=2):
    c = copy.deepcopy(camp_example)
    c.update({"name": "conform", "base": base, "members": {"synthetic": {"count": count, "seed": 1}},
              "azimuths": [90], "outputs": {"worst": 1, "bootstrap": 10}})
    return c


# the assessment window from lift-off: a 2 s flight never reaches Mach 0.5 (ALLOWABLES' window),
# and the margin histogram needs margins
camp = campaign(variant(lambda s: (s["integration"].__setitem__("t_final", 2),
                                   s.__setitem__("allowables", dict(ALLOWABLES, window={"mach": [0, 2]})))))
camp_long = campaign(long_)
# every member kind (a sounding's qc, a pair's statistics), the fixtures of tests/fixtures/wind
WF = os.path.join(ROOT, "tests", "fixtures", "wind")
WIND_TABLE = {"altitude": [0, 10000, 30000], "speed": [5, 30, 10], "direction": [270, 260, 250]}


def fixture(name):
    return open(os.path.join(WF, name)).read()


rich = copy.deepcopy(camp)
rich.update({"seed": 3, "outputs": {"worst": 1, "flights": [0], "bootstrap": 10}, "members": [
    {"synthetic": {"count": 2, "seed": 1, "name": "s", "model": "von_karman", "poe": 1e-3, "scale_length": 2500,
                   "top": 30000, "spacing": 30}},
    {"winds": [{"name": "w", "wind": WIND_TABLE}]},
    {"soundings": [fixture("uwyo_oun.txt"), {"name": "e", "text": fixture("esc_two.cls"), "format": "esc", "index": 1}]},
    {"igra": {"text": fixture("igra_usm00072357.txt"), "year": 2011, "month": 5, "hour": 12}},
    {"pairs": [{"name": "p", "hours": 3.5, "first": WIND_TABLE, "second": dict(WIND_TABLE, speed=[6, 32, 12])}]}]})
design = dict(copy.deepcopy(rich), members={"design": {
    "name": "d", "ref_altitudes": [10000, 12000], "wavelengths": [100], "directions": [0, 180], "ref_speed": 250,
    "gust_amplitude": 30, "shear_1km": 80}})
_, _, pd = probe("process campaign", "GET", "/processes/campaign", 200)
cdesc = json.loads(pd)
cs = doc["components"]["schemas"]["CampaignSpec"]
check("campaign description: the inputs are the campaign spec's top-level members",
      sorted(cdesc["inputs"]) == sorted(cs["properties"]), (sorted(cdesc["inputs"]), sorted(cs["properties"])))
mism = [k for k, v in cdesc["inputs"].items() if k in cs["properties"] and
        ((v["minOccurs"] == 1) != (k in cs["required"]) or schema_type(v["schema"]) != schema_type(cs["properties"][k]))]
check("campaign description: each input's type and minOccurs agree with CampaignSpec", not mism, mism)
check("campaign description: its example is `flexascent campaign example`", cdesc["example"]["inputs"] == camp_example)

CEXEC = "/processes/campaign/execution"
_, h, b = probe("campaign execute async", "POST", CEXEC, 201, ASYNC, {"inputs": camp})
CAMP = json.loads(b)["jobID"]
check("campaign status info: processID campaign, members {done, total 2}",
      json.loads(b)["processID"] == "campaign" and json.loads(b)["members"]["total"] == 2, b[:300])
_, _, b = probe("campaign execute async, every member kind", "POST", CEXEC, 201, ASYNC, {"inputs": rich})
RICH = json.loads(b)["jobID"]
_, _, b = probe("campaign execute sync (the campaign result)", "POST", CEXEC, 200, None, {"inputs": camp})
sync_camp = json.loads(b)
check("campaign sync result: both members, their statistics",
      sync_camp["format"] == "flexascent-campaign" and len(sync_camp["members"]) == 2
      and sync_camp["statistics"]["members"] == 2, b[:300])
probe("campaign execute, bad JSON", "POST", CEXEC, 400, None, b'{"inputs": [')
probe("campaign execute, bad request", "POST", CEXEC, 400, None, {"inputs": camp, "extra": 1})
bad_camp = copy.deepcopy(camp)
bad_camp["members"]["synthetic"]["count"] = 0
bad_camp["base"]["vehicle"]["length"] = -1
_, _, b = probe("campaign execute, invalid spec", "POST", CEXEC, 400, None, {"inputs": bad_camp})
paths = {e["path"] for e in json.loads(b).get("errors", [])}
check("invalid campaign: every problem by path", {"members.synthetic.count", "base.vehicle.length"} <= paths, paths)
probe("campaign execute, not JSON", "POST", CEXEC, 415, {"Content-Type": "text/plain"}, b"hello")
probe("campaign execute, body over --body-max", "POST", CEXEC, 413, None,
      b'{"inputs": "' + b"x" * (1 << 20) + b'"}', chunked=True)
CAMP_DISMISSED = sync_dismissed("campaign", camp_long)

check("campaign job ends successful", wait_status(CAMP, "successful", 120))
_, _, b = probe("campaign status, successful", "GET", "/jobs/" + CAMP, 200)
st = json.loads(b)
check("campaign status: members done = total = 2, progress 100",
      st.get("members") == {"done": 2, "total": 2} and st["progress"] == 100 and st["processID"] == "campaign", st)
_, _, b = probe("campaign results", "GET", "/jobs/%s/results" % CAMP, 200)
res = json.loads(b)
errs = [e.message for e in validator({"$ref": "#/components/schemas/CampaignResult"}).iter_errors(res)]
check("campaign results: a CampaignResult with both members", not errs and len(res["members"]) == 2, errs[:3])
strip = lambda r: json.dumps(dict(r, timing=None, flights=[dict(f, result=None) for f in r["flights"]]), sort_keys=True)
check("campaign results: the async job's document is the sync one's (but timing)", strip(res) == strip(sync_camp))
check("campaign of every member kind ends successful", wait_status(RICH, "successful", 120))
_, _, b = probe("campaign results, every member kind", "GET", "/jobs/%s/results" % RICH, 200)
res = json.loads(b)
check("campaign results, every member kind: 9 rows, a sounding's qc, a synthetic seed, pair statistics",
      len(res["members"]) == 9 and any("qc" in m for m in res["members"]) and any("seed" in m for m in res["members"])
      and res["statistics"]["pairs"]["n"] == 1, b[:300])
_, h, b = probe("campaign results as CSV (the member table)", "GET", "/jobs/%s/results?format=csv" % CAMP, 200)
check("campaign member table: text/csv, a header and a row per member",
      h.get("content-type", "").startswith("text/csv") and len(b.decode().strip().splitlines()) == 3, b[:300])
_, _, b = probe("campaign results, variables refused", "GET", "/jobs/%s/results?variables=t&stride=2" % CAMP, 400)
check("campaign results, variables and stride named", {e["path"] for e in json.loads(b)["errors"]} == {"variables", "stride"}, b[:300])
for fig in doc["components"]["schemas"]["CampaignFigureName"]["enum"]:
    probe("campaign figure " + fig, "GET", "/jobs/%s/figures/%s?width=320&height=240" % (CAMP, fig), 200)
probe("campaign figure, bad parameters", "GET", "/jobs/%s/figures/exceedance.png?width=1" % CAMP, 400)
probe("campaign figure, a flight's figure", "GET", "/jobs/%s/figures/wind.png" % CAMP, 404)
probe("flight figure, a campaign's figure", "GET", "/jobs/%s/figures/exceedance.png" % OK, 404)
MSPEC = "/jobs/%s/members/%s/spec"
_, _, b = probe("member spec", "GET", MSPEC % (CAMP, 1), 200)
member = json.loads(b)
check("member spec: valid for flexascent validate, the base with member 1's wind at azimuth 90",
      cli_valid(member, "member") and member["vehicle"]["length"] == camp["base"]["vehicle"]["length"]
      and member["wind"] != camp["base"].get("wind") and member["wind"].get("flight_azimuth") == 90,
      (cli_valid(member, "member"), sorted(member["wind"])))
probe("member spec, index past the members", "GET", MSPEC % (CAMP, 2), 404)
probe("member spec, not an index", "GET", MSPEC % (CAMP, "x"), 404)
probe("member spec, a flight job", "GET", MSPEC % (OK, 0), 404)
probe("member spec, unknown job", "GET", MSPEC % (MISSING, 0), 404)
if CAMP_DISMISSED:
    probe("member spec, dismissed campaign", "GET", MSPEC % (CAMP_DISMISSED, 0), 410)
    probe("campaign results, dismissed", "GET", "/jobs/%s/results" % CAMP_DISMISSED, 410)
    _, _, b = probe("campaign status, dismissed", "GET", "/jobs/" + CAMP_DISMISSED, 200)
    check("dismissed campaign: status dismissed, members total 2", json.loads(b)["status"] == "dismissed"
          and json.loads(b)["members"]["total"] == 2, b[:300])

# a campaign that fails as a whole: stopped at --job-time-max (LIMIT_URL: --job-time-max 1)
LIMIT_URL = os.environ.get("LIMIT_URL")
if LIMIT_URL:
    _, _, b = probe("campaign execute sync, stopped at the run-time limit", "POST", CEXEC, 422, None,
                    {"inputs": camp_long}, base=LIMIT_URL)
    check("campaign stopped at the run-time limit: problem type campaign-failed",
          json.loads(b or b"{}").get("type", "").endswith("/problems/campaign-failed"), b[:300])
    _, _, b = probe("campaign execute async, to stop at the run-time limit", "POST", CEXEC, 201, ASYNC,
                    {"inputs": camp_long}, base=LIMIT_URL)
    LIMITED = json.loads(b)["jobID"]
    if wait_status(LIMITED, "failed", 60, base=LIMIT_URL):
        _, _, b = probe("results of a campaign stopped at the run-time limit", "GET",
                        "/jobs/%s/results" % LIMITED, 422, base=LIMIT_URL)
        check("results of a campaign stopped at the run-time limit: campaign-failed",
              json.loads(b or b"{}").get("type", "").endswith("/problems/campaign-failed"), b[:300])
    else:
        fail("campaign stopped at the run-time limit", "job %s did not fail within 60 s" % LIMITED)
else:
    fail("campaign at the run-time limit", "LIMIT_URL is not set (run.sh starts that daemon)")

# POST /winds/qc: the fixtures of tests/fixtures/wind
TEXT = {"Content-Type": "text/plain"}
uwyo = open(os.path.join(WF, "uwyo_oun.txt"), "rb").read()
_, _, b = probe("winds qc", "POST", "/winds/qc?azimuth=90&units=US", 200, TEXT, uwyo)
cli = subprocess.run([CLI, "wind", os.path.join(WF, "uwyo_oun.txt"), "--azimuth", "90", "--units", "US"],
                     capture_output=True).stdout
check("winds qc: the document `flexascent wind` prints", b == cli, b[:200])
_, _, b = probe("winds qc, no azimuth", "POST", "/winds/qc", 200, TEXT, uwyo)
check("winds qc, no azimuth: components null", json.loads(b)["headwind"] is None)
_, _, b = probe("winds qc, every coverage option", "POST",
                "/winds/qc?format=esc&index=2&max_altitude=20000&above=refuse&launch_altitude=10&gap=500"
                "&station_elevation=100", 200, TEXT, open(os.path.join(WF, "esc_two.cls"), "rb").read())
check("winds qc, refused above its top: usable false", json.loads(b)["usable"] is False
      and json.loads(b)["coverage"]["refused"] is True, b[:200])
_, _, b = probe("winds qc, one level: usable false", "POST", "/winds/qc?heights=agl&station_elevation=1170ft&csv_units=SI",
                200, TEXT, b"altitude_m,speed_mps,direction_deg\n0,5,270\n")
check("winds qc, one level: usable false", json.loads(b)["usable"] is False)
_, _, b = probe("winds qc, list", "POST", "/winds/qc?list=true&month=5&hour=12", 200, TEXT,
                open(os.path.join(WF, "igra_usm00072357.txt"), "rb").read())
check("winds qc, list: the soundings", len(json.loads(b)["soundings"]) >= 1, b[:200])
_, _, b = probe("winds qc, igra by date", "POST", "/winds/qc?date=2011-05-22&hour=12", 200, TEXT,
                open(os.path.join(WF, "igra_usm00072357.txt"), "rb").read())
_, _, b = probe("winds qc, headerless csv", "POST", "/winds/qc?format=csv&columns=altitude_m,speed_mps,direction_deg",
                200, TEXT, b"0,5,270\n1000,10,260\n2000,12,250\n")
check("winds qc, headerless csv: 3 levels", json.loads(b)["levels_used"] == 3, b[:200])
_, _, b = probe("winds qc, a bad option", "POST", "/winds/qc?azimuth=east", 400, TEXT, uwyo)
check("winds qc, a bad option: errors[0].path is the option", json.loads(b)["errors"][0]["path"] == "azimuth", b[:200])
_, _, b = probe("winds qc, an unknown option", "POST", "/winds/qc?fast=1", 400, TEXT, uwyo)
check("winds qc, an unknown option: named", json.loads(b)["errors"][0]["path"] == "fast", b[:200])
_, _, b = probe("winds qc, not a sounding", "POST", "/winds/qc", 400, TEXT, b"this is not a sounding\n")
pb = json.loads(b)
check("winds qc, not a sounding: bad-sounding at body", pb["type"] == "/problems/bad-sounding"
      and pb["errors"][0]["path"] == "body", b[:200])
probe("winds qc, empty", "POST", "/winds/qc", 400, TEXT, b"")
probe("winds qc, JSON", "POST", "/winds/qc", 415, None, uwyo)
probe("winds qc, body over --body-max", "POST", "/winds/qc", 413, TEXT, b"1" * ((1 << 20) + 1), chunked=True)

# the queue full: a daemon of one worker and a queue of one (QUEUE_URL)
QUEUE_URL = os.environ.get("QUEUE_URL")
if QUEUE_URL:
    ids = []
    for i in range(2):
        s, _, b = request(QUEUE_URL, "POST", "/processes/flight/execution", ASYNC, {"inputs": long_})
        if s == 201:
            ids.append(json.loads(b)["jobID"])
    probe("execute, queue full", "POST", "/processes/flight/execution", 503, ASYNC, {"inputs": short}, base=QUEUE_URL)
    probe("campaign execute, queue full", "POST", "/processes/campaign/execution", 503, ASYNC, {"inputs": camp},
          base=QUEUE_URL)
    for j in ids:
        request(QUEUE_URL, "DELETE", "/jobs/" + j)

# every documented operation probed, and every status it documents seen
UNPROVOKED = {
    # a store that fails while a dismissal is written: tests/server's failing-store scenario
    ("DELETE", "/jobs/{jobID}", 503),
    # figure or conversion lanes full, or a store failing: tests/server ("figures while every
    # worker flies", the failing store)
    ("GET", "/jobs/{jobID}/results", 503), ("GET", "/jobs/{jobID}/figures/{figure}", 503),
    # 401 is probed on the token daemon below
}
for m, t, op in ops:
    got = seen.get((m, t), set())
    want = {int(c) for c in op["responses"] if c != "default"} - {c for (mm, tt, c) in UNPROVOKED if (mm, tt) == (m, t)} - {401}
    check("operation %s %s probed, every documented status seen" % (m, t), got and want <= got,
          "seen %s, documented %s" % (sorted(got), sorted(want)))

# ------------------------------------------------------------------------------------------
# 3. The reverse: what the document does not list is not served
# ------------------------------------------------------------------------------------------
SAMPLE = {"jobID": OK, "figure": "wind.png", "processID": "nope", "file": "app.js", "member": "0"}


def sample_path(t):
    return re.sub(r"\{([^}]+)\}", lambda m: SAMPLE[m.group(1)], t)


for t, item in doc["paths"].items():
    for m in ["GET", "POST", "PUT", "DELETE", "PATCH", "OPTIONS"]:
        if m.lower() in item:
            continue
        probe("%s %s: 405" % (m, t), m, sample_path(t), 405, None, {} if m in ("POST", "PUT", "PATCH") else None)
for p in ["/nope", "/api/x", "/apis", "/processes/flight/x", "/processes/flight/execution/x",
          "/jobs/%s/other" % OK, "/jobs/%s/figures" % OK, "/jobs/%s/results/x" % OK, "/ui",
          "/healthz", "/metrics/x", "/conformance/x", "/jobs/%s/figures/wind.png/x" % OK, "/index.html",
          "/winds", "/winds/qc/x", "/jobs/%s/members" % OK, "/jobs/%s/members/0" % OK,
          "/jobs/%s/members/0/spec/x" % OK, "/processes/campaign/x"]:
    probe("undocumented %s: 404" % p, "GET", p, 404)

# the route table itself (server/http.c): {.method = "GET", .path = "/jobs/*", ...}; '*' is
# one segment, a final '**' the rest
src = open(os.path.join(ROOT, "server", "http.c")).read()
table = src[src.index("static const srv_route routes[]"):]
table = table[:table.index("};")]
routes = set(re.findall(r'\.method = "([A-Z]+)", \.path = "([^"]+)"', table))
check("route table read from server/http.c (%d routes)" % len(routes), len(routes) >= 10)


def route_matches(pattern, template):
    """Does the route pattern serve the document's path template?"""
    rx = "^" + re.escape(pattern).replace(r"/\*\*", "/.+").replace(r"\*", "[^/]+") + "$"
    return re.match(rx, re.sub(r"\{[^}]+\}", "X", template)) is not None


documented = {(m, t) for m, t, _ in ops}
generic = {(m, re.sub(r"\{[^}]+\}", "*", t)) for m, t in documented}
missing = sorted((m, p) for m, p in routes if (m, p.replace("**", "*")) not in generic)
check("every route of server/http.c is a path of the document", not missing, missing)
unserved = sorted((m, t) for m, t in documented if not any(rm == m and route_matches(rp, t) for rm, rp in routes))
check("every path of the document is served by a route", not unserved, unserved)
listed = sorted(x["id"] for x in json.loads(request(URL, "GET", "/processes")[2])["processes"])
check("ProcessID lists exactly the processes of GET /processes",
      sorted(doc["components"]["schemas"]["ProcessID"]["enum"]) == listed, listed)
for pid in listed:
    check("process %s has its own paths (description, execution)" % pid,
          ("GET", "/processes/" + pid) in documented and ("POST", "/processes/%s/execution" % pid) in documented)

# the token daemon: the token is asked for exactly where the document's security says
for m, t, op in ops:
    # an operation without its own empty `security` needs the token when the daemon has one
    needs = op.get("security", doc.get("security")) != []
    body = {"inputs": short} if m == "POST" else None
    s, h, b = request(TOKEN_URL, m, sample_path(t), None, body)
    if needs:
        if check("token daemon: %s %s without the token: 401" % (m, t), s == 401, (s, b[:200])):
            conform("token daemon: %s %s 401" % (m, t), op["responses"]["401"], s, h, b)
    else:
        check("token daemon: %s %s is open (%d)" % (m, t, s), s != 401, b[:200])
s, h, b = request(TOKEN_URL, "GET", "/conformance", {"Authorization": "Bearer " + TOKEN})
check("token daemon: with the token: 200", s == 200, (s, b[:200]))

# ------------------------------------------------------------------------------------------
# 4. The job spec's schema against the validator
# ------------------------------------------------------------------------------------------
spec_validator = validator({"$ref": "#/components/schemas/FlightSpec"})
result_doc = json.loads(request(URL, "GET", "/jobs/%s/results" % OK)[2])
allow = variant(lambda s: s.__setitem__("allowables", ALLOWABLES))
samples = {"example": example, "rigid": rigid, "echo of a run": result_doc["spec"], "allowables": allow}


for name, s in samples.items():
    errs = [e.message for e in spec_validator.iter_errors(s)]
    check("spec schema: %s is valid (and the validator agrees)" % name, not errs and cli_valid(s, "sample"), errs[:3])


def json_type(inst):
    return {dict: "object", list: "array", str: "string", bool: "boolean"}.get(type(inst), "number")


def mutations(schema, inst, path, any_of=False):
    """(description, mutate(spec), must the schema refuse it) for each member the schema
    describes at this point: removed, given as a string, and an unknown member beside them.
    any_of: also descend into the alternative of an anyOf that has the instance's type."""
    while "$ref" in schema or (any_of and "anyOf" in schema):
        if "$ref" in schema:
            schema = resolve(schema["$ref"])
            continue
        alts = [a for a in schema["anyOf"] if json_type(inst) in schema_type(a)]
        if not alts:
            return
        schema = alts[0]
    if schema.get("type") != "object" or not isinstance(inst, dict):
        return
    props = schema.get("properties", {})
    req = set(schema.get("required", []))
    if schema.get("additionalProperties") is False:
        yield ("unknown member %sbogus" % path, lambda d: d.__setitem__("bogus", 1), True)
    for k, v in inst.items():
        sub = props.get(k)
        if sub is None:
            continue
        yield (("required" if k in req else "optional") + " member %s%s removed" % (path, k),
               lambda d, k=k: d.pop(k), k in req)
        while "$ref" in sub:
            sub = resolve(sub["$ref"])
        if sub.get("type") in ("number", "integer", "array", "object"):
            yield ("%s%s given as a string" % (path, k), lambda d, k=k: d.__setitem__(k, "x"), True)
        for desc, f, must_fail in mutations(sub, v, path + k + ".", any_of):
            yield (desc, lambda d, k=k, f=f: f(d[k]), must_fail)
        if any_of and "anyOf" in sub and isinstance(v, list):
            sub = next((a for a in sub["anyOf"] if schema_type(a) == ["array"]), sub)
            while "$ref" in sub:
                sub = resolve(sub["$ref"])
        if sub.get("type") == "array" and isinstance(v, list) and v:  # the entries' members
            for i in range(len(v) if any_of else 1):
                for desc, f, must_fail in mutations(sub["items"], v[i], path + k + "[%d]." % i, any_of):
                    yield (desc, lambda d, k=k, f=f, i=i: f(d[k][i]), must_fail)


# Cross-field rules the schema does not state (docs/spec.md): the validator alone refuses these.
VALIDATOR_ONLY = {
    # stiffness is required when the beam has modes (structure.modes > 0) and none are given
    "optional member vehicle.structure.stiffness removed",
}
disagree = []
count = 0
for desc, f, must_fail in mutations(doc["components"]["schemas"]["FlightSpec"], example, ""):
    s = copy.deepcopy(example)
    f(s)
    schema_ok = not any(True for _ in spec_validator.iter_errors(s))
    cli_ok = cli_valid(s, "m")
    count += 1
    if must_fail and schema_ok:
        disagree.append("%s: the schema accepts it" % desc)
    elif schema_ok != cli_ok and desc not in VALIDATOR_ONLY:
        disagree.append("%s: the schema says %s, flexascent validate %s" % (desc, schema_ok, cli_ok))
check("spec schema: %d mutations of the example, the schema and the validator agree on each"
      % count, not disagree and count > 100, disagree[:8])

# The campaign spec's schema against `flexascent campaign validate` (camp_parse, the parser the
# daemon runs): every member kind, every member outside `base` (whose members are FlightSpec's,
# checked above) removed, given as a string, an unknown one added.
camp_spec_validator = validator({"$ref": "#/components/schemas/CampaignSpec"})
def camp_cli_valid(spec):
    f = os.path.join(WORK, "campaign-m.json")
    with open(f, "w") as fh:
        json.dump(spec, fh)
    return subprocess.run([CLI, "campaign", "validate", f], capture_output=True).returncode == 0


for name, c in [("the conform campaign", camp), ("every member kind", rich), ("a design sweep", design),
                ("flexascent campaign example", camp_example)]:
    errs = [e.message for e in camp_spec_validator.iter_errors(c)]
    check("campaign schema: %s is valid (and the validator agrees)" % name, not errs and camp_cli_valid(c), errs[:3])
for name, c in [("the daemon refuses a directory", dict(camp, members={"soundings": {"directory": "."}})),
                ("the daemon refuses an igra file", dict(camp, members={"igra": {"file": "x.txt"}})),
                ("two kinds in one source", dict(camp, members={"synthetic": {"count": 1}, "winds": []}))]:
    check("campaign schema: %s" % name, any(True for _ in camp_spec_validator.iter_errors(c)))
# Rules the schema does not state: the validator alone refuses these.
CAMP_VALIDATOR_ONLY = {
    # esc_two.cls holds two soundings: without an index none is selected (the wind reader's rule)
    "optional member members[2].soundings[1].index removed",
}
disagree = []
count = 0
for sample in (rich, design):
    for desc, f, must_fail in mutations(doc["components"]["schemas"]["CampaignSpec"], sample, "", any_of=True):
        if re.search(r"(^|\s)base\.", desc):  # inside base: FlightSpec's, checked above
            continue
        c = copy.deepcopy(sample)
        f(c)
        schema_ok = not any(True for _ in camp_spec_validator.iter_errors(c))
        cli_ok = camp_cli_valid(c)
        count += 1
        if must_fail and schema_ok:
            disagree.append("%s: the schema accepts it" % desc)
        elif schema_ok != cli_ok and desc not in CAMP_VALIDATOR_ONLY:
            disagree.append("%s: the schema says %s, flexascent campaign validate %s" % (desc, schema_ok, cli_ok))
check("campaign schema: %d mutations outside base, the schema and the validator agree on each" % count,
      not disagree and count > 60, disagree[:8])

print("conform: %d failed" % failures)
sys.exit(1 if failures else 0)
