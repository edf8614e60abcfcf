"""Drives the flexascent UI in Debian's headless Chromium through chromedriver with Debian's
python3-selenium (run by run.sh, which starts the daemons).  Every wait is bounded; each check
writes "ok NAME" or "fail NAME<TAB>DETAIL" to $FA_RESULTS.  Screenshots go to $FA_ARTIFACTS.

Only Debian packages: /usr/bin/python3 (python3-selenium), /usr/bin/chromedriver
(chromium-driver), /usr/bin/chromium.  Console messages come from chromedriver's browser log,
network requests and response statuses from its performance log (the DevTools Network events).
"""
import base64
import json
import math
import os
import re
import shutil
import sys
import tempfile
import threading
import time
import traceback
import urllib.error
import urllib.request
from urllib.parse import urlsplit

from selenium import webdriver
from selenium.common.exceptions import TimeoutException, WebDriverException
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.by import By
from selenium.webdriver.common.keys import Keys
from selenium.webdriver.support.ui import Select, WebDriverWait


def env(k):
    v = os.environ.get(k)
    if not v:
        raise SystemExit(f'{k} not set')
    return v


BASE, TBASE, TOKEN = env('FA_URL'), env('FA_TOKEN_URL'), env('FA_TOKEN')
ART, RESULTS = env('FA_ARTIFACTS'), env('FA_RESULTS')
TMP = os.environ.get('FA_TMP') or tempfile.gettempdir()
with open(env('FA_EXAMPLE'), encoding='utf-8') as f:
    EXAMPLE = json.load(f)
UUID = re.compile(r'#/jobs/([0-9a-f-]{36})$')


# Whole-run watchdog (run.sh has its own `timeout` too).
def _expired():
    print('ui_test: watchdog expired', file=sys.stderr, flush=True)
    os._exit(3)


watchdog = threading.Timer(360, _expired)
watchdog.daemon = True
watchdog.start()

failures = 0


def record(ok, name, detail=''):
    global failures
    with open(RESULTS, 'a', encoding='utf-8') as f:
        if ok:
            f.write(f'ok\t{name}\n')
        else:
            one_line = re.sub(r'\s+', ' ', str(detail))[:400]
            f.write(f'fail\t{name}\t{one_line}\n')
    print(f'  ui: {"passed" if ok else "FAILED"} {name}{"" if ok else ": " + str(detail)}', flush=True)
    if not ok:
        failures += 1


def check(name):
    """Decorator running a check at once: it raises, or returns a string (failure detail), or
    returns None for ok.  The console logs are drained after it, under the phase it ran in."""
    def run(fn):
        try:
            r = fn()
            if isinstance(r, str):
                record(False, name, r)
            else:
                record(True, name)
        except Exception as e:  # noqa: BLE001 - every failure is recorded by name
            msg = (getattr(e, 'msg', None) or str(e) or type(e).__name__).split('\n')[0]
            record(False, name, f'{type(e).__name__}: {msg}')
        drain()
        return fn
    return run


def clone(o):
    return json.loads(json.dumps(o))


# ------------------------------------------------------------------------------------------
# Browser
ARGS = ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
        '--disable-background-networking', '--disable-component-update', '--disable-sync',
        '--disable-dev-shm-usage']
user_dir = tempfile.mkdtemp(prefix='chromium-', dir=TMP)     # a new, empty profile
downloads = tempfile.mkdtemp(prefix='downloads-', dir=TMP)
opts = webdriver.ChromeOptions()
opts.binary_location = '/usr/bin/chromium'
for a in ARGS + [f'--user-data-dir={user_dir}', '--window-size=1360,900']:
    opts.add_argument(a)
opts.add_experimental_option('prefs', {
    'download.default_directory': downloads, 'download.prompt_for_download': False})
opts.set_capability('goog:loggingPrefs', {'browser': 'ALL', 'performance': 'ALL'})
service = Service('/usr/bin/chromedriver', log_path=os.path.join(TMP, 'chromedriver.log'))
driver = webdriver.Chrome(service=service, options=opts)
driver.set_page_load_timeout(60)
driver.set_script_timeout(30)
driver.execute_cdp_cmd('Browser.setDownloadBehavior', {'behavior': 'allow', 'downloadPath': downloads})


def set_viewport(w, h):
    driver.execute_cdp_cmd('Emulation.setDeviceMetricsOverride',
                           {'width': w, 'height': h, 'deviceScaleFactor': 1, 'mobile': False})


# Console discipline: every console error or warning and every uncaught exception counts,
# except the network lines Chromium prints for a response status this phase expects.
console_problems = []
phase = 'start'
label = 'open'
expected_status = []
requests_seen = []          # URLs of every request the page made (performance log)


def drain():
    try:
        for m in driver.get_log('browser'):
            if m.get('level') not in ('SEVERE', 'WARNING'):
                continue
            t = m.get('message', '')
            if any(f'status of {s}' in t for s in expected_status):
                continue
            kind = 'error' if m['level'] == 'SEVERE' else 'warning'
            console_problems.append(f'[{label}/{phase}] {kind}: {t}')
        for m in driver.get_log('performance'):
            msg = json.loads(m['message'])['message']
            if msg.get('method') == 'Network.requestWillBeSent':
                requests_seen.append(msg['params']['request']['url'])
    except WebDriverException as e:
        console_problems.append(f'[{label}/{phase}] log not readable: {e.msg}')


def js(script, *args):
    return driver.execute_script(script, *args)


def wait_until(fn, timeout, what):
    end = time.monotonic() + timeout
    last = None
    while True:
        try:
            v = fn()
            if v:
                return v
        except WebDriverException as e:
            last = e.msg
        if time.monotonic() > end:
            raise TimeoutException(f'{timeout:g} s waiting for {what}' + (f' ({last})' if last else ''))
        time.sleep(0.05)


def wait_js(expr, timeout=20, arg=None, what=None):
    """Waits until the JavaScript function body `expr` (given `arg`) returns a truthy value."""
    return wait_until(lambda: js(f'return (function(arg) {{ {expr} }})(arguments[0]);', arg),
                      timeout, what or expr[:80])


VISIBLE = ('const e = document.querySelector(arg); if (!e) return false;'
           'const s = getComputedStyle(e);'
           'return s.visibility !== "hidden" && e.getClientRects().length > 0;')


def wait_css(sel, timeout=20, state='visible'):
    if state == 'visible':
        wait_js(VISIBLE, timeout, sel, f'{sel} visible')
    elif state == 'attached':
        wait_js('return !!document.querySelector(arg);', timeout, sel, f'{sel} attached')
    else:  # detached
        wait_js('return !document.querySelector(arg);', timeout, sel, f'{sel} detached')


def is_visible(sel):
    return bool(js(f'return (function(arg) {{ {VISIBLE} }})(arguments[0]);', sel))


def el(sel):
    wait_css(sel, 20, 'attached')
    return driver.find_element(By.CSS_SELECTOR, sel)


# Like playwright's, every action and read waits (up to the 20 s default) for its element:
# clicks for it to be visible, reads for it to be attached.
def click(sel):
    wait_css(sel, 20)
    e = el(sel)
    js('arguments[0].scrollIntoView({block: "center"});', e)
    e.click()


def text(sel):
    wait_css(sel, 20, 'attached')
    return js('return document.querySelector(arguments[0]).textContent;', sel)


def attr(sel, name):
    wait_css(sel, 20, 'attached')
    return js('return document.querySelector(arguments[0]).getAttribute(arguments[1]);', sel, name)


def value(sel):
    wait_css(sel, 20, 'attached')
    return js('return document.querySelector(arguments[0]).value;', sel)


def fill(sel, v):
    """Replaces an input's value and fires `input`, as typing it would."""
    wait_css(sel, 20)
    js('const e = document.querySelector(arguments[0]); e.focus(); e.value = arguments[1];'
       'e.dispatchEvent(new Event("input", {bubbles: true}));', sel, v)


def press(key):
    webdriver.ActionChains(driver).send_keys(key).perform()


def goto(url):
    driver.get(url)


def url():
    return driver.current_url


def wait_url(rx, timeout=15):
    wait_until(lambda: rx.search(url()), timeout, f'URL matching {rx.pattern}')


