// Drives the flexascent UI in Debian's headless Chromium with playwright-core (run by run.sh,
// which starts the daemons).  Every wait is bounded; each check writes "ok NAME" or
// "fail NAME<TAB>DETAIL" to $FA_RESULTS.  Screenshots go to $FA_ARTIFACTS.
import { chromium } from 'playwright-core';
import { appendFileSync, readFileSync, mkdtempSync, rmSync } from 'node:fs';
import { createHash } from 'node:crypto';
import { join } from 'node:path';
import { tmpdir } from 'node:os';

const env = (k) => { if (!process.env[k]) throw new Error(`${k} not set`); return process.env[k]; };
const BASE = env('FA_URL'), TBASE = env('FA_TOKEN_URL'), TOKEN = env('FA_TOKEN');
const ART = env('FA_ARTIFACTS'), RESULTS = env('FA_RESULTS');
const EXAMPLE = JSON.parse(readFileSync(env('FA_EXAMPLE'), 'utf8'));
const UUID = /#\/jobs\/([0-9a-f-]{36})$/;

// Whole-run watchdog (run.sh has its own `timeout` too).
const watchdog = setTimeout(() => { console.error('ui.test: watchdog expired'); process.exit(3); }, 330_000);

let failures = 0;
function record(ok, name, detail) {
  appendFileSync(RESULTS, ok ? `ok\t${name}\n` : `fail\t${name}\t${String(detail).replace(/\s+/g, ' ').slice(0, 400)}\n`);
  console.log(`  ui: ${ok ? 'passed' : 'FAILED'} ${name}${ok ? '' : ': ' + detail}`);
  if (!ok) failures++;
}
// check(name, async fn): fn throws or returns a string (failure detail) / true-ish for ok.
async function check(name, fn) {
  try {
    const r = await fn();
    if (typeof r === 'string') record(false, name, r); else record(true, name);
  } catch (e) {
    record(false, name, e && e.message ? e.message.split('\n')[0] : e);
  }
}
const clone = (o) => JSON.parse(JSON.stringify(o));
const sha = (b) => createHash('sha256').update(b).digest('hex');

// Console discipline: every console error or warning and every uncaught exception counts,
// except the network lines Chromium prints for a response status this phase expects.
const consoleProblems = [];
let phase = 'start';
let expectedStatus = [];
function watch(page, label) {
  page.on('console', (m) => {
    if (m.type() !== 'error' && m.type() !== 'warning') return;
    const t = m.text();
    const allowed = expectedStatus.some((s) => t.includes(`status of ${s}`));
    if (!allowed) consoleProblems.push(`[${label}/${phase}] ${m.type()}: ${t}`);
  });
  page.on('pageerror', (e) => consoleProblems.push(`[${label}/${phase}] pageerror: ${e.message}`));
}

const ARGS = ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync',
  '--disable-dev-shm-usage'];
async function launch() {
  const dir = mkdtempSync(join(process.env.FA_TMP || tmpdir(), 'chromium-'));
  // launchPersistentContext is how playwright takes a fresh --user-data-dir.
  const ctx = await chromium.launchPersistentContext(dir, {
    executablePath: '/usr/bin/chromium', headless: true, args: ARGS, acceptDownloads: true,
    viewport: { width: 1360, height: 900 }, timeout: 60_000,
  });
  ctx.setDefaultTimeout(20_000);
  return { ctx, dir };
}

// The bytes behind an <img> whose src is a blob: URL (what the UI made from a fetch).
async function imgDigest(page, sel) {
  return page.$eval(sel, async (img) => {
    const b = await (await fetch(img.src)).arrayBuffer();
    const v = new Uint8Array(b);
    let h = 0;
    for (let i = 0; i < v.length; i++) h = (h * 31 + v[i]) >>> 0;
    return `${v.length}:${h}`;
  });
}

// Typing a 3000-line text into a textarea is slow in Chromium (insertText re-lays out every
// line): fill one line of JSON, then let the UI's Format button pretty-print it.
async function setSpec(page, spec) {
  await page.fill('#spec', typeof spec === 'string' ? spec : JSON.stringify(spec));
  if (typeof spec !== 'string') await page.click('#format');
}

async function submitSpec(page, spec) {
  await page.goto(BASE + '/#/new');
  await page.waitForFunction(() => document.querySelector('#spec') && document.querySelector('#spec').value.includes('"vehicle"'), null, { timeout: 15_000 });
  await setSpec(page, spec);
  await page.click('#submit');
  await page.waitForURL(UUID, { timeout: 15_000 });
  return UUID.exec(page.url())[1];
}

async function main() {
  const { ctx, dir } = await launch();
  const page = ctx.pages()[0] || await ctx.newPage();
  watch(page, 'open');
  let jobId = null;

  phase = 'list';
  await check('GET / serves the UI (title, job list, nav)', async () => {
    const res = await page.goto(BASE + '/');
    if (res.status() !== 200) return `status ${res.status()}`;
    await page.waitForSelector('text=New job');
    await page.waitForFunction(() => document.title.includes('flexascent'));
    const css = await page.evaluate(() => getComputedStyle(document.querySelector('.top')).display);
    if (css !== 'flex') return 'app.css not applied';
  });
  await check('the UI fetches nothing but its own origin', async () => {
    const hosts = new Set();
    page.on('request', (r) => hosts.add(new URL(r.url()).origin));
    await page.reload();
    await page.waitForSelector('text=New job');
    await page.waitForTimeout(300);
    const other = [...hosts].filter((h) => h !== BASE && !h.startsWith('data:') && h !== 'null');
    if (other.length) return 'requests to ' + other.join(', ');
  });

  phase = 'new-example';
  await check('New job starts from the built-in example', async () => {
    await page.click('a[data-nav="new"]');
    await page.waitForFunction(() => document.querySelector('#spec').value.includes('"vehicle"'), null, { timeout: 15_000 });
    const v = JSON.parse(await page.inputValue('#spec'));
    if (!v.vehicle || !v.wind || !v.integration) return 'example spec incomplete';
    const st = await page.textContent('#spec-status');
    if (!/JSON ok/.test(st)) return 'status: ' + st;
  });
  await check('submit the example and land on its job page', async () => {
    const spec = JSON.parse(await page.inputValue('#spec'));
    spec.name = 'UI example RV-1';
    await setSpec(page, spec);
    await page.click('#submit');
    await page.waitForURL(UUID, { timeout: 15_000 });
    jobId = UUID.exec(page.url())[1];
    await page.waitForSelector('#job-progress');
  });
  await check('progress bar reaches 100 % and the status is successful', async () => {
    const seen = new Set();
    const t0 = Date.now();
    while (Date.now() - t0 < 60_000) {
      const v = await page.getAttribute('#job-progress', 'aria-valuenow');
      seen.add(v);
      if (v === '100') break;
      await page.waitForTimeout(50);
    }
    if (!seen.has('100')) return 'progress never reached 100: ' + [...seen].join(',');
    const pct = await page.textContent('#job-progress .pct');
    if (pct.trim() !== '100 %') return 'printed ' + pct;
    await page.waitForSelector('.titlebar .status[data-status="successful"]', { timeout: 10_000 });
    if ((await page.textContent('#job-name')) !== 'UI example RV-1') return 'job name not shown';
  });
  await check('summary: max q (time, Mach, altitude), alpha, gimbal, stations, solver', async () => {
    await page.waitForSelector('#summary', { timeout: 20_000 });
    const q = await page.$$eval('#peaks tr[data-peak="max_q"] td', (tds) => tds.map((t) => t.textContent));
    if (q.length !== 4 || q.some((c) => c.includes('—'))) return 'max q row: ' + q.join(' | ');
    for (const k of ['max_alpha', 'max_gimbal'])
      if (!(await page.$(`#peaks tr[data-peak="${k}"]`))) return k + ' missing';
    const st = await page.$$eval('#stations tbody tr', (r) => r.length);
    if (st !== EXAMPLE.outputs.stations.length) return `${st} station rows`;
    // the rigid comparison: a flexible/rigid ratio per station, a number a little above 1
    const ratios = await page.$$eval('#stations td[data-ratio]', (tds) => tds.map((t) => parseFloat(t.textContent)));
    if (ratios.length !== EXAMPLE.outputs.stations.length || ratios.some((r) => !(r > 1 && r < 1.5)))
      return 'flexible/rigid ratios: ' + ratios.join(', ');
    const solver = await page.textContent('#solver');
    if (!solver.includes(EXAMPLE.integration.method || 'rk4-richardson') || !/RHS evaluations/.test(solver)) return 'solver table: ' + solver;
  });
  await check('every figure loads (9 PNGs, naturalWidth > 0; no margins without allowables)', async () => {
    await page.waitForFunction(() => {
      const imgs = [...document.querySelectorAll('#figures img')];
      return imgs.length === 9 && imgs.every((i) => i.complete && i.naturalWidth > 0);
    }, null, { timeout: 90_000 });
    const names = await page.$$eval('#figures img', (imgs) => imgs.map((i) => `${i.dataset.figure}:${i.naturalWidth}x${i.naturalHeight}`));
    console.log('  figures', names.join(' '));
    const want = ['wind', 'trajectory', 'attitude', 'modes', 'slosh', 'bending', 'bending-envelope', 'deformed', 'q-alpha'];
    for (const w of want) if (!names.some((n) => n.startsWith(w + ':'))) return 'missing ' + w;
    if (names.some((n) => n.startsWith('margins:'))) return 'margins figure without allowables';
  });
  await check('verdict first on the job page: not assessed without allowables', async () => {
    const first = await page.$eval('#results', (r) => r.firstElementChild && r.firstElementChild.id);
    if (first !== 'verdict') return 'first element of the results: ' + first;
    if ((await page.getAttribute('#verdict', 'data-go')) !== 'none') return 'data-go ' + (await page.getAttribute('#verdict', 'data-go'));
    if (!/not assessed/.test(await page.textContent('#verdict h2'))) return 'heading: ' + (await page.textContent('#verdict h2'));
  });
  await page.screenshot({ path: join(ART, 'job-wide.png'), fullPage: true });
  // the README picture (copied by hand to docs/ui.png): the job page at 80 % zoom
  await page.setViewportSize({ width: 1280, height: 1000 });
  await page.evaluate(() => { document.body.style.zoom = '0.8'; window.scrollTo(0, 0); });
  await page.waitForTimeout(200);
  await page.screenshot({ path: join(ART, 'readme.png') });
  await page.evaluate(() => { document.body.style.zoom = ''; });
  await page.setViewportSize({ width: 1360, height: 900 });
  await page.screenshot({ path: join(ART, 'job-top.png') });

  await check('time slider re-renders the deformed figure (keyboard)', async () => {
    const before = await imgDigest(page, 'img[data-figure="deformed"]');
    const tBefore = await page.textContent('#time-out');
    const loads = await page.getAttribute('img[data-figure="deformed"]', 'data-loaded');
    await page.focus('#time');
    await page.keyboard.press('Home');                 // t = 0 s
    await page.waitForFunction((n) => {
      const i = document.querySelector('img[data-figure="deformed"]');
      return i.dataset.loaded !== n && i.complete && i.naturalWidth > 0 && i.dataset.time === '0.0';
    }, loads, { timeout: 30_000 });
    const after = await imgDigest(page, 'img[data-figure="deformed"]');
    const tAfter = await page.textContent('#time-out');
    if (before === after) return 'image bytes unchanged ' + before;
    if (tBefore === tAfter || !/t = 0\.0 s/.test(tAfter)) return `time label ${tBefore} -> ${tAfter}`;
    // then a pointer-free jump by arrow keys and the value moves by one output interval
    await page.keyboard.press('ArrowRight');
    if (!/t = 0\.1 s/.test(await page.textContent('#time-out'))) return 'ArrowRight did not step 0.1 s';
    await page.waitForFunction(() => document.querySelector('img[data-figure="deformed"]').dataset.time === '0.1', null, { timeout: 30_000 });
  });
  await page.screenshot({ path: join(ART, 'deformed-t0.png'), clip: await page.$eval('#fig-deformed', (e) => { const r = e.getBoundingClientRect(); return { x: r.x, y: r.y + window.scrollY, width: r.width, height: r.height }; }), fullPage: true });

  await check('download the CSV: header names the histories with units', async () => {
    const [dl] = await Promise.all([page.waitForEvent('download', { timeout: 20_000 }), page.click('#dl-csv')]);
    const path = await dl.path();
    const text = readFileSync(path, 'utf8');
    const header = text.split('\n')[0];
    if (!header.startsWith('t [s],altitude [ft]')) return 'header: ' + header.slice(0, 80);
    if (!/bending_moment\[0\] \[lbf\*ft\]/.test(header)) return 'no bending_moment column';
    const rows = text.trim().split('\n').length - 1;
    if (rows !== 1001) return rows + ' rows';
    if (!dl.suggestedFilename().endsWith('.csv')) return 'file name ' + dl.suggestedFilename();
  });
  await check('download the result JSON', async () => {
    const [dl] = await Promise.all([page.waitForEvent('download', { timeout: 20_000 }), page.click('#dl-json')]);
    const doc = JSON.parse(readFileSync(await dl.path(), 'utf8'));
    if (doc.format !== 'flexascent-result' || !doc.summary || !doc.histories.t) return 'not a result document';
    if (doc.histories.t.length !== 1001) return 'decimated: ' + doc.histories.t.length;
  });

  // The verdict: the example with a crosswind (30 deg off the azimuth) and allowables that the
  // flight cannot meet, then with generous ones.
  phase = 'verdict';
  const assessed = (allow) => {
    const s = clone(EXAMPLE);
    s.name = 'UI verdict';
    const w = s.wind;
    s.wind = { altitude: w.altitude, speed: w.headwind.map((v) => Math.abs(v)),
      direction: w.headwind.map((v) => (v >= 0 ? 30 : 210)), flight_azimuth: 0 };
    s.allowables = allow;
    return s;
  };
  await check('NO-GO verdict shown first: word, controlling station, violations table', async () => {
    await submitSpec(page, assessed({ line_load: [{ from: 0, to: 180, compression: 10000, tension: 40000 }], q_alpha: 2000 }));
    await page.waitForSelector('#verdict', { timeout: 60_000 });
    const first = await page.$eval('#results', (r) => r.firstElementChild && r.firstElementChild.id);
    if (first !== 'verdict') return 'first element of the results: ' + first;
    if ((await page.textContent('#verdict-word')) !== 'NO-GO') return 'word: ' + (await page.textContent('#verdict-word'));
    if ((await page.getAttribute('#verdict', 'data-go')) !== 'nogo') return 'data-go';
    const crit = await page.$$eval('#violations tbody tr', (rs) => rs.map((r) => r.dataset.criterion));
    if (!crit.includes('line_load_compression') || !crit.includes('q_alpha')) return 'violations: ' + crit.join(',');
    const ctl = await page.textContent('#controlling');
    if (!/controlling station x = \d/.test(ctl) || !/ft/.test(ctl)) return 'controlling: ' + ctl;
    // the least margin is negative and the table's margins are all negative
    const ms = await page.$$eval('#violations td[data-label="Margin"]', (tds) => tds.map((t) => parseFloat(t.textContent)));
    if (!ms.length || ms.some((m) => !(m < 0))) return 'margins: ' + ms.join(',');
  });
  await check('the controlling station is highlighted on the deformed-vehicle figure; margins figure loads', async () => {
    await page.waitForFunction(() => {
      const imgs = [...document.querySelectorAll('#figures img')];
      return imgs.length === 10 && imgs.every((i) => i.complete && i.naturalWidth > 0);
    }, null, { timeout: 90_000 });
    // the red dashed marker (200, 30, 30) in the deformed figure: a tall column of red pixels
    const red = await page.$eval('img[data-figure="deformed"]', (img) => {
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
      return Math.max(...cols) / c.height;
    });
    if (!(red > 0.2)) return `no controlling-station marker (tallest red column ${red.toFixed(3)} of the height)`;
    await page.screenshot({ path: join(ART, 'verdict-nogo.png') });
  });
  await check('GO verdict with generous allowables', async () => {
    await submitSpec(page, assessed({ line_load: [{ from: 0, to: 180, compression: 1e6, tension: 1e6 }], factor_of_safety: 1.4 }));
    await page.waitForSelector('#verdict', { timeout: 60_000 });
    if ((await page.textContent('#verdict-word')) !== 'GO') return 'word: ' + (await page.textContent('#verdict-word'));
    if (await page.$('#violations')) return 'violations table shown for GO';
    if (!/\+\d/.test(await page.textContent('#controlling'))) return 'least margin not positive: ' + (await page.textContent('#controlling'));
  });

  phase = 'list';
  await check('job list: name, status, 100 % bar, filter by status, live', async () => {
    await page.click('a[data-nav="jobs"]');
    const row = `tr[data-job="${jobId}"]`;
    await page.waitForSelector(row);
    const name = await page.textContent(`${row} td.name a`);
    if (name !== 'UI example RV-1') return 'name ' + name;
    if ((await page.getAttribute(`${row} [role="progressbar"]`, 'aria-valuenow')) !== '100') return 'bar not 100';
    if ((await page.getAttribute(`${row} .status`, 'data-status')) !== 'successful') return 'status';
    const created = await page.textContent(`${row} td[data-label="Created"]`);
    const finished = await page.textContent(`${row} td[data-label="Finished"]`);
    if (!/^\d{4}-\d\d-\d\d \d\d:\d\d:\d\d$/.test(created) || !/^\d{4}/.test(finished)) return `times ${created} / ${finished}`;
    await page.selectOption('#filter', 'failed');
    await page.waitForSelector(row, { state: 'detached', timeout: 5000 });
    await page.selectOption('#filter', 'successful');
    await page.waitForSelector(row, { timeout: 5000 });
    await page.selectOption('#filter', '');
    // live: a job submitted behind the page's back appears without a reload
    const res = await fetch(BASE + '/processes/flight/execution', {
      method: 'POST', headers: { 'Content-Type': 'application/json', Prefer: 'respond-async' },
      body: JSON.stringify({ inputs: { ...clone(EXAMPLE), name: 'curl-submitted' } }),
    });
    const id2 = (await res.json()).jobID;
    await page.waitForSelector(`tr[data-job="${id2}"] .status[data-status="successful"]`, { timeout: 20_000 });
  });
  await page.screenshot({ path: join(ART, 'list.png') });

  phase = 'keyboard';
  await check('keyboard: Tab reaches real controls with a visible focus ring', async () => {
    await page.goto(BASE + '/#/');
    await page.reload();
    await page.waitForSelector('#jobs tbody tr');
    const seen = [];
    for (let i = 0; i < 9; i++) {
      await page.keyboard.press('Tab');
      seen.push(await page.evaluate(() => {
        const e = document.activeElement;
        const cs = getComputedStyle(e);
        return { tag: e.tagName, text: (e.textContent || e.id || '').trim().slice(0, 20), outline: cs.outlineStyle !== 'none' && parseFloat(cs.outlineWidth) >= 2 };
      }));
    }
    if (seen[0].text !== 'Skip to content') return 'first Tab: ' + JSON.stringify(seen[0]);
    // BODY is where focus goes when it wraps past the last control into the browser's chrome
    const bad = seen.filter((s) => s.tag !== 'BODY' && (!['A', 'BUTTON', 'SELECT', 'INPUT', 'TEXTAREA'].includes(s.tag) || !s.outline));
    if (bad.length) return 'focus on ' + JSON.stringify(seen);
    if (!seen.some((s) => s.text === 'New job')) return 'New job not reachable: ' + JSON.stringify(seen);
    // Enter on a job link opens it
    await page.focus(`tr[data-job="${jobId}"] td.name a`);
    await page.keyboard.press('Enter');
    await page.waitForURL(UUID, { timeout: 5000 });
  });

  phase = 'broken-spec';
  expectedStatus = [400];
  await check('broken spec: server errors listed next to the editor by field path', async () => {
    await page.goto(BASE + '/#/new');
    await page.waitForFunction(() => document.querySelector('#spec').value.includes('"vehicle"'));
    const bad = clone(EXAMPLE);
    bad.integration.rtol = -1;
    bad.vehicle.length = 'long';
    bad.bogus = 1;
    await setSpec(page, bad);
    await page.click('#submit');
    await page.waitForSelector('#errors li', { timeout: 10_000 });
    const paths = await page.$$eval('#errors li', (lis) => lis.map((l) => l.dataset.path));
    for (const p of ['integration.rtol', 'vehicle.length', 'bogus'])
      if (!paths.includes(p)) return 'paths ' + paths.join(', ');
    if (!page.url().endsWith('#/new')) return 'navigated away';
    if ((await page.getAttribute('#spec', 'aria-invalid')) !== 'true') return 'editor not marked invalid';
    // an error's path button selects that member in the editor
    await page.click('#errors li[data-path="integration.rtol"] button');
    const sel = await page.$eval('#spec', (t) => t.value.slice(t.selectionStart, t.selectionEnd));
    if (sel !== '-1') return `selected "${sel}"`;
    await page.click('#errors li[data-path="bogus"] button');
    const sel2 = await page.$eval('#spec', (t) => t.value.slice(t.selectionStart, t.selectionEnd));
    if (sel2 !== '"bogus"') return `selected "${sel2}"`;
  });
  await page.screenshot({ path: join(ART, 'new-errors.png') });
  expectedStatus = [];
  await check('bad JSON syntax is reported with line and column before submitting', async () => {
    await page.fill('#spec', '{\n  "name": "x",\n  "units": \n}');
    await page.waitForFunction(() => /Not valid JSON at line \d+, column \d+/.test(document.querySelector('#spec-status').textContent), null, { timeout: 5000 });
    const before = page.url();
    await page.click('#submit');
    await page.waitForTimeout(200);
    if (page.url() !== before) return 'submitted invalid JSON';
  });

  phase = 'uploads';
  await check('upload a spec file and a wind CSV (header with units), run it', async () => {
    await page.click('#load-example');
    await page.waitForFunction(() => document.querySelector('#spec').value.includes('"vehicle"'));
    const spec = clone(EXAMPLE);
    spec.name = 'uploaded spec';
    await page.setInputFiles('#spec-file', { name: 'spec.json', mimeType: 'application/json', buffer: Buffer.from(JSON.stringify(spec)) });
    await page.waitForFunction(() => document.querySelector('#spec').value.includes('uploaded spec'));
    let csv = 'altitude_m,speed_mps,direction_deg\n';
    for (let i = 0; i <= 40; i++) csv += `${i * 500},${(20 + 40 * Math.exp(-(((i * 500 - 11000) / 3000) ** 2))).toFixed(2)},270\n`;
    await page.setInputFiles('#wind-file', { name: 'jet.csv', mimeType: 'text/csv', buffer: Buffer.from(csv) });
    await page.waitForFunction(() => /altitude \[m\]/.test(document.querySelector('#wind-info').textContent));
    const info = await page.textContent('#wind-info');
    if (!/41 levels/.test(info) || !/speed \[m\/s\]/.test(info) || !/direction \[deg\]/.test(info)) return 'wind info: ' + info;
    const v = JSON.parse(await page.inputValue('#spec'));
    if (v.name !== 'uploaded spec' || typeof v.wind.csv !== 'string' || !v.wind.csv.startsWith('altitude_m')) return 'editor spec not updated';
    if (v.wind.flight_azimuth !== 90) return 'speed/direction CSV without flight_azimuth';
    await page.click('#submit');
    const t0 = Date.now();
    while (!UUID.test(page.url()) && Date.now() - t0 < 10_000) {
      if (await page.$('#errors li')) return 'server rejected: ' + (await page.textContent('#errors'));
      await page.waitForTimeout(100);
    }
    if (!UUID.test(page.url())) return 'did not land on the job page';
    await page.waitForSelector('.titlebar .status[data-status="successful"]', { timeout: 60_000 });
    await page.waitForSelector('#fig-wind img[data-loaded]', { timeout: 60_000 });
  });

  await check('a large wind CSV (20,000 levels) stays attached, not in the editor, and runs', async () => {
    await page.goto(BASE + '/#/new');
    await page.waitForFunction(() => document.querySelector('#spec').value.includes('"vehicle"'));
    let csv = 'altitude_ft,headwind_fps\n';
    for (let i = 0; i < 20000; i++) csv += `${i * 5},${(100 * Math.sin(i / 700) + 30 * Math.sin(i / 37)).toFixed(3)}\n`;
    await page.setInputFiles('#wind-file', { name: 'dense.csv', mimeType: 'text/csv', buffer: Buffer.from(csv) });
    await page.waitForFunction(() => document.querySelector('#spec').value.includes('@attached:dense.csv'));
    if ((await page.inputValue('#spec')).length > 100_000) return 'the CSV went into the editor';
    if (!/20,000 levels/.test(await page.textContent('#wind-info'))) return 'wind info: ' + (await page.textContent('#wind-info'));
    await page.click('#submit');
    await page.waitForURL(UUID, { timeout: 15_000 });
    await page.waitForSelector('.titlebar .status[data-status="successful"]', { timeout: 60_000 });
  });

  phase = 'failed';
  await check('a failed flight shows the reason', async () => {
    // a step-size floor the flight cannot keep: it fails a few seconds after lift-off
    const spec = clone(EXAMPLE);
    spec.name = 'fails at its step-size floor';
    Object.assign(spec.integration, { dt_min: 0.0009, rtol: 1e-13, atol: 1e-14 });
    await submitSpec(page, spec);
    await page.waitForSelector('.titlebar .status[data-status="failed"]', { timeout: 60_000 });
    const reason = await page.textContent('#fail-reason');
    if (!reason || reason.length < 10) return 'reason: ' + reason;
    console.log('  reason:', reason);
    if (await page.isVisible('#cancel')) return 'cancel still shown';
    // its partial history up to the failure is shown like a result (summary and figures)
    await page.waitForSelector('#summary', { timeout: 30_000 });
    await page.waitForFunction(() => {
      const imgs = [...document.querySelectorAll('#figures img')];
      return imgs.length > 0 && imgs.every((i) => i.complete && i.naturalWidth > 0);
    }, null, { timeout: 90_000 });
  });
  await page.screenshot({ path: join(ART, 'failed.png') });

  phase = 'cancel';
  await check('cancel a long running job: it is dismissed', async () => {
    const spec = clone(EXAMPLE);
    spec.name = 'long job to cancel';
    spec.integration.t_final = 140;
    spec.integration.dt_max = 0.0005;
    spec.integration.output_interval = 0.001;
    await submitSpec(page, spec);
    await page.waitForSelector('.titlebar .status[data-status="running"]', { timeout: 20_000 });
    await page.waitForFunction(() => Number(document.querySelector('#job-progress').getAttribute('aria-valuenow')) > 0, null, { timeout: 20_000 });
    await page.waitForSelector('#cancel', { state: 'visible' });
    await page.screenshot({ path: join(ART, 'running.png') });
    await page.click('#cancel');
    await page.waitForSelector('.titlebar .status[data-status="dismissed"]', { timeout: 5_000 });
    if (await page.isVisible('#cancel')) return 'cancel button still visible';
    const api = await (await fetch(BASE + '/jobs/' + UUID.exec(page.url())[1])).json();
    if (api.status !== 'dismissed') return 'server says ' + api.status;
  });

  phase = 'narrow';
  await check('narrow screen (390 px): no horizontal scroll, stacked layout', async () => {
    await page.setViewportSize({ width: 390, height: 844 });
    await page.goto(BASE + '/#/jobs/' + jobId);
    await page.waitForFunction(() => {
      const imgs = [...document.querySelectorAll('#figures img')];
      return imgs.length === 9 && imgs.every((i) => i.complete && i.naturalWidth > 0);
    }, null, { timeout: 90_000 });
    const w = await page.evaluate(() => document.documentElement.scrollWidth);
    if (w > 392) return 'page is ' + w + ' px wide';
    await page.screenshot({ path: join(ART, 'job-narrow.png'), fullPage: true });
    await page.screenshot({ path: join(ART, 'job-narrow-top.png') });
    await page.goto(BASE + '/#/');
    await page.waitForSelector('#jobs tbody tr');
    const w2 = await page.evaluate(() => document.documentElement.scrollWidth);
    if (w2 > 392) return 'job list is ' + w2 + ' px wide';
    const display = await page.$eval('#jobs tbody tr', (tr) => getComputedStyle(tr).display);
    if (display !== 'block') return 'rows not stacked: ' + display;
    await page.screenshot({ path: join(ART, 'list-narrow.png'), fullPage: true });
    await page.goto(BASE + '/#/new');
    await page.waitForFunction(() => document.querySelector('#spec').value.includes('"vehicle"'));
    const w3 = await page.evaluate(() => document.documentElement.scrollWidth);
    if (w3 > 392) return 'new-job page is ' + w3 + ' px wide';
    await page.screenshot({ path: join(ART, 'new-narrow.png') });
  });
  await page.close();

  // ------------------------------------------------------------------ token mode
  phase = 'token';
  expectedStatus = [401];
  const tpage = await ctx.newPage();
  watch(tpage, 'token');
  await check('token mode: the UI asks for the token, rejects a wrong one', async () => {
    await tpage.goto(TBASE + '/');
    await tpage.waitForSelector('#token-dialog[open]', { timeout: 10_000 });
    await tpage.screenshot({ path: join(ART, 'token-dialog.png') });
    const focused = await tpage.evaluate(() => document.activeElement.id);
    if (focused !== 'token-input') return 'focus on ' + focused;
    await tpage.fill('#token-input', 'wrong-token');
    await tpage.keyboard.press('Enter');
    await tpage.waitForFunction(() => /not accepted/.test(document.querySelector('#token-error').textContent), null, { timeout: 10_000 });
    if (!(await tpage.$('#token-dialog[open]'))) return 'dialog closed on a wrong token';
    await tpage.fill('#token-input', TOKEN);
    await tpage.keyboard.press('Enter');
    await tpage.waitForSelector('#token-dialog[open]', { state: 'detached', timeout: 10_000 }).catch(() => {});
    if (await tpage.$('#token-dialog[open]')) return 'dialog still open';
    await tpage.waitForFunction(() => /\d+ jobs? · updated/.test(document.body.textContent), null, { timeout: 10_000 });
  });
  expectedStatus = [];
  await check('token mode: submit, figures (fetched with the header), CSV; asked once', async () => {
    await tpage.click('a[data-nav="new"]');
    await tpage.waitForFunction(() => document.querySelector('#spec').value.includes('"vehicle"'), null, { timeout: 15_000 });
    await tpage.click('#submit');
    await tpage.waitForURL(UUID, { timeout: 15_000 });
    await tpage.waitForSelector('.titlebar .status[data-status="successful"]', { timeout: 60_000 });
    await tpage.waitForFunction(() => {
      const imgs = [...document.querySelectorAll('#figures img')];
      return imgs.length === 9 && imgs.every((i) => i.complete && i.naturalWidth > 0);
    }, null, { timeout: 90_000 });
    const [dl] = await Promise.all([tpage.waitForEvent('download', { timeout: 20_000 }), tpage.click('#dl-csv')]);
    const header = readFileSync(await dl.path(), 'utf8').split('\n')[0];
    if (!header.startsWith('t [s],')) return 'csv header ' + header.slice(0, 40);
    const stored = await tpage.evaluate(() => sessionStorage.getItem('flexascent.token'));
    if (stored !== TOKEN) return 'token not in sessionStorage';
    await tpage.reload();
    await tpage.waitForSelector('#figures img[data-loaded]', { timeout: 60_000 });
    if (await tpage.$('#token-dialog[open]')) return 'asked again after a reload';
    // without the token the API refuses: the UI really sends it
    const code = (await fetch(TBASE + '/jobs')).status;
    if (code !== 401) return 'daemon answered ' + code + ' without a token';
  });
  await tpage.close();

  phase = 'end';
  await check('no console errors or warnings, no uncaught exceptions', async () => {
    if (consoleProblems.length) return consoleProblems.length + ': ' + consoleProblems.slice(0, 5).join(' || ');
  });
  await ctx.close();
  rmSync(dir, { recursive: true, force: true });
}

main().then(() => { clearTimeout(watchdog); process.exit(0); })
  .catch((e) => { console.error(e); record(false, 'ui driver', e.message); clearTimeout(watchdog); process.exit(1); });