def screenshot(name, full=False, clip=None):
    params = {'format': 'png'}
    if full or clip:
        params['captureBeyondViewport'] = True
        if clip is None:
            m = driver.execute_cdp_cmd('Page.getLayoutMetrics', {})
            size = m['cssContentSize']
            clip = {'x': 0, 'y': 0, 'width': size['width'], 'height': size['height']}
        params['clip'] = dict(clip, scale=1)
    data = driver.execute_cdp_cmd('Page.captureScreenshot', params)['data']
    with open(os.path.join(ART, name), 'wb') as f:
        f.write(base64.b64decode(data))


def img_digest(sel):
    """The bytes behind an <img> whose src is a blob: URL (what the UI made from a fetch)."""
    return driver.execute_async_script('''
        const done = arguments[arguments.length - 1];
        const img = document.querySelector(arguments[0]);
        fetch(img.src).then((r) => r.arrayBuffer()).then((b) => {
          const v = new Uint8Array(b);
          let h = 0;
          for (let i = 0; i < v.length; i++) h = (h * 31 + v[i]) >>> 0;
          done(`${v.length}:${h}`);
        }, (e) => done('error ' + e.message));''', sel)


def download(sel, timeout=20):
    """Clicks a download button and returns (file name, bytes) of the file it saved."""
    for f in os.listdir(downloads):
        os.remove(os.path.join(downloads, f))
    click(sel)

    def done():
        names = [n for n in os.listdir(downloads) if not n.endswith('.crdownload')]
        partial = [n for n in os.listdir(downloads) if n.endswith('.crdownload')]
        return names[0] if names and not partial else None
    name = wait_until(done, timeout, 'the download')
    with open(os.path.join(downloads, name), 'rb') as f:
        return name, f.read()


def upload(sel, name, data):
    """Gives a file input one file NAME with DATA (the type follows the name's extension)."""
    d = tempfile.mkdtemp(prefix='upload-', dir=TMP)
    p = os.path.join(d, name)
    with open(p, 'wb') as f:
        f.write(data)
    el(sel).send_keys(p)


def api(path, method='GET', body=None, headers=None, base=BASE):
    req = urllib.request.Request(base + path, method=method, headers=headers or {},
                                 data=None if body is None else json.dumps(body).encode())
    try:
        with urllib.request.urlopen(req, timeout=20) as r:
            return r.status, r.read()
    except urllib.error.HTTPError as e:
        return e.code, e.read()


def set_spec(spec):
    """Typing a 3000-line text into a textarea is slow: fill one line of JSON, then let the
    UI's Format button pretty-print it."""
    fill('#spec', spec if isinstance(spec, str) else json.dumps(spec))
    if not isinstance(spec, str):
        click('#format')


NEW_JOB_SHOWN = ('return [...document.querySelectorAll("a, button")].some('
                 '(e) => e.textContent.includes("New job") && e.getClientRects().length > 0);')
EDITOR_HAS_EXAMPLE = 'const s = document.querySelector("#spec"); return !!s && s.value.includes(\'"vehicle"\');'
# the job page's figures: 9 without allowables (no margins), 10 for an assessed flight
ALL_FIGURES = ('const imgs = [...document.querySelectorAll("#figures img")];'
               'return imgs.length === arg && imgs.every((i) => i.complete && i.naturalWidth > 0);')


def submit_spec(spec):
    goto(BASE + '/#/new')
    wait_js(EDITOR_HAS_EXAMPLE, 15)
    set_spec(spec)
    click('#submit')
    wait_url(UUID, 15)
    return UUID.search(url()).group(1)


# ------------------------------------------------------------------------------------------
# Campaigns (issue 13): the campaign pages, with sounding fixtures written here
def sounding_csv(peak_mps, direction):
    """A spreadsheet csv sounding: a jet of `peak_mps` at 11 km over a 3 m/s floor, from
    `direction`, every 250 m from 3 m to 20 km (81 levels, none dropped)."""
    lines = ['altitude_m,speed_mps,direction_deg']
    for i in range(81):
        z = 3 + 250 * i
        lines.append(f'{z},{3 + peak_mps * math.exp(-((z - 11000) / 5000) ** 2):.3f},{direction}')
    return '\n'.join(lines) + '\n'


def sounding_uwyo(peak_knots):
    """A University of Wyoming TEXT:LIST table (7-character columns), 30 levels every 500
    geopotential m, westerly, a jet of `peak_knots` at 11 km; no dropped levels."""
    def row(p, hgt, drct, sknt, t):
        return ''.join([f'{p:7.1f}', f'{hgt:7d}', f'{t:7.1f}', f'{t - 5:7.1f}', f'{60:7d}', f'{5.0:7.2f}',
                        f'{drct:7d}', f'{sknt:7d}', f'{300.0:7.1f}', f'{320.0:7.1f}', f'{301.0:7.1f}'])
    lines = ['72210 TBW Tampa Bay Observations at 00Z 02 Jul 2012', '', '-' * 77,
             '   PRES   HGHT   TEMP   DWPT   RELH   MIXR   DRCT   SKNT   THTA   THTE   THTV',
             '    hPa      m      C      C      %   g/kg    deg   knot      K      K      K', '-' * 77]
    for i in range(30):
        hgt = 13 + 500 * i
        p = 1013.25 * (1 - 2.25577e-5 * hgt) ** 5.25588
        lines.append(row(p, hgt, 270, int(5 + peak_knots * math.exp(-((hgt - 11000) / 4000) ** 2)), 15.0 - 0.0065 * hgt))
    return '\n'.join(lines) + '\n'


def upload_many(sel, files):
    """Gives a multiple file input several files at once: {name: bytes}."""
    d = tempfile.mkdtemp(prefix='upload-', dir=TMP)
    paths = []
    for name, data in files.items():
        p = os.path.join(d, name)
        with open(p, 'wb') as f:
            f.write(data)
        paths.append(p)
    el(sel).send_keys('\n'.join(paths))


def member_order():
    return js('return [...document.querySelectorAll("#members tbody tr")].map((r) => Number(r.dataset.member));')


def campaign_phase():
    global phase, expected_status
    phase = 'campaign'
    state = {}

    @check('campaign: sounding files picked at once are read one by one, accepted and refused shown before submission')
    def _():
        # the base: the New job editor's spec (short flights, bending allowables: verdicts, margins)
        spec = clone(EXAMPLE)
        spec['name'] = 'campaign base'
        spec['integration']['t_final'] = 20
        spec['allowables'] = {'bending_moment': [{'from': 0, 'to': 180, 'value': 400000}]}
        goto(BASE + '/#/new')
        wait_js(EDITOR_HAS_EXAMPLE, 20)
        set_spec(spec)
        wait_js('return sessionStorage.getItem("flexascent.draft").includes("campaign base");', 5)
        click('a[data-nav="campaign"]')
        wait_url(re.compile(r'#/campaign/new$'), 10)
        wait_css('#camp-drop')
        if 'campaign base' not in text('#camp-base') or '20 s' not in text('#camp-base-info'):
            return 'the base is not the editor spec: ' + text('#camp-base') + ' / ' + text('#camp-base-info')
        files = {'calm.csv': sounding_csv(2, 250).encode(), 'tampa.txt': sounding_uwyo(60).encode(),
                 'jet.csv': sounding_csv(45, 260).encode(), 'notes.txt': b'this is not a sounding\n'}
        expected_status[:] = ['400']          # /winds/qc refuses notes.txt
        upload_many('#camp-files', files)
        wait_js('return /4 files: 3 accepted, 1 refused$/.test(document.querySelector("#camp-file-count").textContent);', 30)
        states = js('return [...document.querySelectorAll("#camp-file-list tbody tr")].map((r) => [r.dataset.file, r.dataset.state, r.cells[2].textContent]);')
        if states != [['calm.csv', 'accepted', '0'], ['tampa.txt', 'accepted', '1'], ['jet.csv', 'accepted', '2'], ['notes.txt', 'refused', '—']]:
            return f'file states: {states}'
        if 'uwyo' not in text('#camp-file-list tr[data-file="tampa.txt"]') or '30 of 30 levels used' not in text('#camp-file-list tr[data-file="tampa.txt"]'):
            return 'tampa.txt QC: ' + text('#camp-file-list tr[data-file="tampa.txt"]')
        screenshot('campaign-new.png')

    @check('campaign: refused on the page without the azimuth (names azimuths, focuses it)')
    def _():
        before = url()
        click('#camp-submit')
        wait_js('return !!document.querySelector("#camp-errors li[data-path=\'azimuths\']");', 10)
        time.sleep(0.3)
        if url() != before:
            return 'submitted without an azimuth'
        if js('return document.activeElement && document.activeElement.id;') != 'camp-azimuths':
            return 'the azimuth field is not focused'
        _, body = api('/jobs?limit=200')
        if any(j.get('processID') == 'campaign' for j in json.loads(body)['jobs']):
            return 'a campaign job exists although nothing was submitted'

    @check('campaign: submitted, progress in members shown while it runs, then 3 of 3')
    def _():
        fill('#camp-name', 'three soundings')
        fill('#camp-azimuths', '90')
        click('#camp-submit')
        wait_url(re.compile(r'#/campaigns/[0-9a-f-]{36}$'), 15)
        state['id'] = re.search(r'#/campaigns/([0-9a-f-]{36})$', url()).group(1)
        seen = []
        t0 = time.monotonic()
        while time.monotonic() - t0 < 90:
            s = js('const p = document.querySelector("#camp-progress"); const b = document.querySelector(".titlebar .status");'
                   'return p && b ? [b.dataset.status, p.textContent, document.querySelector("#job-progress").getAttribute("aria-valuenow")] : null;')
            if s and (not seen or seen[-1] != s):
                seen.append(s)
            if s and s[0] in ('successful', 'failed', 'dismissed'):
                break
            time.sleep(0.05)
        print('  campaign progress seen:', seen, flush=True)
        if not seen or seen[-1] != ['successful', '3 of 3 members flown', '100']:
            return f'progress: {seen}'
        if not any(s[0] in ('accepted', 'running') and re.match(r'[0-2] of 3 members flown$', s[1]) for s in seen):
            return f'no progress in members shown before the end: {seen}'
        _, body = api('/jobs/' + state['id'])
        j = json.loads(body)
        if j.get('processID') != 'campaign' or j.get('members') != {'done': 3, 'total': 3}:
            return f'status info: {j}'

    @check('campaign: availability GO n/N, p and Wilson 95 % as the result document says')
    def _():
        wait_css('#availability', 30)
        _, body = api(f'/jobs/{state["id"]}/results')
        doc = json.loads(body)
        state['doc'] = doc
        A = doc['statistics']['availability']
        if text('#avail-go') != f'GO {A["go"]}/{A["n"]}' or A['n'] != 3:
            return f'{text("#avail-go")} vs {A}'
        p = text('#avail-p')
        lo = f'{A["wilson95"][0] * 100:.4g}'
        if 'Wilson 95 %' not in p or lo not in p:
            return f'{p} vs {A}'
        # the design loads: each station's 99.865 % design peak and its basis, as the document has them
        got = js('return [...document.querySelectorAll("#design-loads tbody tr")].map((r) => [Number(r.dataset.station), Number(r.cells[4].dataset.value), r.cells[5].textContent]);')
        want = [[s['station'], s['peak_moment']['design']['value'], s['peak_moment']['design']['basis']] for s in doc['statistics']['stations']]
        if got != want:
            return f'design loads {got} vs {want}'

    @check('campaign: the member table sorts by a numeric column both ways (order as the result rows say)')
    def _():
        doc = state['doc']
        rows = doc['members']
        wait_css('#members')
        if member_order() != [0, 1, 2]:
            return f'initial order {member_order()}'
        names = js('return [...document.querySelectorAll("#members tbody tr td[data-col=name]")].map((c) => c.firstChild.textContent + " " + c.querySelector(".src").textContent);')
        if names != [f'{n} members[0].soundings[{k}]' for k, n in enumerate(['calm.csv', 'tampa.txt', 'jet.csv'])]:
            return f'names {names}'
        # peak resultant moment at the second station: the calm sounding's is the smallest
        want = sorted(range(3), key=lambda k: rows[k]['peak_moment'][1])
        vals = [rows[k]['peak_moment'][1] for k in range(3)]
        if len(set(vals)) != 3:
            return f'peaks not distinct: {vals}'
        click('#members th[data-col="peak_moment_1"] button')
        if member_order() != want or attr('#members th[data-col="peak_moment_1"]', 'aria-sort') != 'ascending':
            return f'ascending: {member_order()} (want {want}, peaks {vals})'
        click('#members th[data-col="peak_moment_1"] button')
        if member_order() != want[::-1] or attr('#members th[data-col="peak_moment_1"]', 'aria-sort') != 'descending':
            return f'descending: {member_order()} (want {want[::-1]})'
        # numeric, not textual: max gimbal (values < 1 deg and their order by number)
        wantg = sorted(range(3), key=lambda k: rows[k]['max_gimbal']['value'])
        click('#members th[data-col="max_gimbal"] button')
        if member_order() != wantg:
            return f'gimbal ascending {member_order()} want {wantg}'
        state['max_member'] = want[-1]

    @check('campaign: the four figures load')
    def _():
        wait_js('const imgs = [...document.querySelectorAll("#figures img")];'
                'return imgs.length === 4 && imgs.every((i) => i.complete && i.naturalWidth > 0);', 60)
        got = js('return [...document.querySelectorAll("#figures img")].map((i) => i.dataset.figure);')
        if sorted(got) != ['availability', 'design-envelope', 'exceedance', 'margin-histogram']:
            return f'figures {got}'
        js('window.scrollTo(0, 0); document.querySelector("#members").parentElement.scrollLeft = 0;')
        screenshot('campaign.png', full=True)

    @check('campaign: clicking a member row flies it as a flight job whose peak matches the row')
    def _():
        k = state['max_member']
        row = state['doc']['members'][k]
        click(f'#members tr[data-member="{k}"] td[data-col="status"]')
        wait_url(UUID, 20)
        fid = UUID.search(url()).group(1)
        if fid == state['id']:
            return 'still on the campaign'
        wait_css('.titlebar .status[data-status="successful"]', 90)
        wait_css('#summary', 30)
        _, body = api(f'/jobs/{fid}/results?variables=t&stride=1000000000')
        res = json.loads(body)
        sr = res['summary']['stations_resultant']
        for i, s in enumerate(sr):
            # the member's job spec is the base as the campaign ran it with that wind: the same
            # flight, so the same peak to rounding (1e-9 relative: printed with 17 digits)
            if abs(s['max'] - row['peak_moment'][i]) > 1e-9 * abs(row['peak_moment'][i]):
                return f'station {s["station"]}: flight {s["max"]} vs member row {row["peak_moment"][i]}'
        if res['spec']['wind'].get('flight_azimuth') != 90:
            return f'flight wind {res["spec"]["wind"].keys()}'
        if f'member {k}' not in text('#job-name'):
            return 'job name: ' + text('#job-name')
        state['flight'] = fid

    @check('campaign: the job list tags the campaign and opens the campaign page from it')
    def _():
        goto(BASE + '/#/')
        sel = f'#jobs tr[data-job="{state["id"]}"]'
        wait_css(sel, 20)
        if attr(sel, 'data-process') != 'campaign' or 'campaign' not in text(sel + ' .proc'):
            return 'no campaign tag: ' + text(sel)
        if attr(f'#jobs tr[data-job="{state["flight"]}"]', 'data-process') != 'flight':
            return 'the member flight is not a flight row'
        click(sel + ' a')
        wait_url(re.compile(r'#/campaigns/' + state['id'] + '$'), 10)
        wait_css('#members', 30)
        # the job page URL of a campaign lands on the campaign page too
        goto(BASE + '/#/jobs/' + state['id'])
        wait_url(re.compile(r'#/campaigns/' + state['id'] + '$'), 10)
        wait_css('#members', 30)

    @check('campaign: narrow screen (390 px): the campaign pages do not scroll sideways, member rows stacked')
    def _():
        set_viewport(390, 844)
        try:
            goto(BASE + '/#/campaigns/' + state['id'])
            wait_js('const imgs = [...document.querySelectorAll("#figures img")];'
                    'return imgs.length === 4 && imgs.every((i) => i.complete && i.naturalWidth > 0);', 60)
            w = js('return document.documentElement.scrollWidth;')
            if w > 392:
                return f'campaign page is {w} px wide'
            if js('return getComputedStyle(document.querySelector("#members tbody tr")).display;') != 'block':
                return 'member rows not stacked'
            screenshot('campaign-narrow.png', full=True)
            goto(BASE + '/#/campaign/new')
            wait_css('#camp-drop')
            w = js('return document.documentElement.scrollWidth;')
            if w > 392:
                return f'new-campaign page is {w} px wide'
        finally:
            set_viewport(1360, 900)

    @check('campaign: sounding files dropped together join the list; Remove takes one out')
    def _():
        goto(BASE + '/#/campaign/new')
        wait_css('#camp-drop')
        js('const dt = new DataTransfer();'
           'dt.items.add(new File([arguments[0]], "a.txt", {type: "text/plain"}));'
           'dt.items.add(new File([arguments[1]], "b.csv", {type: "text/csv"}));'
           'const z = document.querySelector("#camp-drop");'
           'z.dispatchEvent(new DragEvent("dragover", {dataTransfer: dt, bubbles: true, cancelable: true}));'
           'z.dispatchEvent(new DragEvent("drop", {dataTransfer: dt, bubbles: true, cancelable: true}));',
           sounding_uwyo(30), sounding_csv(10, 240))
        wait_js('return /^2 files: 2 accepted, 0 refused$/.test(document.querySelector("#camp-file-count").textContent);', 30)
        click('#camp-file-list tr[data-file="a.txt"] button')
        wait_js('return /^1 file: 1 accepted, 0 refused$/.test(document.querySelector("#camp-file-count").textContent);', 5)
        got = js('return [...document.querySelectorAll("#camp-file-list tbody tr")].map((r) => [r.dataset.file, r.cells[2].textContent]);')
        if got != [['b.csv', '0']]:
            return f'after removal: {got}'

    @check('campaign: 2,050 members: the first 2,000 rows shown in the current order, said so; sorting reaches the other end')
    def _():
        # the campaign process's example made cheap: a rigid vehicle flown 2 s, 1,025 members at two
        # azimuths (2,050 rows, over the page's 2,000-row cap)
        _, body = api('/processes/campaign')
        c = json.loads(body)['example']['inputs']
        c['name'] = 'many members'
        c['base']['vehicle']['structure']['modes'] = 0
        c['base']['integration'].update(t_final=2, output_interval=0.5)
        c['members'] = {'synthetic': {'count': 1025, 'seed': 3}}
        c['azimuths'] = [90, 100]
        c['outputs'] = {'bootstrap': 10}
        status, body = api('/processes/campaign/execution', 'POST', {'inputs': c},
                           {'Content-Type': 'application/json', 'Prefer': 'respond-async'})
        if status != 201:
            return f'submission: {status} {body[:300]}'
        cid = json.loads(body)['jobID']
        end = time.time() + 120
        while time.time() < end and json.loads(api('/jobs/' + cid)[1]).get('status') in ('accepted', 'running'):
            time.sleep(0.2)
        if json.loads(api('/jobs/' + cid)[1]).get('status') != 'successful':
            return 'the campaign did not succeed within 120 s'
        goto(BASE + '/#/campaigns/' + cid)
        wait_css('#members', 60)
        n = js('return document.querySelectorAll("#members tbody tr").length;')
        if n != 2000:
            return f'{n} rows in the table'
        if not text('#members caption').startswith('2050 members'):
            return 'caption: ' + text('#members caption')
        note = text('#members-shown') if is_visible('#members-shown') else ''
        if 'first 2,000 of 2,050 members' not in note:
            return f'the cap is not said: {note!r}'
        order = member_order()
        if order != list(range(2000)):
            return f'first rows {order[:5]} .. {order[-3:]}'
        click('#members th[data-col="index"] button')   # index descending: the other end
        order = member_order()
        if len(order) != 2000 or order[:3] != [2049, 2048, 2047] or order[-1] != 50:
            return f'descending: {order[:3]} .. {order[-1:]} ({len(order)} rows)'

    @check('campaign: synthetic members on the example base, cancelled while running (dismissed)')
    def _():
        goto(BASE + '/#/')                  # a new campaign page (the last one holds a file)
        wait_css('#jobs')
        goto(BASE + '/#/campaign/new')
        wait_css('#camp-base')
        if js('return document.querySelectorAll("#camp-file-list tbody tr").length;') != 0:
            return 'the new campaign page starts with files'
        Select(el('#camp-base')).select_by_value('example')
        # the example campaign's base: the example flight with the campaign's dopri5
        wait_js('return document.querySelector("#camp-base-info").textContent.includes("flown to t = 100 s with dopri5");', 20)
        fill('#camp-syn-count', '200')
        fill('#camp-syn-seed', '7')
        fill('#camp-azimuths', '90, 95')
        fill('#camp-name', 'to cancel')
        click('#camp-submit')
        wait_url(re.compile(r'#/campaigns/[0-9a-f-]{36}$'), 15)
        cid = re.search(r'#/campaigns/([0-9a-f-]{36})$', url()).group(1)
        wait_js('return document.querySelector("#camp-progress").textContent.endsWith("of 400 members flown");', 20)
        wait_css('.titlebar .status[data-status="running"]', 30)
        click('#cancel')
        wait_css('.titlebar .status[data-status="dismissed"]', 20)
        if is_visible('#cancel'):
            return 'cancel still shown'
        _, body = api('/jobs/' + cid)
        j = json.loads(body)
        if j.get('status') != 'dismissed' or j.get('members', {}).get('total') != 400:
            return f'server says {j.get("status")}, members {j.get("members")}'

    expected_status[:] = []

# ------------------------------------------------------------------------------------------
def main():
    global phase, label, expected_status
    set_viewport(1360, 900)
    state = {'job': None}
    if os.environ.get('FA_UI_ONLY') == 'campaign':     # development: the campaign checks alone
        campaign_phase()
        return

    phase = 'list'

    @check('GET / serves the UI (title, job list, nav)')
    def _():
        status, _ = api('/')
        if status != 200:
            return f'status {status}'
        goto(BASE + '/')
        wait_js(NEW_JOB_SHOWN, 20, what='text=New job')
        wait_js('return document.title.includes("flexascent");', 20)
        css = js('return getComputedStyle(document.querySelector(".top")).display;')
        if css != 'flex':
            return 'app.css not applied'

    @check('the UI fetches nothing but its own origin')
    def _():
        drain()
        requests_seen.clear()
        driver.refresh()
        wait_js(NEW_JOB_SHOWN, 20, what='text=New job')
        time.sleep(0.3)
        drain()
        hosts = set()
        for u in requests_seen:
            if u.startswith('data:'):
                continue
            if u.startswith('blob:'):
                u = u[5:]
            p = urlsplit(u)
            hosts.add(f'{p.scheme}://{p.netloc}')
        if not requests_seen:
            return 'no request seen in the performance log'
        other = sorted(h for h in hosts if h != BASE and h != 'null')
        if other:
            return 'requests to ' + ', '.join(other)

    phase = 'new-example'

    @check('New job starts from the built-in example')
    def _():
        click('a[data-nav="new"]')
        wait_js(EDITOR_HAS_EXAMPLE, 15)
        v = json.loads(value('#spec'))
        if not v.get('vehicle') or not v.get('wind') or not v.get('integration'):
            return 'example spec incomplete'
        st = text('#spec-status')
        if not re.search('JSON ok', st):
            return 'status: ' + st

    @check('submit the example and land on its job page')
    def _():
        spec = json.loads(value('#spec'))
        spec['name'] = 'UI example RV-1'
        set_spec(spec)
        click('#submit')
        wait_url(UUID, 15)
        state['job'] = UUID.search(url()).group(1)
        wait_css('#job-progress')

    @check('progress bar reaches 100 % and the status is successful')
    def _():
        seen = []
        t0 = time.monotonic()
        while time.monotonic() - t0 < 60:
            v = attr('#job-progress', 'aria-valuenow')
            if v not in seen:
                seen.append(v)
            if v == '100':
                break
            time.sleep(0.05)
        if '100' not in seen:
            return 'progress never reached 100: ' + ','.join(map(str, seen))
        pct = text('#job-progress .pct')
        if pct.strip() != '100 %':
            return 'printed ' + pct
        wait_css('.titlebar .status[data-status="successful"]', 10)
        if text('#job-name') != 'UI example RV-1':
            return 'job name not shown'

    @check('summary: max q (time, Mach, altitude), alpha, gimbal, stations, solver')
    def _():
        wait_css('#summary', 20)
        q = js('return [...document.querySelectorAll(\'#peaks tr[data-peak="max_q"] td\')].map((t) => t.textContent);')
        if len(q) != 4 or any('—' in c for c in q):
            return 'max q row: ' + ' | '.join(q)
        for k in ('max_alpha', 'max_gimbal'):
            if not js('return !!document.querySelector(arguments[0]);', f'#peaks tr[data-peak="{k}"]'):
                return k + ' missing'
        n = len(EXAMPLE['outputs']['stations'])
        st = js('return document.querySelectorAll("#stations tbody tr").length;')
        if st != n:
            return f'{st} station rows'
        # the rigid comparison: a flexible/rigid ratio per station, a number a little above 1
        ratios = js('return [...document.querySelectorAll("#stations td[data-ratio]")].map((t) => parseFloat(t.textContent));')
        if len(ratios) != n or any(not (r is not None and 1 < r < 1.5) for r in ratios):
            return 'flexible/rigid ratios: ' + ', '.join(map(str, ratios))
        solver = text('#solver')
        if (EXAMPLE['integration'].get('method') or 'rk4-richardson') not in solver or 'RHS evaluations' not in solver:
            return 'solver table: ' + solver

    @check('every figure loads (9 PNGs, naturalWidth > 0; no margins without allowables)')
    def _():
        wait_js(ALL_FIGURES, 90, 9)
        names = js('return [...document.querySelectorAll("#figures img")].map((i) => `${i.dataset.figure}:${i.naturalWidth}x${i.naturalHeight}`);')
        print('  figures', ' '.join(names), flush=True)
        for w in ('wind', 'trajectory', 'attitude', 'modes', 'slosh', 'bending', 'bending-envelope', 'deformed',
                  'q-alpha'):
            if not any(n.startswith(w + ':') for n in names):
                return 'missing ' + w
        if any(n.startswith('margins:') for n in names):
            return 'margins figure without allowables'

    @check('verdict first on the job page: not assessed without allowables')
    def _():
        first = js('const r = document.querySelector("#results"); return r.firstElementChild && r.firstElementChild.id;')
        if first != 'verdict':
            return f'first element of the results: {first}'
        if attr('#verdict', 'data-go') != 'none':
            return 'data-go ' + str(attr('#verdict', 'data-go'))
        if 'not assessed' not in text('#verdict h2'):
            return 'heading: ' + text('#verdict h2')

    screenshot('job-wide.png', full=True)
    # the README picture (copied by hand to docs/ui.png): the job page at 80 % zoom
    set_viewport(1280, 1000)
    js('document.body.style.zoom = "0.8"; window.scrollTo(0, 0);')
    time.sleep(0.2)
    screenshot('readme.png')
    js('document.body.style.zoom = "";')
    set_viewport(1360, 900)
    screenshot('job-top.png')

    @check('time slider re-renders the deformed figure (keyboard)')
    def _():
        sel = 'img[data-figure="deformed"]'
        before = img_digest(sel)
        t_before = text('#time-out')
        loads = attr(sel, 'data-loaded')
        js('document.querySelector("#time").focus();')
        press(Keys.HOME)                                    # t = 0 s
        wait_js('const i = document.querySelector(\'img[data-figure="deformed"]\');'
                'return i.dataset.loaded !== arg && i.complete && i.naturalWidth > 0 && i.dataset.time === "0.0";',
                30, loads, 'the deformed figure at t = 0.0')
        after = img_digest(sel)
        t_after = text('#time-out')
        if before == after:
            return 'image bytes unchanged ' + before
        if t_before == t_after or not re.search(r't = 0\.0 s', t_after):
            return f'time label {t_before} -> {t_after}'
        # then a pointer-free jump by arrow keys and the value moves by one output interval
        press(Keys.ARROW_RIGHT)
        if not re.search(r't = 0\.1 s', text('#time-out')):
            return 'ArrowRight did not step 0.1 s'
        wait_js('return document.querySelector(\'img[data-figure="deformed"]\').dataset.time === "0.1";', 30)

    r = js('const r = document.querySelector("#fig-deformed").getBoundingClientRect();'
           'return {x: r.x + window.scrollX, y: r.y + window.scrollY, width: r.width, height: r.height};')
    screenshot('deformed-t0.png', clip=r)

    @check('download the CSV: header names the histories with units')
    def _():
        name, data = download('#dl-csv')
        t = data.decode('utf-8')
        header = t.split('\n')[0]
        if not header.startswith('t [s],altitude [ft]'):
            return 'header: ' + header[:80]
        if not re.search(r'bending_moment\[0\] \[lbf\*ft\]', header):
            return 'no bending_moment column'
        rows = len(t.strip().split('\n')) - 1
        if rows != 1001:
            return f'{rows} rows'
        if not name.endswith('.csv'):
            return 'file name ' + name

    @check('download the result JSON')
    def _():
        _, data = download('#dl-json')
        doc = json.loads(data)
        if doc.get('format') != 'flexascent-result' or not doc.get('summary') or not doc['histories'].get('t'):
            return 'not a result document'
        if len(doc['histories']['t']) != 1001:
            return f'decimated: {len(doc["histories"]["t"])}'

    # The verdict: the example with a crosswind (its wind 30 deg off the azimuth) and allowables
    # the flight cannot meet, then generous ones.
    phase = 'verdict'

    def assessed(allow):
        spec = clone(EXAMPLE)
        spec['name'] = 'UI verdict'
        w = spec['wind']
        spec['wind'] = {'altitude': w['altitude'], 'speed': [abs(v) for v in w['headwind']],
                        'direction': [30 if v >= 0 else 210 for v in w['headwind']], 'flight_azimuth': 0}
        spec['allowables'] = allow
        return spec

    @check('NO-GO verdict shown first: word, controlling station, violations table')
    def _():
        submit_spec(assessed({'line_load': [{'from': 0, 'to': 180, 'compression': 10000, 'tension': 40000}],
                              'q_alpha': 2000}))
        wait_css('#verdict', 60)
        first = js('const r = document.querySelector("#results"); return r.firstElementChild && r.firstElementChild.id;')
        if first != 'verdict':
            return f'first element of the results: {first}'
        if text('#verdict-word') != 'NO-GO':
            return 'word: ' + text('#verdict-word')
        if attr('#verdict', 'data-go') != 'nogo':
            return 'data-go'
        crit = js('return [...document.querySelectorAll("#violations tbody tr")].map((r) => r.dataset.criterion);')
        if 'line_load_compression' not in crit or 'q_alpha' not in crit:
            return 'violations: ' + ','.join(crit)
        ctl = text('#controlling')
        if not re.search(r'controlling station x = \d', ctl) or 'ft' not in ctl:
            return 'controlling: ' + ctl
        ms = js('return [...document.querySelectorAll(\'#violations td[data-label="Margin"]\')].map((t) => parseFloat(t.textContent));')
        if not ms or any(not (m < 0) for m in ms):
            return 'margins: ' + ','.join(map(str, ms))

    @check('the controlling station is highlighted on the deformed-vehicle figure; margins figure loads')
    def _():
        wait_js(ALL_FIGURES, 90, 10)
        # the red dashed marker (200, 30, 30): a tall column of red pixels in the figure
        red = js('''
            const img = document.querySelector('img[data-figure="deformed"]');
            const c = document.createElement('canvas');
            c.width = img.naturalWidth; c.height = img.naturalHeight;
            const g = c.getContext('2d');
            g.drawImage(img, 0, 0);
            const d = g.getImageData(0, 0, c.width, c.height).data;
            const cols = new Array(c.width).fill(0);
            for (let y = 0; y < c.height; y++)
              for (let x = 0; x < c.width; x++) {
                const i = 4 * (y * c.width + x);
                if (d[i] > 170 && d[i + 1] < 80 && d[i + 2] < 80) cols[x]++;
              }
            return Math.max(...cols) / c.height;''')
        if not (red > 0.2):
            return f'no controlling-station marker (tallest red column {red:.3f} of the height)'
        screenshot('verdict-nogo.png')

    @check('GO verdict with generous allowables')
    def _():
        submit_spec(assessed({'line_load': [{'from': 0, 'to': 180, 'compression': 1e6, 'tension': 1e6}],
                              'factor_of_safety': 1.4}))
        wait_css('#verdict', 60)
        if text('#verdict-word') != 'GO':
            return 'word: ' + text('#verdict-word')
        if js('return !!document.querySelector("#violations");'):
            return 'violations table shown for GO'
        if not re.search(r'\+\d', text('#controlling')):
            return 'least margin not positive: ' + text('#controlling')

    phase = 'list'

    @check('job list: name, status, 100 % bar, filter by status, live')
    def _():
        click('a[data-nav="jobs"]')
        row = f'tr[data-job="{state["job"]}"]'
        wait_css(row)
        name = text(f'{row} td.name a')
        if name != 'UI example RV-1':
            return 'name ' + name
        if attr(f'{row} [role="progressbar"]', 'aria-valuenow') != '100':
            return 'bar not 100'
        if attr(f'{row} .status', 'data-status') != 'successful':
            return 'status'
        created = text(f'{row} td[data-label="Created"]')
        finished = text(f'{row} td[data-label="Finished"]')
        if not re.fullmatch(r'\d{4}-\d\d-\d\d \d\d:\d\d:\d\d', created) or not re.match(r'\d{4}', finished):
            return f'times {created} / {finished}'
        Select(el('#filter')).select_by_value('failed')
        wait_css(row, 5, 'detached')
        Select(el('#filter')).select_by_value('successful')
        wait_css(row, 5)
        Select(el('#filter')).select_by_value('')
        # live: a job submitted behind the page's back appears without a reload
        _, body = api('/processes/flight/execution', 'POST',
                      {'inputs': dict(clone(EXAMPLE), name='curl-submitted')},
                      {'Content-Type': 'application/json', 'Prefer': 'respond-async'})
        id2 = json.loads(body)['jobID']
        wait_css(f'tr[data-job="{id2}"] .status[data-status="successful"]', 20)

    screenshot('list.png')

    phase = 'keyboard'

    @check('keyboard: Tab reaches real controls with a visible focus ring')
    def _():
        goto(BASE + '/#/')
        driver.refresh()
        wait_css('#jobs tbody tr')
        seen = []
        for _ in range(9):
            press(Keys.TAB)
            seen.append(js('''const e = document.activeElement; const cs = getComputedStyle(e);
                return {tag: e.tagName, text: (e.textContent || e.id || '').trim().slice(0, 20),
                        outline: cs.outlineStyle !== 'none' && parseFloat(cs.outlineWidth) >= 2};'''))
        if seen[0]['text'] != 'Skip to content':
            return 'first Tab: ' + json.dumps(seen[0])
        # BODY is where focus goes when it wraps past the last control into the browser's chrome
        bad = [s for s in seen if s['tag'] != 'BODY' and (
            s['tag'] not in ('A', 'BUTTON', 'SELECT', 'INPUT', 'TEXTAREA') or not s['outline'])]
        if bad:
            return 'focus on ' + json.dumps(seen)
        if not any(s['text'] == 'New job' for s in seen):
            return 'New job not reachable: ' + json.dumps(seen)
        # Enter on a job link opens it
        js('document.querySelector(arguments[0]).focus();', f'tr[data-job="{state["job"]}"] td.name a')
        press(Keys.ENTER)
        wait_url(UUID, 5)

    phase = 'broken-spec'
    expected_status = [400]

    @check('broken spec: server errors listed next to the editor by field path')
    def _():
        goto(BASE + '/#/new')
        wait_js(EDITOR_HAS_EXAMPLE, 20)
        bad = clone(EXAMPLE)
        bad['integration']['rtol'] = -1
        bad['vehicle']['length'] = 'long'
        bad['bogus'] = 1
        set_spec(bad)
        click('#submit')
        wait_css('#errors li', 10)
        paths = js('return [...document.querySelectorAll("#errors li")].map((l) => l.dataset.path);')
        for p in ('integration.rtol', 'vehicle.length', 'bogus'):
            if p not in paths:
                return 'paths ' + ', '.join(paths)
        if not url().endswith('#/new'):
            return 'navigated away'
        if attr('#spec', 'aria-invalid') != 'true':
            return 'editor not marked invalid'
        # an error's path button selects that member in the editor
        selected = 'const t = document.querySelector("#spec"); return t.value.slice(t.selectionStart, t.selectionEnd);'
        click('#errors li[data-path="integration.rtol"] button')
        sel = js(selected)
        if sel != '-1':
            return f'selected "{sel}"'
        click('#errors li[data-path="bogus"] button')
        sel2 = js(selected)
        if sel2 != '"bogus"':
            return f'selected "{sel2}"'

    screenshot('new-errors.png')
    expected_status = []

    @check('bad JSON syntax is reported with line and column before submitting')
    def _():
        fill('#spec', '{\n  "name": "x",\n  "units": \n}')
        wait_js(r'return /Not valid JSON at line \d+, column \d+/.test(document.querySelector("#spec-status").textContent);', 5)
        before = url()
        click('#submit')
        time.sleep(0.2)
        if url() != before:
            return 'submitted invalid JSON'

    phase = 'uploads'

    # Wind soundings (issue 11): fixtures written here, in two native formats
    def uwyo_text():
        """A University of Wyoming TEXT:LIST table (7-character columns): a below-ground row
        without wind (line 7), a row without wind (line 10), a height out of order (line 15:
        3100 m after 3200 m) and a 2.5 km gap between 6700 and 9200 m (every other step at most
        900 geopotential m: under the 1 km geometric threshold)."""
        def row(p, hgt, drct, sknt, t):
            cells = [f'{p:7.1f}', f'{hgt:7d}', f'{t:7.1f}', f'{t - 5:7.1f}', f'{60:7d}', f'{5.0:7.2f}',
                     '       ' if drct is None else f'{drct:7d}', '       ' if sknt is None else f'{sknt:7d}',
                     f'{300.0:7.1f}', f'{320.0:7.1f}', f'{301.0:7.1f}']
            return ''.join(cells).rstrip()
        lines = ['72357 OUN Norman Observations at 12Z 22 May 2011', '',
                 '-' * 77,
                 '   PRES   HGHT   TEMP   DWPT   RELH   MIXR   DRCT   SKNT   THTA   THTE   THTV',
                 '    hPa      m      C      C      %   g/kg    deg   knot      K      K      K',
                 '-' * 77,
                 ' 1000.0    104']
        hs = [357, 600, 1000, 1500, 2000, 2600, 3200, 3100, 4000, 4900, 5800, 6700, 9200, 10100,
              11000, 11900, 12800, 13700, 14600, 15500]
        for i, hgt in enumerate(hs):
            p = 1013.25 * (1 - 2.25577e-5 * hgt) ** 5.25588
            wind = (None, None) if i == 2 else (250, int(10 + 90 * math.exp(-((hgt - 11500) / 4000) ** 2)))
            lines.append(row(p, hgt, wind[0], wind[1], 15.0 - 0.0065 * hgt))
        return '\n'.join(lines) + '\n'

    @check('a sounding by the file picker: QC and profile shown before submission, no submission without the azimuth, then flown')
    def _():
        click('#load-example')
        wait_js(EDITOR_HAS_EXAMPLE, 20)
        spec = clone(EXAMPLE)
        spec['name'] = 'uploaded spec'
        upload('#spec-file', 'spec.json', json.dumps(spec).encode())
        wait_js('return document.querySelector("#spec").value.includes("uploaded spec");', 20)
        upload('#wind-file', 'oun.txt', uwyo_text().encode())
        wait_js('return !!document.querySelector("#qc-levels");', 20)
        screenshot('sounding-qc.png')
        if 'uwyo' not in text('#qc-format'):
            return 'format: ' + text('#qc-format')
        # 21 data rows: the below-ground one and the windless one missing, 3100 after 3200 out of order
        if not re.search(r'21 read, 18 used, 3 dropped', text('#qc-levels')):
            return 'levels: ' + text('#qc-levels')
        rows = js('return [...document.querySelectorAll("#qc-dropped tbody tr")].map((r) => [+r.dataset.line, r.dataset.code, r.textContent]);')
        if [r[:2] for r in rows] != [[7, 'missing'], [10, 'missing'], [15, 'order']] or '3100 m follows 3200 m' not in rows[2][2]:
            return f'dropped rows: {rows}'
        gaps = js('return [...document.querySelectorAll("#qc-gaps li")].map((l) => l.textContent);')
        if len(gaps) != 1 or 'interpolated' not in gaps[0]:
            return f'gaps: {gaps}'
        for sel, want in (('#qc-bottom', 'MSL'), ('#qc-top', 'MSL'), ('#qc-elevation', 'ft')):
            if want not in text(sel):
                return f'{sel}: {text(sel)}'
        # before an azimuth: the speed is drawn, the editor holds the placeholder and no azimuth
        n_speed = js('const p = document.querySelector("#snd-svg path[data-series=speed]"); return p ? p.getAttribute("d").split(/[ML]/).length - 1 : 0;')
        if n_speed < 18:
            return f'speed profile has {n_speed} points (18 levels)'
        v = json.loads(value('#spec'))
        if v['wind'].get('sounding') != '@attached:oun.txt' or 'flight_azimuth' in v['wind']:
            return f'editor wind before the azimuth: {v["wind"]}'
        # submitting without the azimuth is refused in the page, naming the member
        click('#submit')
        wait_js('return !!document.querySelector("#errors li[data-path=\'wind.flight_azimuth\']");', 10)
        if UUID.search(url()):
            return 'submitted without an azimuth'
        if js('return document.activeElement && document.activeElement.id;') != 'snd-azimuth':
            return 'the azimuth field is not focused after the refusal'
        fill('#snd-azimuth', '90')
        wait_js('return !!document.querySelector("#snd-svg path[data-series=headwind]") && !!document.querySelector("#snd-svg path[data-series=crosswind]");', 20)
        if not js('return document.querySelectorAll("#snd-svg rect.gap").length === 1;'):
            return 'the gap is not shaded on the profile'
        v = json.loads(value('#spec'))
        if v['wind'].get('flight_azimuth') != 90:
            return f'editor wind after the azimuth: {v["wind"]}'
        screenshot('sounding-profile.png')
        click('#submit')
        t0 = time.monotonic()
        while not UUID.search(url()) and time.monotonic() - t0 < 10:
            if js('return !!document.querySelector("#errors li[data-path]") && !document.querySelector("#errors").dataset.stale && document.querySelector("#errors-summary").textContent.includes("Invalid");'):
                return 'server rejected: ' + text('#errors')
            time.sleep(0.1)
        if not UUID.search(url()):
            return 'did not land on the job page: ' + text('#errors-summary') + ' ' + text('#errors')
        jid = UUID.search(url()).group(1)
        wait_css('.titlebar .status[data-status="successful"]', 60)
        wait_css('#summary', 30)
        wait_css('#fig-wind img[data-loaded]', 60)
        st, body = api(f'/jobs/{jid}/results?variables=t')
        res = json.loads(body)
        qc = res.get('wind_qc') or {}
        if qc.get('format') != 'uwyo' or qc.get('levels_used') != 18 or res['spec']['wind'].get('flight_azimuth') != 90 \
                or not res['spec']['wind'].get('sounding', '').startswith('72357 OUN'):
            return f'the job did not fly the file: wind_qc {qc.get("format")} {qc.get("levels_used")}, spec wind azimuth {res["spec"]["wind"].get("flight_azimuth")}'
        wait_js('return !!document.querySelector("#wind-qc");', 20)
        if '18 used' not in text('#wind-qc') or 'uwyo' not in text('#wind-qc'):
            return 'the job page wind QC: ' + text('#wind-qc')

    def esc_text(bad):
        """An NCAR/EOL ESC file: 15 header lines, 1 s records every 5 m, `bad` records with QC
        code 3 on Qu (dropped as QC bad) and one (record 50) with 9999 wind markers."""
        hdr = ['Data Type:                         High Resolution Sounding/Ascending',
               'Project ID:                        FLEXASCENT-UI',
               'Release Site Type/Site ID:         XMR Cape Canaveral, FL',
               "Release Location (lon,lat,alt):    080 33.00'W, 28 28.80'N, -80.550, 28.480, 3.0",
               'UTC Release Time (y,m,d,h,m,s):    2011, 05, 22, 11:00:00'] + ['/'] * 6 + \
              ['Nominal Release Time (y,m,d,h,m,s):2011, 05, 22, 12:00:00',
               ' Time  Press  Temp  Dewpt  RH    Ucmp   Vcmp   spd   dir   Wcmp     Lon     Lat    Ele   Azi    Alt    Qp   Qt   Qrh  Qu   Qv   QdZ',
               '  sec    mb     C     C     %     m/s    m/s   m/s   deg   m/s      deg     deg    deg   deg     m    code code code code code code',
               '------ ------ ----- ----- ----- ------ ------ ----- ----- ----- -------- ------- ----- ----- ------- ---- ---- ---- ---- ---- ----']
        rows = []
        for i in range(600):
            alt = 3.0 + 5 * i
            u, v = 5 + alt / 200, -2.0
            qu = 3.0 if 100 <= i < 100 + bad else 1.0
            if i == 50:
                u = v = 9999.0
            spd = math.hypot(u, v) if u < 9000 else 999.0
            dr = (math.degrees(math.atan2(-u, -v)) % 360) if u < 9000 else 999.0
            rows.append(f'{i:6.1f} {1000 - i * 0.5:6.1f} {15.0:5.1f} {10.0:5.1f} {70.0:5.1f} {u:6.1f} {v:6.1f} {spd:5.1f} {dr:5.1f} {999.0:5.1f} {-80.55:8.3f} {28.48:7.3f} {999.0:5.1f} {999.0:5.1f} {alt:7.1f} {1.0:4.1f} {1.0:4.1f} {1.0:4.1f} {qu:4.1f} {1.0:4.1f} {9.0:4.1f}')
        return '\n'.join(hdr + rows) + '\n'

    @check('a sounding by drag and drop: ESC QC codes and markers dropped, a long list capped, removable')
    def _():
        goto(BASE + '/#/new')
        wait_js(EDITOR_HAS_EXAMPLE, 20)
        js('const dt = new DataTransfer();'
           'dt.items.add(new File([arguments[0]], "cape.cls", {type: "text/plain"}));'
           'const z = document.querySelector("#wind-drop");'
           'z.dispatchEvent(new DragEvent("dragover", {dataTransfer: dt, bubbles: true, cancelable: true}));'
           'z.dispatchEvent(new DragEvent("drop", {dataTransfer: dt, bubbles: true, cancelable: true}));', esc_text(250))
        wait_js('return !!document.querySelector("#qc-levels");', 20)
        if 'esc' not in text('#qc-format'):
            return 'format: ' + text('#qc-format')
        if not re.search(r'600 read, 349 used, 251 dropped', text('#qc-levels')):
            return 'levels: ' + text('#qc-levels')
        n = js('return document.querySelectorAll("#qc-dropped tbody tr").length;')
        first = js('return [...document.querySelectorAll("#qc-dropped tbody tr")].slice(0, 2).map((r) => r.dataset.code);')
        if n != 200 or first != ['missing', 'qc_bad']:
            return f'{n} dropped rows listed (want the first 200), first codes {first}'
        more = text('#qc-dropped-more')
        if '51 more' not in more or 'qc_bad 250' not in more or 'missing 1' not in more:
            return 'truncation note: ' + more
        if 'header' not in text('#qc-elevation'):
            return 'station elevation: ' + text('#qc-elevation')
        fill('#snd-azimuth', '45')
        wait_js('return !!document.querySelector("#snd-svg path[data-series=crosswind]");', 20)
        click('#snd-remove')
        wait_js('return document.querySelector("#snd-body").hidden;', 10)
        v = json.loads(value('#spec'))
        if 'wind' in v and str(v['wind'].get('sounding', '')).startswith('@attached:'):
            return 'the placeholder stayed in the spec after removal'

    @check('a large headwind-only CSV (20,000 levels) by the picker: no azimuth asked, attached, runs')
    def _():
        goto(BASE + '/#/new')
        wait_js(EDITOR_HAS_EXAMPLE, 20)
        lines = ['altitude_ft,headwind_fps']
        for i in range(20000):
            lines.append(f'{i * 5},{100 * math.sin(i / 700) + 30 * math.sin(i / 37):.3f}')
        upload('#wind-file', 'dense.csv', ('\n'.join(lines) + '\n').encode())
        wait_js('return !!document.querySelector("#qc-levels") && document.querySelector("#qc-levels").textContent.includes("20,000");', 30)
        wait_js('return document.querySelector("#spec").value.includes("@attached:dense.csv");', 20)
        if len(value('#spec')) > 100_000:
            return 'the CSV went into the editor'
        if not re.search('20,000 read, 20,000 used', text('#qc-levels')):
            return 'levels: ' + text('#qc-levels')
        if not js('return document.querySelector("#snd-azimuth").disabled;'):
            return 'the azimuth is asked for a headwind-only csv'
        if not js('return !!document.querySelector("#snd-svg path[data-series=headwind]");'):
            return 'no headwind drawn'
        click('#submit')
        wait_url(UUID, 15)
        wait_css('.titlebar .status[data-status="successful"]', 60)

    phase = 'failed'

    @check('a failed flight shows the reason')
    def _():
        # a step-size floor the flight cannot keep: it fails a few seconds after lift-off
        spec = clone(EXAMPLE)
        spec['name'] = 'fails at its step-size floor'
        spec['integration'].update({'dt_min': 0.0009, 'rtol': 1e-13, 'atol': 1e-14})
        submit_spec(spec)
        wait_css('.titlebar .status[data-status="failed"]', 60)
        reason = text('#fail-reason')
        if not reason or len(reason) < 10:
            return f'reason: {reason}'
        print('  reason:', reason, flush=True)
        if is_visible('#cancel'):
            return 'cancel still shown'
        # its partial history up to the failure is shown like a result (summary and figures)
        wait_css('#summary', 30)
        wait_js('const imgs = [...document.querySelectorAll("#figures img")];'
                'return imgs.length > 0 && imgs.every((i) => i.complete && i.naturalWidth > 0);', 90)

    screenshot('failed.png')

    phase = 'cancel'

    @check('cancel a long running job: it is dismissed')
    def _():
        spec = clone(EXAMPLE)
        spec['name'] = 'long job to cancel'
        # long by its steps (dt_max), not by its samples: 14,000 samples stay inside the daemon's
        # result budget (--result-max)
        spec['integration'].update({'t_final': 140, 'dt_max': 0.0005, 'output_interval': 0.01})
        submit_spec(spec)
        wait_css('.titlebar .status[data-status="running"]', 20)
        wait_js('return Number(document.querySelector("#job-progress").getAttribute("aria-valuenow")) > 0;', 20)
        wait_css('#cancel')
        screenshot('running.png')
        click('#cancel')
        wait_css('.titlebar .status[data-status="dismissed"]', 5)
        if is_visible('#cancel'):
            return 'cancel button still visible'
        _, body = api('/jobs/' + UUID.search(url()).group(1))
        st = json.loads(body).get('status')
        if st != 'dismissed':
            return f'server says {st}'

    campaign_phase()

    phase = 'narrow'

    @check('narrow screen (390 px): no horizontal scroll, stacked layout')
    def _():
        set_viewport(390, 844)
        goto(BASE + '/#/jobs/' + state['job'])
        wait_js(ALL_FIGURES, 90, 9)
        w = js('return document.documentElement.scrollWidth;')
        if w > 392:
            return f'page is {w} px wide'
        screenshot('job-narrow.png', full=True)
        screenshot('job-narrow-top.png')
        goto(BASE + '/#/')
        wait_css('#jobs tbody tr')
        w2 = js('return document.documentElement.scrollWidth;')
        if w2 > 392:
            return f'job list is {w2} px wide'
        display = js('return getComputedStyle(document.querySelector("#jobs tbody tr")).display;')
        if display != 'block':
            return 'rows not stacked: ' + display
        screenshot('list-narrow.png', full=True)
        goto(BASE + '/#/new')
        wait_js(EDITOR_HAS_EXAMPLE, 20)
        w3 = js('return document.documentElement.scrollWidth;')
        if w3 > 392:
            return f'new-job page is {w3} px wide'
        screenshot('new-narrow.png')

    # ---------------------------------------------------------------- token mode: a new tab
    drain()
    first_tab = driver.current_window_handle
    driver.switch_to.new_window('tab')
    token_tab = driver.current_window_handle
    driver.switch_to.window(first_tab)
    driver.close()                                   # the open-daemon page is done
    driver.switch_to.window(token_tab)
    set_viewport(1360, 900)
    phase = 'token'
    label = 'token'
    expected_status = [401]

    @check('token mode: the UI asks for the token, rejects a wrong one')
    def _():
        goto(TBASE + '/')
        wait_css('#token-dialog[open]', 10)
        screenshot('token-dialog.png')
        focused = js('return document.activeElement.id;')
        if focused != 'token-input':
            return f'focus on {focused}'
        fill('#token-input', 'wrong-token')
        press(Keys.ENTER)
        wait_js('return /not accepted/.test(document.querySelector("#token-error").textContent);', 10)
        if not js('return !!document.querySelector("#token-dialog[open]");'):
            return 'dialog closed on a wrong token'
        fill('#token-input', TOKEN)
        press(Keys.ENTER)
        try:
            wait_css('#token-dialog[open]', 10, 'detached')
        except TimeoutException:
            pass
        if js('return !!document.querySelector("#token-dialog[open]");'):
            return 'dialog still open'
        wait_js(r'return /\d+ jobs? · updated/.test(document.body.textContent);', 10)

    expected_status = []

    @check('token mode: submit, figures (fetched with the header), CSV; asked once')
    def _():
        click('a[data-nav="new"]')
        wait_js(EDITOR_HAS_EXAMPLE, 15)
        click('#submit')
        wait_url(UUID, 15)
        wait_css('.titlebar .status[data-status="successful"]', 60)
        wait_js(ALL_FIGURES, 90, 9)
        _, data = download('#dl-csv')
        header = data.decode('utf-8').split('\n')[0]
        if not header.startswith('t [s],'):
            return 'csv header ' + header[:40]
        stored = js('return sessionStorage.getItem("flexascent.token");')
        if stored != TOKEN:
            return 'token not in sessionStorage'
        driver.refresh()
        wait_css('#figures img[data-loaded]', 60)
        if js('return !!document.querySelector("#token-dialog[open]");'):
            return 'asked again after a reload'
        # without the token the API refuses: the UI really sends it
        code, _ = api('/jobs', base=TBASE)
        if code != 401:
            return f'daemon answered {code} without a token'

    phase = 'end'

    @check('no console errors or warnings, no uncaught exceptions')
    def _():
        if console_problems:
            return f'{len(console_problems)}: ' + ' || '.join(console_problems[:5])


try:
    main()
    rc = 0
except Exception as e:  # noqa: BLE001
    traceback.print_exc()
    record(False, 'ui driver', f'{type(e).__name__}: {e}')
    rc = 1
finally:
    try:
        driver.quit()
    except Exception:  # noqa: BLE001
        pass
    shutil.rmtree(user_dir, ignore_errors=True)
    shutil.rmtree(downloads, ignore_errors=True)
    watchdog.cancel()
sys.exit(rc)
