/* flexascent browser UI: plain JavaScript, no libraries, nothing fetched but the daemon's own
 * API (shared/API.md).  Five views behind the URL hash:
 *   #/            job list (filter by status, live progress; campaign jobs tagged)
 *   #/new         new job: JSON editor, example, spec/wind uploads, field-path errors
 *   #/jobs/{id}   job page: status, summary, figures, time slider, downloads, cancel
 *   #/campaign/new       new campaign: sounding files (QC each), synthetic members, azimuths
 *   #/campaigns/{id}     campaign page: progress in members, availability, sortable member
 *                        table (a row flies that member as a flight job), figures
 * With --token-file the first 401 asks for the token once; it is kept in sessionStorage and
 * sent as "Authorization: Bearer" on every fetch (figures are fetched as blobs for that). */
'use strict';
(function () {
  const FIGURES = [
    ['deformed', 'Deformed vehicle'],
    ['wind', 'Wind profile'],
    ['trajectory', 'Trajectory'],
    ['attitude', 'Attitude and gimbal'],
    ['modes', 'Bending-mode response'],
    ['slosh', 'Propellant slosh'],
    ['bending', 'Bending moment at the output stations'],
    ['bending-envelope', 'Bending-moment envelope along the vehicle'],
    ['margins', 'Margins of safety along the vehicle'],
    ['q-alpha', 'q·α: dynamic pressure times the total angle of attack'],
  ];
  /* Figures that need allowables in the spec (the daemon answers 400 without them). */
  const ASSESSED_FIGURES = new Set(['margins']);
  const STATUSES = ['accepted', 'running', 'successful', 'failed', 'dismissed'];
  const TOKEN_KEY = 'flexascent.token';
  const NAMES_KEY = 'flexascent.names';
  const DRAFT_KEY = 'flexascent.draft';
  /* A wind CSV larger than this stays out of the editor (a 10^6-level table would make the
   * textarea crawl): the spec holds a placeholder that is replaced at submission. */
  const CSV_INLINE_MAX = 256 * 1024;
  const CSV_PLACEHOLDER = '@attached:';
  const POLL_JOB_MS = 400, POLL_LIST_MS = 1000, POLL_HEALTH_MS = 5000;

  const main = document.getElementById('main');
  let viewGen = 0;            /* bumped on every navigation: stale polls and replies stop */
  const objectUrls = new Set();

  /* ---------------------------------------------------------------- small DOM helpers */
  function h(tag, attrs, ...kids) {
    const e = document.createElement(tag);
    if (attrs) {
      for (const [k, v] of Object.entries(attrs)) {
        if (v === undefined || v === null || v === false) continue;
        if (k === 'class') e.className = v;
        else if (k === 'text') e.textContent = v;
        else if (k.startsWith('on')) e.addEventListener(k.slice(2), v);
        else e.setAttribute(k, v === true ? '' : v);
      }
    }
    for (const c of kids.flat(Infinity)) {
      if (c === null || c === undefined || c === false) continue;
      e.append(c instanceof Node ? c : document.createTextNode(String(c)));
    }
    return e;
  }
  function toast(msg) {
    const t = document.getElementById('toast');
    t.textContent = msg;
    t.classList.add('show');
    clearTimeout(toast.timer);
    toast.timer = setTimeout(() => t.classList.remove('show'), 3500);
  }
  const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

  /* ---------------------------------------------------------------- formatting */
  const SUP = { '-': '⁻', 0: '⁰', 1: '¹', 2: '²', 3: '³', 4: '⁴', 5: '⁵', 6: '⁶', 7: '⁷', 8: '⁸', 9: '⁹' };
  function num(v, digits) {
    if (v === null || v === undefined || typeof v !== 'number' || !isFinite(v)) return '—';
    const d = digits || 5;
    const a = Math.abs(v);
    if (a !== 0 && (a >= 1e6 || a < 1e-3)) {
      let e = Math.floor(Math.log10(a));
      let m = v / Math.pow(10, e);
      if (Math.abs(Number(m.toFixed(d - 1))) >= 10) { m /= 10; e += 1; }
      return m.toFixed(d - 1) + '×10' + String(e).split('').map((c) => SUP[c]).join('');
    }
    return v.toLocaleString('en-US', { maximumSignificantDigits: d });
  }
  function unit(u) {
    if (!u || u === '1') return '';
    return u.replace(/\*/g, '·').replace(/\^2/g, '²').replace(/\^3/g, '³');
  }
  function when(iso) {
    if (!iso) return '—';
    const d = new Date(iso);
    if (isNaN(d)) return iso;
    const p = (n) => String(n).padStart(2, '0');
    return `${d.getFullYear()}-${p(d.getMonth() + 1)}-${p(d.getDate())} ` +
      `${p(d.getHours())}:${p(d.getMinutes())}:${p(d.getSeconds())}`;
  }
  function timeEl(iso) {
    return iso ? h('time', { datetime: iso, title: iso }, when(iso)) : h('span', { class: 'muted' }, '—');
  }
  function duration(a, b) {
    if (!a || !b) return '';
    const s = (new Date(b) - new Date(a)) / 1000;
    return isFinite(s) ? `${s < 10 ? s.toFixed(2) : s.toFixed(1)} s` : '';
  }

  /* ---------------------------------------------------------------- job names */
  /* The status info has no name member (yet): names the UI learnt (at submission, or from a
   * result's spec echo) are kept per browser in localStorage. */
  function names() {
    try { return JSON.parse(localStorage.getItem(NAMES_KEY) || '{}') || {}; } catch (e) { return {}; }
  }
  function rememberName(id, name) {
    if (!id || !name) return;
    const n = names();
    if (n[id] === name) return;
    n[id] = name;
    const keys = Object.keys(n);
    if (keys.length > 500) delete n[keys[0]];
    try { localStorage.setItem(NAMES_KEY, JSON.stringify(n)); } catch (e) { /* quota: names are a nicety */ }
  }
  function jobName(job) {
    return job.name || names()[job.jobID] || '';
  }

  /* ---------------------------------------------------------------- HTTP with the token */
  let tokenWaiter = null;
  function askToken(wrong) {
    if (tokenWaiter) return tokenWaiter;
    const dlg = document.getElementById('token-dialog');
    const form = document.getElementById('token-form');
    const input = document.getElementById('token-input');
    const err = document.getElementById('token-error');
    err.textContent = wrong ? 'That token was not accepted. Try again.' : '';
    input.value = '';
    tokenWaiter = new Promise((resolve) => {
      const done = (ev) => {
        ev.preventDefault();
        const t = input.value.trim();
        if (!t) { err.textContent = 'Enter the token.'; input.focus(); return; }
        sessionStorage.setItem(TOKEN_KEY, t);
        form.removeEventListener('submit', done);
        dlg.close();
        tokenWaiter = null;
        updateTokenButton();
        resolve();
      };
      form.addEventListener('submit', done);
    });
    if (!dlg.open) dlg.showModal();
    input.focus();
    return tokenWaiter;
  }
  document.getElementById('token-dialog').addEventListener('cancel', (ev) => ev.preventDefault());
  function updateTokenButton() {
    document.getElementById('forget-token').hidden = !sessionStorage.getItem(TOKEN_KEY);
  }
  document.getElementById('forget-token').addEventListener('click', () => {
    sessionStorage.removeItem(TOKEN_KEY);
    updateTokenButton();
    toast('Token forgotten for this session.');
  });

  /* fetch with the bearer token; a 401 asks for the token and retries; a 503 (queue or task
   * lane full) is retried a few times after Retry-After (capped). */
  async function api(path, opts) {
    const o = opts || {};
    let wrong = false;
    for (let busy = 0; ;) {
      const headers = new Headers(o.headers || {});
      const t = sessionStorage.getItem(TOKEN_KEY);
      if (t) headers.set('Authorization', 'Bearer ' + t);
      const res = await fetch(path, { method: o.method || 'GET', headers, body: o.body });
      if (res.status === 401) {
        const had = !!t;
        sessionStorage.removeItem(TOKEN_KEY);
        updateTokenButton();
        await askToken(wrong || had);
        wrong = true;
        continue;
      }
      if (res.status === 503 && busy < 4) {
        busy++;
        const ra = Number(res.headers.get('Retry-After')) || 1;
        await sleep(Math.min(ra, 3) * 1000);
        continue;
      }
      return res;
    }
  }
  async function apiJson(path, opts) {
    const res = await api(path, opts);
    let body = null;
    const ct = res.headers.get('Content-Type') || '';
    if (ct.includes('json')) body = await res.json();
    else body = { detail: await res.text() };
    return { res, body };
  }
  function problemText(body, res) {
    if (!body) return `HTTP ${res.status}`;
    return [body.title, body.detail].filter(Boolean).join(': ') || `HTTP ${res.status}`;
  }
  /* A job page's Cancel button (a flight's or a campaign's): DELETE the job and show the
   * answer; current() says whether the page is still the one shown. */
  function wireCancel(cancel, id, current, show, alertBox, what) {
    cancel.addEventListener('click', async () => {
      cancel.disabled = true;
      try {
        const { res, body } = await apiJson('/jobs/' + id, { method: 'DELETE' });
        if (!current()) return;
        if (res.ok) { show(body); toast(what + ' dismissed.'); alertBox.focus(); }
        else toast(problemText(body, res));
      } catch (e) { toast('cannot reach the daemon: ' + e.message); }
      finally { cancel.disabled = false; }
    });
  }
  /* A job page's results, loaded once when its status allows (again after a failure, which
   * is shown in the results panel): returns the function the status updates call. */
  function resultsOnce(results, load) {
    let loaded = false;
    return () => {
      if (loaded) return;
      loaded = true;
      load().catch((e) => {
        loaded = false;
        results.hidden = false;
        results.replaceChildren(h('p', { class: 'error' }, 'cannot load the results: ' + e.message));
      });
    };
  }
  function objectUrl(blob) {
    const u = URL.createObjectURL(blob);
    objectUrls.add(u);
    return u;
  }
  function revoke(u) {
    if (u && objectUrls.has(u)) { URL.revokeObjectURL(u); objectUrls.delete(u); }
  }
  async function download(path, filename) {
    const res = await api(path);
    if (!res.ok) {
      let b = null;
      try { b = await res.json(); } catch (e) { /* not JSON */ }
      throw new Error(problemText(b, res));
    }
    const blob = await res.blob();
    const u = URL.createObjectURL(blob);
    const a = h('a', { href: u, download: filename, class: 'visually-hidden' });
    document.body.append(a);
    a.click();
    a.remove();
    setTimeout(() => URL.revokeObjectURL(u), 60000);
  }

  /* ---------------------------------------------------------------- shared widgets */
  function progressBar(large) {
    const fill = h('div', { class: 'fill', style: 'width:0%' });
    const pct = h('span', { class: 'pct' }, '0 %');
    const bar = h('div', {
      class: 'progress' + (large ? ' large' : ''), role: 'progressbar', 'aria-valuemin': '0',
      'aria-valuemax': '100', 'aria-valuenow': '0', 'aria-label': 'Progress',
    }, h('div', { class: 'track' }, fill), pct);
    bar.set = (p, status) => {
      const v = Math.max(0, Math.min(100, Math.floor(Number(p) || 0)));
      fill.style.width = v + '%';
      pct.textContent = v + ' %';
      bar.setAttribute('aria-valuenow', String(v));
      bar.setAttribute('aria-valuetext', `${v} %${status ? ', ' + status : ''}`);
      bar.className = 'progress' + (large ? ' large' : '') + (status ? ' ' + status : '');
    };
    return bar;
  }
  function badge(status) {
    return h('span', { class: 'status ' + status, 'data-status': status }, status);
  }
  function setBadge(el, status) {
    el.className = 'status ' + status;
    el.dataset.status = status;
    el.textContent = status;
  }

  /* ---------------------------------------------------------------- header: health, nav */
  async function pollHealth() {
    for (;;) {
      try {
        const res = await fetch('/health');
        if (res.ok) {
          const b = await res.json();
          document.getElementById('health').textContent =
            `${b.workers} workers · ${b.busy} busy · queue ${b.queue_depth}/${b.queue_max} · v${b.version}`;
        }
      } catch (e) { /* daemon restarting: try again later */ }
      await sleep(POLL_HEALTH_MS);
    }
  }
  function markNav(which) {
    for (const a of document.querySelectorAll('[data-nav]')) {
      if (a.dataset.nav === which) a.setAttribute('aria-current', 'page');
      else a.removeAttribute('aria-current');
    }
  }

  /* ================================================================= view: job list */
  function viewList(gen) {
    markNav('jobs');
    document.title = 'Jobs — flexascent';
    let filter = sessionStorage.getItem('flexascent.filter') || '';
    const sel = h('select', { id: 'filter' },
      h('option', { value: '' }, 'all'),
      STATUSES.map((s) => h('option', { value: s }, s)));
    sel.value = filter;
    const tbody = h('tbody');
    const table = h('table', { class: 'jobs stack', id: 'jobs' },
      h('caption', { class: 'visually-hidden' }, 'Jobs, newest first'),
      h('thead', null, h('tr', null,
        h('th', { scope: 'col' }, 'Name'), h('th', { scope: 'col' }, 'Status'),
        h('th', { scope: 'col' }, 'Progress'), h('th', { scope: 'col' }, 'Created'),
        h('th', { scope: 'col' }, 'Finished'), h('th', { scope: 'col' }, 'Message'))),
      tbody);
    const empty = h('p', { class: 'empty', hidden: true });
    const note = h('p', { class: 'small muted', 'aria-live': 'polite' });
    main.replaceChildren(h('div', { class: 'sheet' },
      h('div', { class: 'titlebar' }, h('h1', null, 'Jobs'),
        h('label', { for: 'filter' }, 'Status'), sel,
        h('a', { class: 'button primary', href: '#/new' }, 'New job')),
      table, empty, note));
    const rows = new Map();
    sel.addEventListener('change', () => {
      filter = sel.value;
      sessionStorage.setItem('flexascent.filter', filter);
      refresh();
    });
    function row(job) {
      let r = rows.get(job.jobID);
      if (!r) {
        const camp = job.processID === 'campaign';
        const link = h('a', { href: (camp ? '#/campaigns/' : '#/jobs/') + job.jobID });
        const bar = progressBar(false);
        const st = badge(job.status);
        const created = h('td', { 'data-label': 'Created' });
        const finished = h('td', { 'data-label': 'Finished' });
        const msg = h('td', { 'data-label': 'Message', class: 'small' });
        const tr = h('tr', { 'data-job': job.jobID, 'data-process': job.processID || 'flight' },
          h('td', { class: 'name', 'data-label': 'Name' }, h('div', null, link,
            camp ? h('span', { class: 'proc', 'data-process': 'campaign', title: 'process campaign' }, 'campaign') : null, h('br'),
            h('span', { class: 'id' }, job.jobID))),
          h('td', { 'data-label': 'Status' }, st),
          h('td', { 'data-label': 'Progress' }, bar), created, finished, msg);
        r = { tr, link, bar, st, created, finished, msg };
        rows.set(job.jobID, r);
      }
      r.link.textContent = jobName(job) || 'job ' + job.jobID.slice(0, 8);
      if (!jobName(job) && job.status === 'successful' && job.processID !== 'campaign') learnName(job.jobID);
      setBadge(r.st, job.status);
      r.bar.set(job.progress, job.status);
      r.created.replaceChildren(timeEl(job.created));
      r.finished.replaceChildren(timeEl(job.finished));
      r.msg.textContent = job.message || '';
      return r.tr;
    }
    /* A successful job submitted elsewhere: its name is in the result's spec echo (one small
     * selection per job, one at a time, remembered). */
    const asked = new Set();
    let learning = Promise.resolve();
    function learnName(id) {
      if (asked.has(id) || asked.size >= 50) return;
      asked.add(id);
      learning = learning.then(async () => {
        if (gen !== viewGen) return;
        const { res, body } = await apiJson(`/jobs/${id}/results?variables=t&stride=1000000000`);
        const name = res.ok && body && body.spec && body.spec.name;
        if (name && gen === viewGen) {
          rememberName(id, name);
          const r = rows.get(id);
          if (r) r.link.textContent = name;
        }
      }).catch(() => {});
    }
    async function refresh() {
      const q = '/jobs?limit=200' + (filter ? '&status=' + encodeURIComponent(filter) : '');
      const { res, body } = await apiJson(q);
      if (gen !== viewGen) return;
      if (!res.ok) { note.textContent = problemText(body, res); return; }
      const jobs = body.jobs || [];
      const keep = new Set(jobs.map((j) => j.jobID));
      for (const [id, r] of rows) if (!keep.has(id)) { r.tr.remove(); rows.delete(id); }
      jobs.forEach((j, i) => {
        const tr = row(j);
        if (tbody.children[i] !== tr) tbody.insertBefore(tr, tbody.children[i] || null);
      });
      empty.hidden = jobs.length > 0;
      empty.textContent = filter ? `No ${filter} jobs.` : 'No jobs yet. Start one from the built-in example: ';
      if (!filter && !jobs.length) empty.append(h('a', { href: '#/new' }, 'New job'));
      table.hidden = jobs.length === 0;
      note.textContent = `${jobs.length} job${jobs.length === 1 ? '' : 's'} · updated ${when(new Date().toISOString())}`;
    }
    (async () => {
      while (gen === viewGen) {
        try { await refresh(); } catch (e) { if (gen === viewGen) note.textContent = 'cannot reach the daemon: ' + e.message; }
        await sleep(document.hidden ? 5 * POLL_LIST_MS : POLL_LIST_MS);
      }
    })();
  }

  /* ================================================================= view: new job */
  /* Pretty-print with arrays of numbers on one line (wind tables stay readable). */
  function inline(v) {
    if (Array.isArray(v)) return '[' + v.map(inline).join(', ') + ']';
    if (v && typeof v === 'object') return '{' + Object.keys(v).map((k) => JSON.stringify(k) + ': ' + inline(v[k])).join(', ') + '}';
    return JSON.stringify(v);
  }
  function pretty(v, ind) {
    ind = ind || '';
    const inner = ind + '  ';
    if (Array.isArray(v)) {
      if (v.every((x) => x === null || typeof x !== 'object')) return inline(v);
      const flat = inline(v);
      if (flat.length <= 80) return flat;
      return '[\n' + v.map((x) => inner + pretty(x, inner)).join(',\n') + '\n' + ind + ']';
    }
    if (v && typeof v === 'object') {
      const keys = Object.keys(v);
      if (!keys.length) return '{}';
      const flat = inline(v);
      if (ind && flat.length <= 76 && !/[[{]/.test(flat.slice(1))) return flat;
      return '{\n' + keys.map((k) => inner + JSON.stringify(k) + ': ' + pretty(v[k], inner)).join(',\n') + '\n' + ind + '}';
    }
    return JSON.stringify(v);
  }
  /* Offsets of every value (and key) of valid JSON text by field path, in the server's
   * notation: "vehicle.modes[1].frequency". */
  function locatePaths(text) {
    const map = new Map();
    let i = 0;
    const ws = () => { while (i < text.length && ' \t\r\n'.indexOf(text[i]) >= 0) i++; };
    const str = () => {
      const s = i++;
      while (i < text.length && text[i] !== '"') i += text[i] === '\\' ? 2 : 1;
      i++;
      return JSON.parse(text.slice(s, i));
    };
    const value = (path, depth) => {
      if (depth > 200) throw new Error('too deep');
      ws();
      const start = i, c = text[i];
      if (c === '{') {
        i++; ws();
        if (text[i] === '}') i++;
        else for (;;) {
          ws();
          const ks = i, k = str(), ke = i;
          const p = path ? path + '.' + k : k;
          map.set(p + '#key', [ks, ke]);
          ws(); i++; value(p, depth + 1); ws();
          if (text[i++] !== ',') break;
        }
      } else if (c === '[') {
        i++; ws();
        if (text[i] === ']') i++;
        else for (let n = 0; ; n++) {
          value(path + '[' + n + ']', depth + 1); ws();
          if (text[i++] !== ',') break;
        }
      } else if (c === '"') str();
      else while (i < text.length && ',]} \t\r\n'.indexOf(text[i]) < 0) i++;
      map.set(path, [start, i]);
    };
    try { value('', 0); } catch (e) { /* partial map is still useful */ }
    return map;
  }
  function lineOf(text, off) {
    let line = 1;
    for (let k = 0; k < off && k < text.length; k++) if (text.charCodeAt(k) === 10) line++;
    return line;
  }
  /* "wind.csv", "vehicle.segments[2].mass" -> the text range of that value, or of its key
   * when preferKey (an unknown member); falls back to the nearest parent that exists. */
  function findPath(text, path, preferKey) {
    const map = locatePaths(text);
    for (let p = path; p;) {
      if (preferKey && map.has(p + '#key')) return map.get(p + '#key');
      if (map.has(p)) return map.get(p);
      const cut = Math.max(p.lastIndexOf('.'), p.lastIndexOf('['));
      p = cut > 0 ? p.slice(0, cut) : '';
    }
    return null;
  }
  /* Offset of the first syntax error in JSON text (-1 when none): JSON.parse's messages do
   * not always say where. */
  function jsonErrorOffset(text) {
    let i = 0;
    const n = text.length;
    const ws = () => { while (i < n && ' \t\r\n'.indexOf(text[i]) >= 0) i++; };
    const fail = () => { throw i; };
    const lit = (w) => { if (text.startsWith(w, i)) i += w.length; else fail(); };
    const str = () => {
      i++;
      while (i < n && text[i] !== '"') {
        if (text.charCodeAt(i) < 32) fail();
        if (text[i] === '\\') {
          i++;
          if (text[i] === 'u') { if (!/^[0-9a-fA-F]{4}$/.test(text.substr(i + 1, 4))) fail(); i += 4; }
          else if ('"\\/bfnrt'.indexOf(text[i]) < 0) fail();
        }
        i++;
      }
      if (i >= n) fail();
      i++;
    };
    const value = (depth) => {
      if (depth > 500) fail();
      ws();
      const c = text[i];
      if (c === '{') {
        i++; ws();
        if (text[i] === '}') { i++; return; }
        for (;;) {
          ws(); if (text[i] !== '"') fail(); str(); ws();
          if (text[i] !== ':') fail(); i++;
          value(depth + 1); ws();
          if (text[i] === ',') { i++; continue; }
          if (text[i] === '}') { i++; return; }
          fail();
        }
      } else if (c === '[') {
        i++; ws();
        if (text[i] === ']') { i++; return; }
        for (;;) {
          value(depth + 1); ws();
          if (text[i] === ',') { i++; continue; }
          if (text[i] === ']') { i++; return; }
          fail();
        }
      } else if (c === '"') str();
      else if (c === 't') lit('true');
      else if (c === 'f') lit('false');
      else if (c === 'n') lit('null');
      else {
        const m = /^-?(0|[1-9][0-9]*)(\.[0-9]+)?([eE][-+]?[0-9]+)?/.exec(text.slice(i, i + 400));
        if (!m) fail();
        i += m[0].length;
      }
    };
    try { value(0); ws(); if (i < n) fail(); return -1; } catch (off) { return typeof off === 'number' ? off : 0; }
  }
  function jsonErrorAt(text) {
    const off = jsonErrorOffset(text);
    if (off < 0) return '';
    const line = lineOf(text, off);
    const col = off - text.lastIndexOf('\n', off - 1);
    return `line ${line}, column ${col}`;
  }
  /* Header of a wind CSV: columns and units (docs/spec.md: altitude, headwind or speed +
   * direction, optional unit suffix _ft _m _fps _mps _kt _deg). */
  const WIND_UNITS = { ft: 'ft', m: 'm', fps: 'ft/s', mps: 'm/s', kt: 'kt', deg: 'deg' };
  function windCsvInfo(text) {
    const lines = text.split(/\r?\n/).filter((l) => l.trim() !== '' && !l.trim().startsWith('#'));
    if (!lines.length) return { problems: ['the file is empty'], cols: [], levels: 0 };
    const cols = lines[0].split(',').map((c) => c.trim());
    const problems = [];
    const parsed = cols.map((c) => {
      const m = /^([a-z]+)(?:_([a-z]+))?$/i.exec(c);
      const name = m ? m[1].toLowerCase() : c;
      const u = m && m[2] ? m[2].toLowerCase() : '';
      if (u && !WIND_UNITS[u]) problems.push(`column "${c}": unknown unit suffix "_${u}"`);
      return { name, unit: u ? (WIND_UNITS[u] || u) : '(spec units)' };
    });
    const has = (n) => parsed.some((p) => p.name === n);
    if (!has('altitude')) problems.push('the header needs an altitude column');
    if (!has('headwind') && !(has('speed') && has('direction'))) problems.push('the header needs a headwind column, or speed and direction columns');
    if (/^[-+.0-9]/.test(cols[0])) problems.push('the first line must be a header naming the columns');
    return { problems, cols: parsed, levels: lines.length - 1 };
  }

  /* ------------------------------------------------ wind sounding: drop, QC, profile */
  /* A sounding file dropped or picked on the new-job page: POST /winds/qc (the daemon reads it
   * with the wind library, the same report as `flexascent wind FILE`), its QC and profile shown
   * before submission; the flight azimuth is asked for (required: there is no default); the
   * spec's wind becomes {"sounding": placeholder, format, flight_azimuth, ...} and the text is
   * put in at submission. */
  function soundingPanel(parseSpec, writeSpec, gen) {
    let file = null;     /* {name, text} */
    let qc = null;       /* the last /winds/qc document */
    let seq = 0, timer = 0;
    const drop = h('div', { class: 'drop', id: 'wind-drop', tabindex: '0', role: 'button',
      'aria-label': 'Drop a wind sounding file here, or press Enter to choose one' },
      h('strong', null, 'Drop a sounding file here'), h('br'),
      h('span', { class: 'small muted' }, 'UWyo TEXT:LIST (text or HTML), NCAR/EOL ESC, SPC/SHARPpy, IGRA v2, CSV — or use “Wind sounding…”'));
    const fmt = h('select', { id: 'snd-format' }, ['auto', 'uwyo', 'esc', 'sharppy', 'igra', 'csv'].map((v) => h('option', { value: v }, v)));
    const az = h('input', { id: 'snd-azimuth', type: 'number', step: 'any', inputmode: 'decimal', placeholder: 'required', 'aria-describedby': 'snd-azimuth-help' });
    const elev = h('input', { id: 'snd-elevation', type: 'number', step: 'any', inputmode: 'decimal', placeholder: 'the file’s' });
    const heights = h('select', { id: 'snd-heights' }, h('option', { value: 'msl' }, 'MSL'), h('option', { value: 'agl' }, 'above the station (csv)'));
    const above = h('select', { id: 'snd-above' }, h('option', { value: 'hold' }, 'hold the top wind'),
      h('option', { value: 'refuse' }, 'refuse: NO-GO if the flight leaves it'), h('option', { value: 'extend' }, 'extend (NASA synthetic)'));
    const index = h('input', { id: 'snd-index', type: 'number', min: '1', step: '1', placeholder: 'the only one' });
    const remove = h('button', { type: 'button', id: 'snd-remove', class: 'link' }, 'Remove sounding');
    const status = h('p', { id: 'snd-status', class: 'small', 'aria-live': 'polite' });
    const qcBox = h('div', { id: 'snd-qc' });
    const plotBox = h('div', { id: 'snd-plot' });
    const lenUnit = () => { const p = parseSpec(); return p.spec && p.spec.units === 'SI' ? 'm' : 'ft'; };
    const row = (label, ctl, help) => h('div', { class: 'snd-row' }, h('label', { for: ctl.id }, label), ctl, help || null);
    const azHelp = h('span', { id: 'snd-azimuth-help', class: 'small muted' }, '° clockwise from north, the heading of the trajectory plane');
    const controls = h('div', { class: 'snd-controls' },
      row('Flight azimuth', az, azHelp), row('Format', fmt),
      row('Station elevation', elev, h('span', { class: 'small muted', id: 'snd-elev-unit' }, '')),
      row('Heights', heights), row('Above its top', above), row('Sounding no.', index));
    const body = h('div', { id: 'snd-body', hidden: true },
      h('p', { id: 'snd-file' }), controls, status, plotBox, qcBox, remove);
    const panel = h('div', { class: 'snd', id: 'sounding' }, drop, body);

    function query() {
      const q = new URLSearchParams();
      const us = lenUnit() === 'ft';
      q.set('units', us ? 'US' : 'SI');
      if (fmt.value !== 'auto') q.set('format', fmt.value);
      if (az.value.trim() !== '') q.set('azimuth', az.value.trim());
      if (elev.value.trim() !== '') q.set('station_elevation', elev.value.trim() + (us ? 'ft' : ''));
      if (heights.value !== 'msl') q.set('heights', heights.value);
      if (index.value.trim() !== '') q.set('index', index.value.trim());
      return q.toString();
    }
    /* the spec's wind from the controls (the editor shows it; the text goes in at submission) */
    function writeWind() {
      const p = parseSpec();
      if (!file || p.error || !p.spec || typeof p.spec !== 'object') return;
      const w = { sounding: CSV_PLACEHOLDER + file.name, format: fmt.value };
      const a = az.value.trim();
      if (a !== '' && !(qc && qc.in_plane_only)) w.flight_azimuth = Number(a);
      if (elev.value.trim() !== '') w.station_elevation = Number(elev.value);
      if (heights.value !== 'msl') w.heights = heights.value;
      if (above.value !== 'hold') w.above_top = above.value;
      if (index.value.trim() !== '') w.select = { index: Number(index.value) };
      p.spec.wind = w;
      writeSpec(p.spec);
    }
    async function check() {
      if (!file) return;
      const my = ++seq;
      status.className = 'small muted';
      status.textContent = 'Reading the sounding on the server…';
      let res, b;
      try {
        ({ res, body: b } = await apiJson('/winds/qc?' + query(), { method: 'POST', headers: { 'Content-Type': 'text/plain; charset=utf-8' }, body: file.text }));
      } catch (e) { if (my === seq) { status.className = 'small error'; status.textContent = 'cannot reach the daemon: ' + e.message; } return; }
      if (my !== seq || gen !== viewGen) return;
      if (!res.ok) {
        qc = null;
        status.className = 'small error';
        const ers = (b && Array.isArray(b.errors)) ? b.errors : [];
        status.replaceChildren(problemText(b, res), ...ers.map((e) => h('span', { class: 'snd-err', 'data-path': e.path }, h('br'), h('code', null, e.path === 'body' ? file.name : e.path), ': ', e.message)));
        qcBox.replaceChildren();
        plotBox.replaceChildren();
        panel.dataset.state = 'error';
        return;
      }
      qc = b;
      az.disabled = !!qc.in_plane_only;
      az.required = !qc.in_plane_only;
      azHelp.textContent = qc.in_plane_only ? 'not used: the csv gives the headwind alone (already in-plane)' : '° clockwise from north, the heading of the trajectory plane';
      status.className = qc.usable ? 'small muted' : 'small error';
      status.textContent = qc.usable ? (qc.headwind ? 'Profile as it will be flown:' : 'Enter the flight azimuth to see the headwind and crosswind; speed shown meanwhile.')
        : 'Not usable: fewer than 2 levels survived the quality control (below).';
      panel.dataset.state = qc.usable ? 'ok' : 'unusable';
      showQc();
      drawProfile();
      writeWind();
    }
    function schedule() { clearTimeout(timer); timer = setTimeout(check, 300); }
    function showQc() {
      const q = qc, L = q.units.altitude, sp = q.units.speed;
      const p = parseSpec();
      const launch = p.spec && p.spec.trajectory && typeof p.spec.trajectory.launch_altitude === 'number' ? p.spec.trajectory.launch_altitude : 0;
      const items = [];
      const dl = (k, v, id) => items.push(h('dt', null, k), h('dd', id ? { id } : null, v));
      dl('Format', `${q.format}${q.station ? ' · ' + q.station : ''}${q.time ? ' · ' + q.time : ''}`, 'qc-format');
      dl('Levels', `${q.levels_read.toLocaleString('en-US')} read, ${q.levels_used.toLocaleString('en-US')} used, ${q.dropped_total.toLocaleString('en-US')} dropped`, 'qc-levels');
      dl('Bottom', q.bottom === null ? '—' : `${num(q.bottom)} ${L} MSL` + (q.bottom > launch ? ` — ${num(q.bottom - launch)} ${L} above the launch altitude (${num(launch)} ${L}): its lowest wind is held down to the pad` : ` (launch altitude ${num(launch)} ${L})`), 'qc-bottom');
      dl('Top', q.top === null ? '—' : `${num(q.top)} ${L} MSL — above it: ${above.options[above.selectedIndex].text} (the flight's highest altitude is known after the flight)`, 'qc-top');
      dl('Station elevation', q.station_elevation === null ? 'unknown' : `${num(q.station_elevation)} ${L} (${q.station_elevation_source})`, 'qc-elevation');
      dl('Heights', `${q.file_units.geopotential ? 'geopotential, converted to geometric' : 'geometric'} · file units ${q.file_units.height}, ${q.file_units.speed}`);
      const gaps = h('ul', { id: 'qc-gaps', class: 'qc-list' }, q.gaps.map((g) => h('li', null,
        `${num(g.bottom)}–${num(g.top)} ${L} (${num(g.size)} ${L}, lines ${g.line_bottom}–${g.line_top}): interpolated`)));
      const drops = h('table', { id: 'qc-dropped', class: 'qc-table' },
        h('thead', null, h('tr', null, h('th', { scope: 'col' }, 'Line'), h('th', { scope: 'col' }, 'Why dropped'))),
        h('tbody', null, q.dropped.map((d) => h('tr', { 'data-line': d.line, 'data-code': d.code }, h('td', { class: 'num' }, d.line), h('td', null, d.reason)))));
      const more = q.dropped_truncated ? h('p', { class: 'small muted', id: 'qc-dropped-more' },
        `${(q.dropped_total - q.dropped.length).toLocaleString('en-US')} more dropped levels not listed (${q.dropped.length} shown of ${q.dropped_total.toLocaleString('en-US')}); by reason: ` +
        Object.entries(q.dropped_by_reason).map(([k, v]) => `${k} ${v.toLocaleString('en-US')}`).join(', ')) : null;
      const notes = q.notes.length ? h('ul', { class: 'qc-list', id: 'qc-notes' }, q.notes.map((n) => h('li', null, (n.line ? `line ${n.line}: ` : '') + n.text))) : null;
      const st = q.stats && q.stats.peak_headwind ? h('p', { class: 'small', id: 'qc-stats' },
        `Peak headwind ${num(q.stats.peak_headwind.value)} ${sp} at ${num(q.stats.peak_headwind.altitude)} ${L}; peak crosswind ${num(q.stats.peak_crosswind.value)} ${sp} at ${num(q.stats.peak_crosswind.altitude)} ${L}; largest shear over 1 km ${num(q.stats.shear_1km.value)} ${sp}`) : null;
      qcBox.replaceChildren(h('h3', null, 'Quality control'), h('dl', { class: 'qc' }, items), st,
        h('h4', null, `Gaps over ${num(q.gap_threshold)} ${L}: ${q.gaps.length}`), q.gaps.length ? gaps : null,
        h('h4', null, `Dropped levels: ${q.dropped_total.toLocaleString('en-US')}`), q.dropped.length ? h('div', { class: 'scroll qc-scroll' }, drops) : null, more,
        notes ? h('h4', null, 'Notes') : null, notes);
    }
    /* headwind and crosswind (or the speed before an azimuth is given) against altitude, in SVG */
    function drawProfile() {
      const q = qc;
      const alt = q.altitude || [];
      if (alt.length < 2) { plotBox.replaceChildren(); return; }
      const series = q.headwind ? [['headwind', q.headwind, '#1f77b4', 'headwind'], ['crosswind', q.crosswind, '#d62728', 'crosswind (from the right)']]
        : [['speed', q.speed, '#1f77b4', 'speed']];
      const W = 320, H = 260, ml = 46, mr = 8, mt = 8, mb = 30;
      let lo = 0, hi = 0;
      for (const [, v] of series) for (const x of v) { if (x < lo) lo = x; if (x > hi) hi = x; }
      if (hi - lo < 1e-9) { hi = lo + 1; }
      const a0 = alt[0], a1 = alt[alt.length - 1];
      const X = (v) => ml + (v - lo) / (hi - lo) * (W - ml - mr), Y = (z) => H - mb - (z - a0) / (a1 - a0) * (H - mt - mb);
      const NS = 'http://www.w3.org/2000/svg';
      const el = (tag, attrs, text) => { const e = document.createElementNS(NS, tag); for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v); if (text !== undefined) e.textContent = text; return e; };
      const svg = el('svg', { viewBox: `0 0 ${W} ${H}`, width: W, height: H, role: 'img', id: 'snd-svg',
        'aria-label': `${series.map((s) => s[3]).join(' and ')} [${q.units.speed}] against altitude [${q.units.altitude}], ${num(a0)} to ${num(a1)}` });
      svg.append(el('rect', { x: ml, y: mt, width: W - ml - mr, height: H - mt - mb, fill: '#fff', stroke: '#888' }));
      for (const g of q.gaps) svg.append(el('rect', { class: 'gap', x: ml, y: Y(g.top), width: W - ml - mr, height: Math.max(1, Y(g.bottom) - Y(g.top)), fill: '#ffd2ab' }));
      if (lo < 0 && hi > 0) svg.append(el('line', { x1: X(0), x2: X(0), y1: mt, y2: H - mb, stroke: '#bbb' }));
      /* at most ~2000 points drawn: a 10^5-level ESC file decimated evenly (the QC is exact) */
      const step = Math.max(1, Math.floor(alt.length / 2000));
      for (const [name, v, col] of series) {
        let d = '';
        for (let i = 0; i < alt.length; i += step) d += (d ? 'L' : 'M') + X(v[i]).toFixed(1) + ' ' + Y(alt[i]).toFixed(1);
        const last = alt.length - 1;
        d += 'L' + X(v[last]).toFixed(1) + ' ' + Y(alt[last]).toFixed(1);
        svg.append(el('path', { d, fill: 'none', stroke: col, 'stroke-width': 1.5, 'data-series': name }));
      }
      svg.append(el('text', { x: ml, y: H - 8, 'font-size': 10 }, num(lo)));
      svg.append(el('text', { x: W - mr, y: H - 8, 'font-size': 10, 'text-anchor': 'end' }, num(hi)));
      svg.append(el('text', { x: (ml + W - mr) / 2, y: H - 8, 'font-size': 10, 'text-anchor': 'middle' }, `[${q.units.speed}]`));
      svg.append(el('text', { x: ml - 4, y: H - mb, 'font-size': 10, 'text-anchor': 'end' }, num(a0)));
      svg.append(el('text', { x: ml - 4, y: mt + 8, 'font-size': 10, 'text-anchor': 'end' }, num(a1)));
      svg.append(el('text', { x: 10, y: (mt + H - mb) / 2, 'font-size': 10, transform: `rotate(-90 10 ${(mt + H - mb) / 2})`, 'text-anchor': 'middle' }, `altitude [${q.units.altitude}]`));
      const legend = h('p', { class: 'small', id: 'snd-legend' }, series.map(([, , col, label]) => h('span', { class: 'key' }, h('span', { class: 'swatch', style: `background:${col}` }), label)),
        q.gaps.length ? h('span', { class: 'key' }, h('span', { class: 'swatch', style: 'background:#ffd2ab' }), 'interpolated across a gap') : null);
      plotBox.replaceChildren(svg, legend);
    }
    async function load(f) {
      const text = await f.text();
      if (gen !== viewGen) return;
      file = { name: f.name, text };
      qc = null;
      drop.hidden = true;
      body.hidden = false;
      document.getElementById('snd-elev-unit').textContent = lenUnit() + ' MSL';
      body.querySelector('#snd-file').replaceChildren(h('strong', null, f.name), ` · ${text.length.toLocaleString('en-US')} bytes`);
      /* keep an azimuth the spec already had (stated by the user, not a default) */
      const p = parseSpec();
      const old = p.spec && p.spec.wind;
      if (old && typeof old.flight_azimuth === 'number' && az.value === '') az.value = String(old.flight_azimuth);
      writeWind();
      toast(`Wind sounding ${f.name}: reading its quality control`);
      await check();
      if (!az.disabled && az.value === '') az.focus();
    }
    for (const c of [fmt, az, elev, heights, index]) c.addEventListener('input', () => { writeWind(); schedule(); });
    above.addEventListener('change', () => { writeWind(); if (qc) showQc(); });
    remove.addEventListener('click', () => {
      file = null; qc = null; seq++;
      body.hidden = true; drop.hidden = false;
      const p = parseSpec();
      if (!p.error && p.spec && p.spec.wind && typeof p.spec.wind.sounding === 'string' && p.spec.wind.sounding.startsWith(CSV_PLACEHOLDER)) { delete p.spec.wind; writeSpec(p.spec); }
      drop.focus();
    });
    drop.addEventListener('click', () => document.getElementById('wind-file').click());
    drop.addEventListener('keydown', (e) => { if (e.key === 'Enter' || e.key === ' ') { e.preventDefault(); document.getElementById('wind-file').click(); } });
    /* on the whole panel (the zone is inside it: one listener, one load per drop) */
    panel.addEventListener('dragover', (e) => { e.preventDefault(); drop.classList.add('over'); });
    panel.addEventListener('dragleave', () => drop.classList.remove('over'));
    panel.addEventListener('drop', (e) => {
      e.preventDefault();
      drop.classList.remove('over');
      const f = e.dataTransfer && e.dataTransfer.files && e.dataTransfer.files[0];
      if (f) load(f);
    });
    return {
      panel, load,
      current: () => file,
      /* The problems that stop submission (path, message); fills w (the spec's wind) with the
       * text and the panel's values when there are none. */
      complete(w) {
        const out = [];
        if (!file || w.sounding.slice(CSV_PLACEHOLDER.length) !== file.name) {
          out.push({ path: 'wind.sounding', message: `the attached file ${w.sounding.slice(CSV_PLACEHOLDER.length)} is gone (page reloaded?): drop or choose it again` });
          return out;
        }
        if (qc && !qc.in_plane_only && az.value.trim() === '')
          out.push({ path: 'wind.flight_azimuth', message: 'required: enter the flight azimuth (deg clockwise from north) — the headwind and crosswind of the sounding depend on it, and it has no default' });
        else if (az.value.trim() !== '' && !Number.isFinite(Number(az.value)))
          out.push({ path: 'wind.flight_azimuth', message: `not a number: "${az.value}"` });
        if (qc && !qc.usable) out.push({ path: 'wind.sounding', message: 'the sounding is not usable (see its quality control)' });
        if (out.length) return out;
        w.sounding = file.text;
        if (!(qc && qc.in_plane_only)) w.flight_azimuth = Number(az.value);
        return out;
      },
      focusFirstProblem() { if (!az.disabled && az.value.trim() === '') az.focus(); },
    };
  }

  function viewNew(gen) {
    markNav('new');
    document.title = 'New job — flexascent';
    const ta = h('textarea', {
      id: 'spec', spellcheck: 'false', autocomplete: 'off', wrap: 'off',
      'aria-describedby': 'spec-status', 'aria-invalid': 'false',
    });
    const status = h('p', { id: 'spec-status', class: 'small', 'aria-live': 'polite' });
    const errList = h('ul', { class: 'errors', id: 'errors' });
    const errHead = h('p', { class: 'small muted', id: 'errors-summary' }, 'Submit to validate the spec on the server; problems are listed here by field path.');
    const windInfo = h('div', { class: 'winfo', id: 'wind-info' });
    const specFile = h('input', { type: 'file', id: 'spec-file', accept: '.json,application/json' });
    const windFile = h('input', { type: 'file', id: 'wind-file' });
    const submit = h('button', { type: 'button', class: 'primary', id: 'submit' }, 'Submit job');
    const exampleBtn = h('button', { type: 'button', id: 'load-example' }, 'Load built-in example');
    const formatBtn = h('button', { type: 'button', id: 'format' }, 'Format');
    const snd = soundingPanel(() => parse(), (spec) => setText(pretty(spec)), gen);
    main.replaceChildren(h('div', { class: 'sheet' },
      h('div', { class: 'crumbs' }, h('a', { href: '#/' }, 'Jobs'), ' / new job'),
      h('div', { class: 'titlebar' }, h('h1', null, 'New job')),
      h('div', { class: 'new-grid' },
        h('div', { class: 'editor' },
          h('div', { class: 'toolbar', style: 'margin-bottom:.5rem' }, exampleBtn,
            h('label', { class: 'file', for: 'spec-file' }, 'Open spec file…', specFile),
            h('label', { class: 'file', for: 'wind-file' }, 'Wind sounding…', windFile),
            formatBtn),
          h('label', { for: 'spec' }, 'Job spec ', h('span', { class: 'muted small' }, '(JSON; members: docs/spec.md; Tab indents, Esc then Tab leaves the editor)')),
          ta,
          h('div', { class: 'below' }, status, submit)),
        h('aside', { class: 'side', 'aria-labelledby': 'val-title' },
          h('h2', { id: 'val-title' }, 'Validation'), errHead, errList,
          h('h2', null, 'Wind profile'), snd.panel, windInfo))));

    let attached = null; /* {name, text}: a large wind CSV kept out of the editor */
    function saveDraft() { try { sessionStorage.setItem(DRAFT_KEY, ta.value); } catch (e) { /* large draft */ } }
    function setText(text) { ta.value = text; saveDraft(); checkSyntax(); describeWind(); }
    function parse() {
      try { return { spec: JSON.parse(ta.value) }; } catch (e) { return { error: e }; }
    }
    function checkSyntax() {
      const p = parse();
      if (p.error) {
        ta.setAttribute('aria-invalid', 'true');
        const at = jsonErrorAt(ta.value);
        status.className = 'small error';
        status.textContent = `Not valid JSON${at ? ' at ' + at : ''}: ${p.error.message}`;
        return null;
      }
      ta.setAttribute('aria-invalid', errList.children.length && !errList.dataset.stale ? 'true' : 'false');
      status.className = 'small muted';
      const s = p.spec;
      status.textContent = (s && typeof s === 'object' && !Array.isArray(s))
        ? `JSON ok · ${s.name ? '“' + s.name + '” · ' : ''}${ta.value.length.toLocaleString('en-US')} characters`
        : 'JSON ok, but a job spec is an object';
      return p.spec;
    }
    function describeWind() {
      const p = parse();
      const w = p.spec && p.spec.wind;
      if (!w) { windInfo.replaceChildren(h('p', { class: 'muted' }, p.error ? 'fix the JSON first' : 'none: calm air')); return; }
      let kind, levels;
      if (typeof w.sounding === 'string' && w.sounding.startsWith(CSV_PLACEHOLDER)) {
        const nm = w.sounding.slice(CSV_PLACEHOLDER.length);
        const q = snd.current();
        windInfo.replaceChildren(h('p', { class: 'small muted' }, q && q.name === nm
          ? `Sounding ${nm}: attached, sent at submission as wind.sounding.`
          : `Sounding ${nm}: missing (page reloaded?): drop or choose it again.`));
        return;
      } else if (typeof w.sounding === 'string') { kind = 'sounding text in the spec'; levels = w.sounding.split('\n').length; }
      else if (typeof w.csv === 'string' && w.csv.startsWith(CSV_PLACEHOLDER)) {
        const nm = w.csv.slice(CSV_PLACEHOLDER.length);
        const inf = attached && attached.name === nm ? windCsvInfo(attached.text) : null;
        kind = `CSV file ${nm} (attached, ${inf ? 'sent at submission' : 'missing: choose it again'})` + (inf ? ': ' + inf.cols.map((c) => c.name + ' [' + c.unit + ']').join(', ') : '');
        levels = inf ? inf.levels : 0;
      } else if (typeof w.csv === 'string') { const inf = windCsvInfo(w.csv); kind = 'CSV: ' + inf.cols.map((c) => c.name + ' [' + c.unit + ']').join(', '); levels = inf.levels; }
      else if (Array.isArray(w.headwind)) { kind = 'altitude / headwind table'; levels = (w.altitude || []).length; }
      else if (Array.isArray(w.speed)) { kind = `altitude / speed / direction table, flight azimuth ${w.flight_azimuth ?? '—'}°`; levels = (w.altitude || []).length; }
      else { kind = 'unrecognised form'; levels = 0; }
      const alt = Array.isArray(w.altitude) ? w.altitude : null;
      windInfo.replaceChildren(h('p', null, kind, h('br'),
        `${levels.toLocaleString('en-US')} levels`,
        alt && alt.length ? ` · ${num(alt[0])} to ${num(alt[alt.length - 1])} ${p.spec.units === 'SI' ? 'm' : 'ft'}` : ''),
      h('p', { class: 'small muted' }, 'Drop a sounding file above (University of Wyoming TEXT:LIST, NCAR/EOL ESC, SPC/SHARPpy, IGRA v2, or a CSV whose header names the columns with units, e.g. ', h('code', null, 'altitude_ft,speed_fps,direction_deg'), '): its quality control and profile are shown here before you submit, and it replaces the spec’s ', h('code', null, 'wind'), '.'));
    }
    function showErrors(errors, detail) {
      errList.replaceChildren();
      delete errList.dataset.stale;
      errHead.className = 'small error';
      errHead.textContent = detail;
      const text = ta.value;
      for (const er of errors) {
        const key = /unknown member/.test(er.message || '');
        const range = findPath(text, er.path || '', key);
        const line = range ? lineOf(text, range[0]) : null;
        const btn = h('button', { type: 'button', class: 'link path', title: 'Show in the editor' }, er.path || '(spec)');
        btn.addEventListener('click', () => {
          const r = findPath(ta.value, er.path || '', key);
          if (!r) return;
          ta.focus();
          ta.setSelectionRange(r[0], r[1]);
          const lh = parseFloat(getComputedStyle(ta).lineHeight) || 16;
          ta.scrollTop = Math.max(0, (lineOf(ta.value, r[0]) - 4) * lh);
        });
        errList.append(h('li', { 'data-path': er.path || '' }, btn,
          line ? h('span', { class: 'small muted' }, ` line ${line}`) : null,
          h('span', { class: 'msg' }, er.message)));
      }
      ta.setAttribute('aria-invalid', errors.length ? 'true' : 'false');
    }
    async function loadExample() {
      const { res, body } = await apiJson('/processes/flight');
      if (gen !== viewGen) return;
      if (!res.ok || !body.example || !body.example.inputs) { status.textContent = 'the server has no example: ' + problemText(body, res); return; }
      setText(pretty(body.example.inputs));
      errList.replaceChildren();
      errHead.className = 'small muted';
      errHead.textContent = 'Built-in example loaded. Submit to validate and run it.';
    }
    let synTimer = 0;
    ta.addEventListener('input', () => {
      clearTimeout(synTimer);
      if (errList.children.length) { errList.dataset.stale = '1'; errHead.textContent = 'Edited since the last check: submit again to re-validate.'; errHead.className = 'small muted'; }
      synTimer = setTimeout(() => { saveDraft(); checkSyntax(); describeWind(); }, 250);
    });
    ta.addEventListener('keydown', (e) => {
      /* Tab indents inside the editor; Escape then Tab leaves it (keyboard users). */
      if (e.key === 'Escape') { ta.dataset.tabOut = '1'; return; }
      if (e.key === 'Tab' && !e.shiftKey && !ta.dataset.tabOut) {
        e.preventDefault();
        ta.setRangeText('  ', ta.selectionStart, ta.selectionEnd, 'end');
        ta.dispatchEvent(new Event('input'));
      }
    });
    ta.addEventListener('blur', () => { delete ta.dataset.tabOut; });
    exampleBtn.addEventListener('click', () => loadExample().catch((e) => { status.textContent = e.message; }));
    formatBtn.addEventListener('click', () => {
      const s = checkSyntax();
      if (s !== null) setText(pretty(s));
    });
    specFile.addEventListener('change', async () => {
      const f = specFile.files[0];
      if (!f) return;
      const text = await f.text();
      let out = text;
      try {
        const v = JSON.parse(text);
        /* accept an execute body {"inputs": spec} too */
        out = pretty(v && v.inputs && !v.vehicle ? v.inputs : v);
      } catch (e) { /* keep the text as is: the syntax error is shown */ }
      setText(out);
      toast(`Loaded ${f.name}`);
      specFile.value = '';
    });
    windFile.addEventListener('change', async () => {
      const f = windFile.files[0];
      windFile.value = '';
      if (f) snd.load(f);
    });
    submit.addEventListener('click', async () => {
      const spec = checkSyntax();
      if (spec === null) { ta.focus(); return; }
      const w = spec && spec.wind;
      if (w && typeof w.sounding === 'string' && w.sounding.startsWith(CSV_PLACEHOLDER)) {
        /* a sounding from the panel: its text, and the azimuth it asks for (no default) */
        const problems = snd.complete(w);
        if (problems.length) {
          showErrors(problems, 'Not submitted: the wind sounding needs ' + (problems.length > 1 ? 'these' : 'this'));
          snd.focusFirstProblem();
          return;
        }
      } else if (w && typeof w.csv === 'string' && w.csv.startsWith(CSV_PLACEHOLDER)) {
        if (!attached || attached.name !== w.csv.slice(CSV_PLACEHOLDER.length)) {
          showErrors([{ path: 'wind.csv', message: `the attached file ${w.csv.slice(CSV_PLACEHOLDER.length)} is gone (page reloaded?): choose it again with Wind profile CSV…` }], 'Not submitted');
          return;
        }
        w.csv = attached.text;
      }
      submit.disabled = true;
      const old = submit.textContent;
      submit.textContent = 'Submitting…';
      try {
        const { res, body } = await apiJson('/processes/flight/execution', {
          method: 'POST',
          headers: { 'Content-Type': 'application/json', 'Prefer': 'respond-async', 'Accept': 'application/json' },
          body: JSON.stringify({ inputs: spec }),
        });
        if (gen !== viewGen) return;
        if (res.status === 201 && body && body.jobID) {
          rememberName(body.jobID, spec.name);
          location.hash = '#/jobs/' + body.jobID;
          return;
        }
        const errors = (body && Array.isArray(body.errors)) ? body.errors : [];
        showErrors(errors, problemText(body, res));
        const first = errList.querySelector('button');
        if (first) first.focus();
      } catch (e) {
        showErrors([], 'cannot reach the daemon: ' + e.message);
      } finally {
        submit.disabled = false;
        submit.textContent = old;
      }
    });

    const draft = sessionStorage.getItem(DRAFT_KEY);
    if (draft && draft.trim()) setText(draft);
    else loadExample().catch((e) => { status.textContent = e.message; });
  }

  /* ================================================================= view: job page */
  function viewJob(gen, id) {
    markNav('');
    document.title = 'Job — flexascent';
    const title = h('h1', { id: 'job-name' }, 'job ' + id.slice(0, 8));
    const st = badge('accepted');
    const cancel = h('button', { type: 'button', class: 'danger', id: 'cancel', hidden: true }, 'Cancel job');
    const bar = progressBar(true);
    bar.id = 'job-progress';
    const dd = {};
    const meta = h('dl', { class: 'meta' }, ['Job ID', 'Status message', 'Created', 'Started', 'Finished'].map((k) => {
      dd[k] = h('dd', null, '—');
      return [h('dt', null, k), dd[k]];
    }));
    dd['Job ID'].replaceChildren(h('code', null, id));
    const alertBox = h('div', { id: 'job-alert', hidden: true, tabindex: '-1' });
    const results = h('section', { id: 'results', hidden: true, 'aria-label': 'Results' });
    main.replaceChildren(h('div', { class: 'sheet' },
      h('div', { class: 'crumbs' }, h('a', { href: '#/' }, 'Jobs'), ' / job'),
      h('div', { class: 'titlebar' }, title, st, cancel),
      bar, meta, alertBox, results));

    let info = null, figuresGen = 0;
    const loadOnce = resultsOnce(results, () => loadResults());
    function show(j) {
      info = j;
      const name = jobName(j);
      title.textContent = name || 'job ' + id.slice(0, 8);
      document.title = `${name || 'job ' + id.slice(0, 8)} (${j.status}) — flexascent`;
      setBadge(st, j.status);
      bar.set(j.progress, j.status);
      dd['Status message'].textContent = j.message || '—';
      dd.Created.replaceChildren(timeEl(j.created));
      dd.Started.replaceChildren(timeEl(j.started));
      dd.Finished.replaceChildren(timeEl(j.finished), j.finished && j.started ? h('span', { class: 'muted' }, ` (ran ${duration(j.started, j.finished)})`) : '');
      const active = j.status === 'accepted' || j.status === 'running';
      if (cancel.hidden === active) cancel.hidden = !active;
      if (j.status === 'failed') {
        alertBox.hidden = false;
        alertBox.className = 'alert';
        alertBox.setAttribute('role', 'alert');
        alertBox.replaceChildren(h('h3', null, 'The flight failed'), h('p', { id: 'fail-reason' }, j.message || 'no reason given'));
      } else if (j.status === 'dismissed') {
        alertBox.hidden = false;
        alertBox.className = 'alert info';
        alertBox.setAttribute('role', 'status');
        alertBox.replaceChildren(h('h3', null, 'Dismissed'), h('p', null, j.message || 'the job was dismissed; its results are gone'));
        results.hidden = true;
      } else {
        alertBox.hidden = true;
      }
      // a flight that failed numerically keeps its partial history: show it like a result
      const partial = j.status === 'failed' && (j.links || []).some((l) => /\/results$/.test(l.href || ''));
      if (j.status === 'successful' || partial) loadOnce();
    }
    wireCancel(cancel, id, () => gen === viewGen, show, alertBox, 'Job');

    async function loadResults() {
      /* Summary, units, spec echo and warnings without the full histories (they can be
       * large): a few histories for their units, one sample each. */
      const { res, body } = await apiJson(`/jobs/${id}/results?variables=t,altitude,mach,dynamic_pressure,alpha,delta,bending_moment,q_alpha&stride=1000000000`);
      if (gen !== viewGen) return;
      if (!res.ok) throw new Error(problemText(body, res));
      const doc = body;
      const spec = doc.spec || {};
      if (spec.name) { rememberName(id, spec.name); title.textContent = spec.name; document.title = `${spec.name} (${info ? info.status : 'successful'}) — flexascent`; }
      const U = doc.units || {};
      const S = doc.summary || {};
      const L = (doc.unit_system === 'SI') ? 'm' : 'ft';
      const uAlt = unit(U.altitude || L), uQ = unit(U.dynamic_pressure), uM = unit(U.bending_moment);
      const integ = spec.integration || {};
      const dt = Number(integ.output_interval) || 0.1;
      const tEnd = Math.min(Number(integ.t_final) || (S.samples - 1) * dt, (S.samples - 1) * dt);

      const base = id.slice(0, 8);
      const fname = (spec.name || 'job').replace(/[^A-Za-z0-9._-]+/g, '_').slice(0, 60) + '-' + base;
      const dlJson = h('button', { type: 'button', id: 'dl-json' }, 'Download result JSON');
      const dlCsv = h('button', { type: 'button', id: 'dl-csv' }, 'Download histories CSV');
      const dlRun = (btn, path, file) => btn.addEventListener('click', async () => {
        btn.disabled = true;
        try { await download(path, file); } catch (e) { toast('download failed: ' + e.message); }
        finally { btn.disabled = false; }
      });
      dlRun(dlJson, `/jobs/${id}/results`, fname + '.json');
      dlRun(dlCsv, `/jobs/${id}/results?format=csv`, fname + '.csv');

      const peak = (label, key, p, u) => p ? h('tr', { 'data-peak': key },
        h('th', { scope: 'row' }, label),
        h('td', { class: 'num', 'data-label': 'Value' }, num(p.value), ' ', h('span', { class: 'unit' }, u)),
        h('td', { class: 'num', 'data-label': 'Time [s]' }, num(p.time, 4)),
        h('td', { class: 'num', 'data-label': 'Mach' }, num(p.mach, 4)),
        h('td', { class: 'num', 'data-label': `Altitude [${uAlt}]` }, num(p.altitude))) : null;
      const peaks = h('table', { id: 'peaks', class: 'stack' },
        h('caption', null, 'Peaks'),
        h('thead', null, h('tr', null, h('th', { scope: 'col' }, 'Quantity'), h('th', { class: 'num', scope: 'col' }, 'Value'),
          h('th', { class: 'num', scope: 'col' }, 'Time [s]'), h('th', { class: 'num', scope: 'col' }, 'Mach'),
          h('th', { class: 'num', scope: 'col' }, `Altitude [${uAlt}]`))),
        h('tbody', null,
          peak('Max dynamic pressure q', 'max_q', S.max_q, uQ),
          peak('Max angle of attack α', 'max_alpha', S.max_alpha, 'deg'),
          peak('Max total angle of attack', 'max_alpha_total', S.max_alpha_total, 'deg'),
          peak('Max rigid-body angle of attack', 'max_alpha_rigid', S.max_alpha_rigid, 'deg'),
          peak('Max gimbal angle δ', 'max_gimbal', S.max_gimbal, 'deg'),
          S.planes > 1 ? peak('Max sideslip β', 'max_beta', S.max_beta, 'deg') : null,
          S.planes > 1 ? peak('Max gimbal deflection (both planes)', 'max_gimbal_total', S.max_gimbal_total, 'deg') : null,
          peak('Max q·α (total)', 'max_q_alpha', S.max_q_alpha, unit((doc.units || {}).q_alpha || ''))));
      // the rigid comparison flight (same flight without modes and slosh), when flown
      const rc = S.rigid_comparison && Array.isArray(S.rigid_comparison.stations) ? S.rigid_comparison : null;
      const rigidPeak = (i) => {
        const r = rc && rc.stations[i];
        return r ? Math.max(Math.abs(r.max), Math.abs(r.min)) : null;
      };
      const stations = h('table', { id: 'stations', class: 'stack' },
        h('caption', null, `Peak bending moment at the output stations [${uM}]`),
        h('thead', null, h('tr', null, h('th', { class: 'num', scope: 'col' }, `Station [${L}]`),
          h('th', { class: 'num', scope: 'col' }, 'Max'), h('th', { class: 'num', scope: 'col' }, 'at t [s]'),
          h('th', { class: 'num', scope: 'col' }, 'Min'), h('th', { class: 'num', scope: 'col' }, 'at t [s]'),
          rc ? h('th', { class: 'num', scope: 'col', title: 'largest |moment| of the same flight rigid (no modes, no slosh)' }, 'Rigid peak') : null,
          rc ? h('th', { class: 'num', scope: 'col' }, 'Flexible / rigid') : null)),
        h('tbody', null, (S.stations || []).map((s, i) => h('tr', null,
          h('td', { class: 'num', 'data-label': `Station [${L}]` }, num(s.station)),
          h('td', { class: 'num', 'data-label': 'Max' }, num(s.max)),
          h('td', { class: 'num', 'data-label': 'at t [s]' }, num(s.time_of_max, 4)),
          h('td', { class: 'num', 'data-label': 'Min' }, num(s.min)),
          h('td', { class: 'num', 'data-label': 'at t [s]' }, num(s.time_of_min, 4)),
          rc ? h('td', { class: 'num', 'data-label': 'Rigid peak' }, rigidPeak(i) === null ? '—' : num(rigidPeak(i))) : null,
          rc ? h('td', { class: 'num', 'data-label': 'Flexible / rigid', 'data-ratio': '' },
            Array.isArray(rc.peak_ratio) && rc.peak_ratio[i] !== undefined ? num(rc.peak_ratio[i], 4) : '—') : null))));
      const sv = S.solver || {};
      const kv = (k, v) => h('tr', null, h('th', { scope: 'row' }, k), h('td', { class: 'num' }, v));
      const solver = h('table', { id: 'solver' }, h('caption', null, 'Solver'),
        h('tbody', null,
          kv('Method', sv.method || '—'),
          kv('Accepted steps', num(sv.steps, 9)),
          kv('Rejected steps', num(sv.rejected_steps, 9)),
          kv('RHS evaluations', num(sv.rhs_evaluations, 9)),
          kv('Smallest step [s]', num(sv.min_dt, 4)),
          kv('Largest step [s]', num(sv.max_dt, 4)),
          kv('Wall time [s]', num(sv.wall_seconds, 3)),
          kv('Samples', `${num(S.samples, 9)} every ${num(dt, 4)} s to ${num(tEnd, 5)} s`)));
      const extra = [];
      if (Array.isArray(S.max_mode_q) && S.max_mode_q.length) {
        extra.push(h('table', { id: 'modes-peaks' }, h('caption', null, 'Largest responses'),
          h('tbody', null,
            S.max_mode_q.map((v, i) => kv(`Mode ${i + 1} |q| [${L}]`, num(v, 4))),
            (S.max_slosh || []).map((v, i) => kv(`Slosh ${((doc.layout || {}).slosh_names || [])[i] || i + 1} |ζ| [${L}]`, num(v, 4))))));
      }
      const warns = Array.isArray(doc.warnings) ? doc.warnings : [];
      const figs = h('div', { class: 'figures', id: 'figures' });
      const V = S.verdict || { assessed: false };
      results.replaceChildren(...[
        verdictBox(V, L),
        h('div', { class: 'downloads' }, dlJson, dlCsv),
        h('h2', null, 'Summary'),
        h('div', { class: 'summary', id: 'summary' },
          [peaks, stations, solver, ...extra].map((t) => h('div', { class: 'scroll' }, t))),
        doc.wind_qc ? windQcBox(doc.wind_qc, L) : null,
        warns.length ? h('div', { id: 'warnings' }, h('h3', null, 'Warnings'), h('ul', { class: 'warnings' }, warns.map((w) => h('li', null, h('code', null, w.path || ''), ' ', w.message)))) : null,
        h('h2', null, 'Figures'), figs].filter(Boolean));
      results.hidden = false;
      buildFigures(figs, tEnd, dt, S.max_q ? S.max_q.time : tEnd / 2, V);
    }

    /* The verdict (LOADS.md §5), first on the page: GO / NO-GO, the least margin and the
     * controlling station (marked on the deformed-vehicle figure), every violation. */
    /* wind_qc of a wind read from a file (docs/results.md): what was flown and where it ended */
    function windQcBox(q, L) {
      const lt = q.left_table;
      return h('section', { id: 'wind-qc', 'aria-label': 'Wind quality control' },
        h('h3', null, 'Wind sounding'),
        h('p', { class: 'small' }, `${q.format}${q.station ? ' · ' + q.station : ''}${q.time ? ' · ' + q.time : ''}: `,
          `${q.levels_read} read, ${q.levels_used} used, ${q.dropped_total ?? q.dropped.length} dropped; `,
          `${q.gaps.length} gap${q.gaps.length === 1 ? '' : 's'} interpolated; profile ${num(q.bottom)}–${num(q.top)} ${L} MSL`,
          q.flight_azimuth !== null && q.flight_azimuth !== undefined ? `, flight azimuth ${num(q.flight_azimuth)}°` : '', '. ',
          lt ? `The flight left it at t = ${num(lt.time, 4)} s (${num(lt.altitude)} ${L}); above it: ${q.above_top}${q.refused ? ' — NO-GO (wind_table)' : ''}.`
            : `The flight stayed below its top (highest ${num(q.max_altitude)} ${L}).`));
    }
    function verdictBox(V, L) {
      if (!V.assessed) {
        return h('section', { id: 'verdict', class: 'verdict none', 'data-go': 'none', 'aria-label': 'Verdict' },
          h('h2', null, 'Verdict: not assessed'),
          h('p', { class: 'small' }, 'The spec gives no allowables (spec member "allowables"), so there is no GO/NO-GO.'));
      }
      const c = V.controlling || {};
      const fmtM = (m) => (m === null || m === undefined) ? '—' : (m >= 0 ? '+' : '') + Number(m).toFixed(3);
      const plane = (p) => p ? p + ' plane' : '—';
      const lines = [];
      if (c.station !== null && c.station !== undefined && c.margin !== null)
        lines.push(h('p', { id: 'controlling' }, 'Least margin of safety ', h('strong', null, fmtM(c.margin)),
          ` at the controlling station x = ${num(c.station)} ${L} (${c.criterion || ''}, t = ${num(c.time, 4)} s, ${plane(c.plane)}); `,
          'it is marked by a red dashed line on the deformed-vehicle figure.'));
      else lines.push(h('p', { id: 'controlling' }, 'No structural allowable is loaded.'));
      const w = V.window || {};
      lines.push(h('p', { class: 'small muted' }, V.factor_of_safety === null || V.factor_of_safety === undefined
        ? 'No allowables given: the verdict is the wind’s cover of the flight alone; assessment window '
        : `Factor of safety ${num(V.factor_of_safety, 4)}; assessment window `,
        w.t0 === null || w.t0 === undefined ? 'empty' : `${num(w.t0, 4)}–${num(w.t1, 4)} s`,
        `; gimbal ${num(V.gimbal && V.gimbal.max ? V.gimbal.max.value : null, 4)}° of ${num(V.gimbal ? V.gimbal.allowable : null, 4)}°`));
      const vs = Array.isArray(V.violations) ? V.violations : [];
      let table = null;
      if (vs.length) {
        const th = (t) => h('th', { scope: 'col' }, t);
        table = h('div', { class: 'scroll' }, h('table', { id: 'violations', class: 'stack' },
          h('caption', null, `${vs.length} violation${vs.length > 1 ? 's' : ''}`),
          h('thead', null, h('tr', null, th('Criterion'), th(`Station [${L}]`), th('Plane'), th('Time [s]'),
            th('Applied'), th('Allowable'), th('Margin'))),
          h('tbody', null, vs.map((x) => h('tr', { 'data-criterion': x.criterion },
            h('td', { 'data-label': 'Criterion' }, x.criterion),
            h('td', { class: 'num', 'data-label': `Station [${L}]` }, x.station === null ? '—' :
              num(x.station) + (x.station_to > x.station_from ? ` (${num(x.station_from)}–${num(x.station_to)})` : '')),
            h('td', { 'data-label': 'Plane' }, x.plane || '—'),
            h('td', { class: 'num', 'data-label': 'Time [s]' }, num(x.time, 4)),
            h('td', { class: 'num', 'data-label': 'Applied' }, num(x.applied), ' ', h('span', { class: 'unit' }, unit(x.unit))),
            h('td', { class: 'num', 'data-label': 'Allowable' }, num(x.allowable), ' ', h('span', { class: 'unit' }, unit(x.unit))),
            h('td', { class: 'num', 'data-label': 'Margin' }, fmtM(x.margin)))))));
      }
      return h('section', { id: 'verdict', class: 'verdict ' + (V.go ? 'go' : 'nogo'), 'data-go': V.go ? 'go' : 'nogo',
        role: 'status', 'aria-label': 'Verdict' },
        h('h2', null, 'Verdict: ', h('span', { id: 'verdict-word' }, V.go ? 'GO' : 'NO-GO')), ...lines, table);
    }

    /* Figures: fetched as blobs (so the bearer token is sent), two at a time. */
    function buildFigures(figs, tEnd, dt, tStart, V) {
      const fg = ++figuresGen;
      const jobs = [];
      for (const [name, label] of FIGURES) {
        if (ASSESSED_FIGURES.has(name) && !(V && V.assessed)) continue;
        const img = h('img', { alt: `${label} (figure “${name}”)`, 'data-figure': name, width: '1200', height: '800' });
        const cap = h('figcaption', null, h('span', { class: 'title' }, label));
        const fig = h('figure', { id: 'fig-' + name, class: name === 'deformed' ? 'wide' : '', 'aria-busy': 'true' }, img, cap);
        const dl = h('button', { type: 'button', class: 'link small' }, 'PNG');
        dl.addEventListener('click', () => download(`/jobs/${id}/figures/${name}.png${img.dataset.query || ''}`,
          `${name}${img.dataset.time ? '-t' + img.dataset.time : ''}-${id.slice(0, 8)}.png`).catch((e) => toast(e.message)));
        cap.append(dl);
        if (name === 'deformed') {
          const decimals = Math.max(0, Math.min(4, Math.ceil(-Math.log10(dt) - 1e-9)));
          const snap = (t) => Math.min(tEnd, Math.max(0, Math.round(t / dt) * dt));
          const t0 = snap(tStart);
          const range = h('input', { type: 'range', id: 'time', min: '0', max: String(tEnd), step: String(dt), value: String(t0), 'aria-describedby': 'time-out' });
          const out = h('output', { id: 'time-out', for: 'time' }, `t = ${t0.toFixed(decimals)} s`);
          const slider = h('div', { class: 'slider' }, h('label', { for: 'time' }, 'Time'), range, out,
            h('span', { class: 'small muted' }, 'arrow keys step one output interval'));
          fig.prepend(slider);
          let timer = 0, seq = 0;
          const render = (t) => {
            const mine = ++seq;
            fig.setAttribute('aria-busy', 'true');
            loadFigure(img, name, t.toFixed(decimals), () => mine === seq && fg === figuresGen)
              .finally(() => { if (mine === seq) fig.setAttribute('aria-busy', 'false'); });
          };
          range.addEventListener('input', () => {
            const t = snap(Number(range.value));
            out.textContent = `t = ${t.toFixed(decimals)} s`;
            clearTimeout(timer);
            timer = setTimeout(() => render(t), 120);
          });
          jobs.push(() => loadFigure(img, name, t0.toFixed(decimals), () => fg === figuresGen).finally(() => fig.setAttribute('aria-busy', 'false')));
        } else {
          jobs.push(() => loadFigure(img, name, null, () => fg === figuresGen).finally(() => fig.setAttribute('aria-busy', 'false')));
        }
        figs.append(fig);
      }
      /* in page order (deformed, the one the slider drives, first), 2 in flight */
      let next = 0;
      const lane = async () => { while (next < jobs.length && gen === viewGen) await jobs[next++](); };
      lane(); lane();
    }
    async function loadFigure(img, name, time, current) {
      const q = time !== null ? `?time=${encodeURIComponent(time)}` : '';
      try {
        const res = await api(`/jobs/${id}/figures/${name}.png${q}`);
        if (!res.ok) {
          let b = null;
          try { b = await res.json(); } catch (e) { /* not JSON */ }
          if (current()) { img.alt = `${name}: ${problemText(b, res)}`; img.dataset.error = '1'; }
          return;
        }
        const blob = await res.blob();
        if (!current() || gen !== viewGen) return;
        const u = objectUrl(blob);
        await new Promise((resolve) => {
          img.onload = img.onerror = () => resolve();
          const old = img.src;
          img.src = u;
          img.dataset.query = q;
          img.dataset.time = time || '';
          delete img.dataset.error;
          if (old) revoke(old);
        });
        img.dataset.loaded = String(Number(img.dataset.loaded || 0) + 1);
      } catch (e) {
        if (current()) { img.alt = `${name}: ${e.message}`; img.dataset.error = '1'; }
      }
    }

    (async () => {
      let errors = 0;
      while (gen === viewGen) {
        try {
          const { res, body } = await apiJson('/jobs/' + id);
          if (gen !== viewGen) return;
          if (res.status === 404) {
            main.replaceChildren(h('div', { class: 'sheet' }, h('div', { class: 'crumbs' }, h('a', { href: '#/' }, 'Jobs'), ' / job'),
              h('h1', null, 'No such job'), h('p', null, problemText(body, res))));
            return;
          }
          if (res.ok && body.processID === 'campaign') { location.replace('#/campaigns/' + id); return; }
          if (res.ok) { errors = 0; show(body); }
          if (info && !['accepted', 'running'].includes(info.status)) return;
        } catch (e) {
          if (++errors === 3) toast('cannot reach the daemon; still trying');
        }
        await sleep(document.hidden ? 5 * POLL_JOB_MS : POLL_JOB_MS);
      }
    })();
  }

  /* ================================================================= view: new campaign */
  /* A campaign (docs/campaign.md) from a set of sounding files: each file picked or dropped is
   * read by POST /winds/qc (accepted: usable; refused: the daemon's reason) and each accepted
   * file becomes one item of a `soundings` member source {name, text} (format auto); optional
   * synthetic members {count, seed}; the azimuths are asked for (no default); the base is the
   * New job editor's spec (this tab's draft) or the built-in example. */
  const CAMPAIGN_FIGURES = [
    ['availability', 'Launch availability'],
    ['exceedance', 'Exceedance of the peak moment per station'],
    ['design-envelope', 'Design envelope along the body'],
    ['margin-histogram', 'Minimum margin of safety, histogram'],
  ];
  /* Figures that need a structural margin in some member (allowables in the base). */
  const ASSESSED_CAMPAIGN_FIGURES = new Set(['margin-histogram']);
  const MEMBER_FLIGHTS_KEY = 'flexascent.member-flights';
  /* member rows in the page at once (a 10^5-member table would make the page crawl) */
  const MEMBER_ROWS_SHOWN = 2000;

  function viewCampaignNew(gen) {
    markNav('campaign');
    document.title = 'New campaign — flexascent';
    const files = [];   /* {name, text, state: 'reading'|'accepted'|'refused', detail, tr} */
    const picker = h('input', { type: 'file', id: 'camp-files', multiple: true });
    const drop = h('div', { class: 'drop', id: 'camp-drop', tabindex: '0', role: 'button',
      'aria-label': 'Drop sounding files here, or press Enter to choose them' },
      h('strong', null, 'Drop sounding files here'), h('br'),
      h('span', { class: 'small muted' }, 'one member per file: UWyo TEXT:LIST (text or HTML), NCAR/EOL ESC, SPC/SHARPpy, IGRA v2, CSV — or use “Sounding files…”'));
    const tbody = h('tbody');
    const ftable = h('table', { id: 'camp-file-list', class: 'stack', hidden: true },
      h('caption', null, 'Sounding files'),
      h('thead', null, h('tr', null, h('th', { scope: 'col' }, 'File'), h('th', { scope: 'col' }, 'Quality control'),
        h('th', { scope: 'col' }, 'Member'), h('th', { scope: 'col' }, h('span', { class: 'visually-hidden' }, 'Remove')))),
      tbody);
    const fcount = h('p', { id: 'camp-file-count', class: 'small muted', 'aria-live': 'polite' }, 'No files yet.');
    const name = h('input', { id: 'camp-name', type: 'text', placeholder: 'e.g. July availability' });
    const az = h('input', { id: 'camp-azimuths', type: 'text', inputmode: 'decimal', required: true, placeholder: 'required, e.g. 90 or 90, 95', 'aria-describedby': 'camp-az-help' });
    const synCount = h('input', { id: 'camp-syn-count', type: 'number', min: '0', step: '1', placeholder: '0' });
    const synSeed = h('input', { id: 'camp-syn-seed', type: 'number', step: '1', placeholder: '1' });
    const seed = h('input', { id: 'camp-seed', type: 'number', step: '1', placeholder: '0 (the campaign’s default)' });
    const baseSel = h('select', { id: 'camp-base' });
    const baseInfo = h('p', { id: 'camp-base-info', class: 'small muted' });
    const submit = h('button', { type: 'button', class: 'primary', id: 'camp-submit' }, 'Submit campaign');
    const errList = h('ul', { class: 'errors', id: 'camp-errors' });
    const errHead = h('p', { class: 'small muted', id: 'camp-errors-summary' }, 'Problems are listed here by field path.');
    const row = (label, ctl, help) => h('div', { class: 'snd-row' }, h('label', { for: ctl.id }, label), ctl, help || null);
    main.replaceChildren(h('div', { class: 'sheet camp-form' },
      h('div', { class: 'crumbs' }, h('a', { href: '#/' }, 'Jobs'), ' / new campaign'),
      h('div', { class: 'titlebar' }, h('h1', null, 'New campaign')),
      h('div', { class: 'new-grid' },
        h('div', { class: 'editor' },
          h('h2', null, 'Winds'), drop,
          h('div', { class: 'toolbar' }, h('label', { class: 'file', for: 'camp-files' }, 'Sounding files…', picker)),
          fcount, h('div', { class: 'scroll' }, ftable),
          h('div', { class: 'snd-controls' },
            row('Synthetic members', synCount, h('span', { class: 'small muted' }, 'turbulence realisations on the base wind (docs/campaign.md)')),
            row('Synthetic seed', synSeed)),
          h('h2', null, 'Campaign'),
          h('div', { class: 'snd-controls' },
            row('Name', name),
            row('Flight azimuths', az, h('span', { id: 'camp-az-help', class: 'small muted' }, '° clockwise from north, comma-separated; every member flies at each; no default')),
            row('Campaign seed', seed),
            row('Base (vehicle)', baseSel, baseInfo)),
          h('div', { class: 'below' }, h('span'), submit)),
        h('aside', { class: 'side', 'aria-labelledby': 'camp-val-title' },
          h('h2', { id: 'camp-val-title' }, 'Validation'), errHead, errList))));

    /* the base: the New job editor's draft (when it parses and has a vehicle) or the example
       campaign's base (the example flight with the campaign's integrator, docs/campaign.md) */
    let example = null;
    function draftSpec() {
      try {
        const s = JSON.parse(sessionStorage.getItem(DRAFT_KEY) || '');
        return s && typeof s === 'object' && !Array.isArray(s) && s.vehicle ? s : null;
      } catch (e) { return null; }
    }
    function baseSpec() {
      const s = baseSel.value === 'draft' ? draftSpec() : example;
      if (!s) return null;
      const b = clone(s);
      /* a wind file attached to the editor is not in the draft: the base flies calm air then */
      const w = b.wind;
      if (w && ((typeof w.sounding === 'string' && w.sounding.startsWith(CSV_PLACEHOLDER)) || (typeof w.csv === 'string' && w.csv.startsWith(CSV_PLACEHOLDER)))) delete b.wind;
      return b;
    }
    function describeBase() {
      const b = baseSpec();
      if (!b) { baseInfo.textContent = 'loading the example…'; return; }
      const it = b.integration || {};
      baseInfo.textContent = `“${b.name || 'unnamed'}”, ${b.units || 'US'} units, flown to t = ${it.t_final ?? '—'} s with ${it.method || 'rk4-richardson'}` +
        (b.allowables ? ', with allowables (verdicts and margins)' : ', no allowables (no verdict)');
    }
    function fillBases() {
      const d = draftSpec();
      baseSel.replaceChildren(
        d ? h('option', { value: 'draft' }, `the New job editor’s spec: ${d.name || 'unnamed'}`) : null,
        h('option', { value: 'example' }, 'the built-in example'));
      describeBase();
    }
    baseSel.addEventListener('change', describeBase);
    fillBases();
    apiJson('/processes/campaign').then(({ res, body }) => {
      if (gen !== viewGen) return;
      if (res.ok && body.example && body.example.inputs && body.example.inputs.base) example = body.example.inputs.base;
      describeBase();
    }).catch(() => {});

    function counts() {
      const acc = files.filter((f) => f.state === 'accepted').length;
      const ref = files.filter((f) => f.state === 'refused').length;
      const rd = files.length - acc - ref;
      fcount.textContent = files.length ? `${files.length} file${files.length > 1 ? 's' : ''}: ${acc} accepted, ${ref} refused` + (rd ? `, ${rd} being read` : '') : 'No files yet.';
      ftable.hidden = !files.length;
      let k = 0;
      for (const f of files) f.memberCell.textContent = f.state === 'accepted' ? String(k++) : '—';
    }
    async function qcOf(f) {
      const units = (baseSpec() || {}).units === 'SI' ? 'SI' : 'US';
      let res, b;
      try {
        ({ res, body: b } = await apiJson('/winds/qc?units=' + units, { method: 'POST', headers: { 'Content-Type': 'text/plain; charset=utf-8' }, body: f.text }));
      } catch (e) { f.state = 'refused'; f.detail = 'cannot reach the daemon: ' + e.message; return; }
      if (!res.ok) {
        const head = problemText(b, res);
        const ers = (b && Array.isArray(b.errors)) ? b.errors.map((e) => e.message).filter((m) => m && !head.includes(m)) : [];
        f.state = 'refused';
        f.detail = [head, ...ers].join(' — ');
      } else if (!b.usable) {
        f.state = 'refused';
        f.detail = `${b.format}: not usable, ${b.levels_used} usable level${b.levels_used === 1 ? '' : 's'} (2 needed)`;
      } else {
        f.state = 'accepted';
        f.qc = b;
        f.detail = `${b.format}${b.station ? ' · ' + b.station : ''}${b.time ? ' · ' + b.time : ''}: ${b.levels_used.toLocaleString('en-US')} of ${b.levels_read.toLocaleString('en-US')} levels used` +
          `${b.dropped_total ? ', ' + b.dropped_total + ' dropped' : ''}${b.gaps.length ? ', ' + b.gaps.length + ' gap' + (b.gaps.length > 1 ? 's' : '') : ''}; ${num(b.bottom)}–${num(b.top)} ${b.units.altitude}`;
      }
    }
    function show(f) {
      f.tr.dataset.state = f.state;
      f.stateCell.replaceChildren(h('span', { class: 'status ' + (f.state === 'accepted' ? 'successful' : f.state === 'refused' ? 'failed' : 'running') }, f.state), ' ', h('span', { class: 'small' }, f.detail || ''));
    }
    async function add(list) {
      const added = [];
      for (const file of list) {
        const text = await file.text();
        if (gen !== viewGen) return;
        const f = { name: file.name, text, state: 'reading', detail: 'reading on the server…' };
        const rm = h('button', { type: 'button', class: 'link', 'aria-label': 'Remove ' + file.name }, 'Remove');
        f.stateCell = h('td', { 'data-label': 'Quality control' });
        f.memberCell = h('td', { class: 'num', 'data-label': 'Member' });
        f.tr = h('tr', { 'data-file': file.name }, h('td', { 'data-label': 'File' }, h('strong', null, file.name), h('br'),
          h('span', { class: 'small muted' }, `${text.length.toLocaleString('en-US')} bytes`)), f.stateCell, f.memberCell, h('td', null, rm));
        rm.addEventListener('click', () => { files.splice(files.indexOf(f), 1); f.tr.remove(); counts(); drop.focus(); });
        files.push(f);
        tbody.append(f.tr);
        show(f);
        added.push(f);
      }
      counts();
      /* one file at a time: the QC lane is the daemon's task threads, shared */
      for (const f of added) {
        await qcOf(f);
        if (gen !== viewGen) return;
        show(f);
        counts();
      }
    }
    picker.addEventListener('change', () => { const l = [...picker.files]; picker.value = ''; add(l); });
    drop.addEventListener('click', () => picker.click());
    drop.addEventListener('keydown', (e) => { if (e.key === 'Enter' || e.key === ' ') { e.preventDefault(); picker.click(); } });
    drop.addEventListener('dragover', (e) => { e.preventDefault(); drop.classList.add('over'); });
    drop.addEventListener('dragleave', () => drop.classList.remove('over'));
    drop.addEventListener('drop', (e) => {
      e.preventDefault();
      drop.classList.remove('over');
      const l = e.dataTransfer && e.dataTransfer.files ? [...e.dataTransfer.files] : [];
      if (l.length) add(l);
    });

    function showErrors(errors, detail) {
      errList.replaceChildren(...errors.map((er) => h('li', { 'data-path': er.path || '' }, h('code', null, er.path || '(campaign)'), ' ', h('span', { class: 'msg' }, er.message))));
      errHead.className = 'small error';
      errHead.textContent = detail;
    }
    /* the campaign spec from the page, or the problems that stop it (path, message) */
    function build() {
      const problems = [];
      const azText = az.value.trim();
      const azimuths = azText === '' ? [] : azText.split(/[\s,;]+/).filter(Boolean).map(Number);
      if (!azimuths.length)
        problems.push({ path: 'azimuths', message: 'required: enter the flight azimuth(s) (deg clockwise from north) — a sounding’s headwind and crosswind depend on it, and it has no default' });
      else if (azimuths.some((a) => !Number.isFinite(a)))
        problems.push({ path: 'azimuths', message: `not a list of numbers: "${azText}"` });
      if (files.some((f) => f.state === 'reading')) problems.push({ path: 'members', message: 'wait: a sounding file is still being read' });
      const members = [];
      const acc = files.filter((f) => f.state === 'accepted');
      if (acc.length) members.push({ soundings: acc.map((f) => ({ name: f.name, text: f.text })) });
      const n = synCount.value.trim() === '' ? 0 : Number(synCount.value);
      if (!Number.isInteger(n) || n < 0) problems.push({ path: 'members[].synthetic.count', message: `a whole number ≥ 0: "${synCount.value}"` });
      else if (n > 0) members.push({ synthetic: { count: n, seed: synSeed.value.trim() === '' ? 1 : Number(synSeed.value) } });
      if (!members.length && !problems.some((p) => p.path === 'members')) problems.push({ path: 'members', message: 'no members: add at least one accepted sounding file, or synthetic members' });
      const base = baseSpec();
      if (!base) problems.push({ path: 'base', message: 'no base spec yet (the example is loading)' });
      const c = { name: name.value.trim() || (base && base.name ? `${base.name}: ${acc.length} sounding${acc.length === 1 ? '' : 's'}` : 'campaign'), base, members, azimuths };
      if (seed.value.trim() !== '') c.seed = Number(seed.value);
      return { c, problems };
    }
    submit.addEventListener('click', async () => {
      const { c, problems } = build();
      if (problems.length) {
        showErrors(problems, 'Not submitted: ' + (problems.length > 1 ? `${problems.length} problems` : 'one problem'));
        if (problems.some((p) => p.path === 'azimuths')) az.focus();
        return;
      }
      submit.disabled = true;
      const old = submit.textContent;
      submit.textContent = 'Submitting…';
      try {
        const { res, body } = await apiJson('/processes/campaign/execution', {
          method: 'POST',
          headers: { 'Content-Type': 'application/json', 'Prefer': 'respond-async', 'Accept': 'application/json' },
          body: JSON.stringify({ inputs: c }),
        });
        if (gen !== viewGen) return;
        if (res.status === 201 && body && body.jobID) {
          rememberName(body.jobID, c.name);
          location.hash = '#/campaigns/' + body.jobID;
          return;
        }
        showErrors((body && Array.isArray(body.errors)) ? body.errors : [], problemText(body, res));
      } catch (e) {
        showErrors([], 'cannot reach the daemon: ' + e.message);
      } finally {
        submit.disabled = false;
        submit.textContent = old;
      }
    });
  }
  function clone(v) { return JSON.parse(JSON.stringify(v)); }

  /* ================================================================= view: campaign job */
  /* Progress in members while it runs (polled), cancel; when done: the availability, the member
   * table (sortable by every column; a row opens that member's flight: its job spec from
   * GET /jobs/ID/members/K/spec flown as a flight job), downloads, the four figures. */
  function viewCampaign(gen, id) {
    markNav('');
    document.title = 'Campaign — flexascent';
    const title = h('h1', { id: 'job-name' }, 'campaign ' + id.slice(0, 8));
    const st = badge('accepted');
    const cancel = h('button', { type: 'button', class: 'danger', id: 'cancel', hidden: true }, 'Cancel campaign');
    const bar = progressBar(true);
    bar.id = 'job-progress';
    const membersOut = h('p', { id: 'camp-progress', class: 'small', 'aria-live': 'polite' });
    const dd = {};
    const meta = h('dl', { class: 'meta' }, ['Job ID', 'Status message', 'Created', 'Started', 'Finished'].map((k) => {
      dd[k] = h('dd', null, '—');
      return [h('dt', null, k), dd[k]];
    }));
    dd['Job ID'].replaceChildren(h('code', null, id));
    const alertBox = h('div', { id: 'job-alert', hidden: true, tabindex: '-1' });
    const results = h('section', { id: 'results', hidden: true, 'aria-label': 'Campaign results' });
    main.replaceChildren(h('div', { class: 'sheet' },
      h('div', { class: 'crumbs' }, h('a', { href: '#/' }, 'Jobs'), ' / campaign'),
      h('div', { class: 'titlebar' }, title, h('span', { class: 'proc', 'data-process': 'campaign' }, 'campaign'), st, cancel),
      bar, membersOut, meta, alertBox, results));

    let info = null;
    const loadOnce = resultsOnce(results, () => loadResults());
    function show(j) {
      info = j;
      const nm = jobName(j);
      title.textContent = nm || 'campaign ' + id.slice(0, 8);
      document.title = `${nm || 'campaign ' + id.slice(0, 8)} (${j.status}) — flexascent`;
      setBadge(st, j.status);
      bar.set(j.progress, j.status);
      const m = j.members || {};
      membersOut.textContent = m.total !== undefined ? `${m.done} of ${m.total} member${m.total === 1 ? '' : 's'} flown` : '';
      membersOut.dataset.done = m.done ?? '';
      membersOut.dataset.total = m.total ?? '';
      dd['Status message'].textContent = j.message || '—';
      dd.Created.replaceChildren(timeEl(j.created));
      dd.Started.replaceChildren(timeEl(j.started));
      dd.Finished.replaceChildren(timeEl(j.finished), j.finished && j.started ? h('span', { class: 'muted' }, ` (ran ${duration(j.started, j.finished)})`) : '');
      const active = j.status === 'accepted' || j.status === 'running';
      if (cancel.hidden === active) cancel.hidden = !active;
      if (j.status === 'failed' || j.status === 'dismissed') {
        alertBox.hidden = false;
        alertBox.className = j.status === 'failed' ? 'alert' : 'alert info';
        alertBox.setAttribute('role', j.status === 'failed' ? 'alert' : 'status');
        alertBox.replaceChildren(h('h3', null, j.status === 'failed' ? 'The campaign failed' : 'Dismissed'), h('p', { id: 'fail-reason' }, j.message || ''));
      } else alertBox.hidden = true;
      if (j.status === 'successful') loadOnce();
    }
    wireCancel(cancel, id, () => gen === viewGen, show, alertBox, 'Campaign');

    async function loadResults() {
      const { res, body: doc } = await apiJson(`/jobs/${id}/results`);
      if (gen !== viewGen) return;
      if (!res.ok) throw new Error(problemText(doc, res));
      if (doc.name) { rememberName(id, doc.name); title.textContent = doc.name; }
      const U = doc.units || {};
      const L = unit(U.station || (doc.unit_system === 'SI' ? 'm' : 'ft')), uM = unit(U.moment), uQA = unit(U.q_alpha);
      const rows = Array.isArray(doc.members) ? doc.members : [];
      const stations = Array.isArray(doc.stations) ? doc.stations : [];
      const assessed = rows.some((r) => r.verdict !== null && r.verdict !== undefined);
      const S = doc.statistics || {};
      const A = S.availability;
      const avail = A ? h('section', { id: 'availability', class: 'verdict ' + (A.go === A.n ? 'go' : 'nogo'), 'aria-label': 'Availability' },
        h('h2', null, 'Availability: ', h('span', { id: 'avail-go' }, `GO ${A.go}/${A.n}`)),
        h('p', { id: 'avail-p' }, `p = ${num(A.p * 100, 4)} %; Wilson 95 % interval ${num(A.wilson95[0] * 100, 4)}–${num(A.wilson95[1] * 100, 4)} %`),
        h('p', { class: 'small muted' }, A.rule || '')) : h('p', { class: 'muted' }, 'No statistics in this document.');

      const fname = (doc.name || 'campaign').replace(/[^A-Za-z0-9._-]+/g, '_').slice(0, 60) + '-' + id.slice(0, 8);
      const dlJson = h('button', { type: 'button', id: 'dl-json' }, 'Download result JSON');
      const dlCsv = h('button', { type: 'button', id: 'dl-csv' }, 'Download member table CSV');
      const dlRun = (btn, path, file) => btn.addEventListener('click', async () => {
        btn.disabled = true;
        try { await download(path, file); } catch (e) { toast('download failed: ' + e.message); }
        finally { btn.disabled = false; }
      });
      dlRun(dlJson, `/jobs/${id}/results`, fname + '.json');
      dlRun(dlCsv, `/jobs/${id}/results?format=csv`, fname + '.csv');

      /* columns: key, label, value of a row (number, string or null), cell text */
      const minOf = (a) => Array.isArray(a) && a.some((x) => typeof x === 'number') ? Math.min(...a.filter((x) => typeof x === 'number')) : null;
      const pv = (p) => p && typeof p.value === 'number' ? p.value : null;
      const cols = [
        ['index', '#', (r) => r.index, (r) => String(r.index)],
        ['name', 'Member', (r) => r.name || '', (r) => r.name || '', (r) => r.source || ''],
        ['azimuth', 'Azimuth [deg]', (r) => r.azimuth, (r) => num(r.azimuth)],
        ['status', 'Status', (r) => r.status || '', (r) => r.status + (r.reason ? ': ' + r.reason : '')],
        ['verdict', 'Verdict', (r) => r.verdict === null || r.verdict === undefined ? (r.go ? 'GO' : 'NO-GO') : r.verdict,
          (r) => r.verdict === null || r.verdict === undefined ? (r.status === 'successful' ? '—' : 'NO-GO') : r.verdict],
        assessed ? ['min_margin', 'Min margin', (r) => typeof r.min_margin_flight === 'number' ? r.min_margin_flight : minOf(r.min_margin),
          (r) => { const v = typeof r.min_margin_flight === 'number' ? r.min_margin_flight : minOf(r.min_margin); return v === null ? '—' : (v >= 0 ? '+' : '') + v.toFixed(3); }] : null,
        ['controlling_station', `Controlling station [${L}]`, (r) => r.controlling_station, (r) => num(r.controlling_station)],
        ...stations.map((s, i) => [`peak_moment_${i}`, `Peak moment at ${num(s)} ${L} [${uM}]`, (r) => Array.isArray(r.peak_moment) ? r.peak_moment[i] : null,
          (r) => num(Array.isArray(r.peak_moment) ? r.peak_moment[i] : null)]),
        ['body_peak', `Body peak [${uM}]`, (r) => pv(r.body_peak), (r) => r.body_peak ? `${num(r.body_peak.value)} at ${num(r.body_peak.station)}` : '—'],
        ['max_q_alpha', `Max q·α [${uQA}]`, (r) => pv(r.max_q_alpha), (r) => num(pv(r.max_q_alpha))],
        ['max_gimbal', 'Max gimbal [deg]', (r) => pv(r.max_gimbal), (r) => num(pv(r.max_gimbal), 4)],
      ].filter(Boolean);
      const tbody = h('tbody');
      const heads = cols.map(([key, label]) => {
        const b = h('button', { type: 'button', class: 'sort', 'data-sort': key }, label);
        const th = h('th', { scope: 'col', 'data-col': key, 'aria-sort': key === 'index' ? 'ascending' : 'none' }, b);
        b.addEventListener('click', () => sortBy(key));
        return th;
      });
      const table = h('table', { id: 'members', class: 'stack members' },
        h('caption', null, `${rows.length} member${rows.length === 1 ? '' : 's'} — click a header to sort, a row to open that member’s flight`),
        h('thead', null, h('tr', null, heads)), tbody);
      /* rows are built when first shown: a long campaign shows its first MEMBER_ROWS_SHOWN in
       * the current order (sorting reaches the others) */
      const trs = rows.map((r) => ({ r, tr: null }));
      const rowEl = (t) => {
        if (t.tr) return t.tr;
        const r = t.r;
        const open = h('button', { type: 'button', class: 'link', 'data-open': r.index, title: 'Fly this member as a flight job and open it' }, cols[0][3](r));
        t.tr = h('tr', { 'data-member': r.index, class: 'member-row' + (r.go ? '' : ' nogo') },
          cols.map((c, ci) => h('td', { class: typeof c[2](r) === 'number' ? 'num' : '', 'data-label': c[1], 'data-col': c[0] },
            ci === 0 ? open : c[3](r), c[4] ? h('span', { class: 'src' }, c[4](r)) : null)));
        t.tr.addEventListener('click', (e) => { if (!e.target.closest('button') || e.target === open) openMember(r.index, open); });
        return t.tr;
      };
      const shownNote = h('p', { class: 'small muted', id: 'members-shown', hidden: trs.length <= MEMBER_ROWS_SHOWN },
        `The first ${MEMBER_ROWS_SHOWN.toLocaleString('en-US')} of ${trs.length.toLocaleString('en-US')} members in this order are shown: sort by a column to see its other end; every row is in the CSV.`);
      const fillRows = () => tbody.replaceChildren(...trs.slice(0, MEMBER_ROWS_SHOWN).map(rowEl));
      let sortKey = 'index', dir = 1;
      function sortBy(key) {
        if (key === sortKey) dir = -dir; else { sortKey = key; dir = 1; }
        const c = cols.find((x) => x[0] === key);
        /* numbers numerically, strings by locale; missing values last either way */
        const cmp = (a, b) => {
          const x = c[2](a.r), y = c[2](b.r);
          const xm = x === null || x === undefined || x === '', ym = y === null || y === undefined || y === '';
          if (xm || ym) return xm === ym ? a.r.index - b.r.index : (xm ? 1 : -1);
          const d = (typeof x === 'number' && typeof y === 'number') ? x - y : String(x).localeCompare(String(y), 'en', { numeric: true });
          return d * dir || a.r.index - b.r.index;
        };
        trs.sort(cmp);
        fillRows();
        for (const th of heads) th.setAttribute('aria-sort', th.dataset.col === key ? (dir > 0 ? 'ascending' : 'descending') : 'none');
      }
      fillRows();
      const openStatus = h('p', { id: 'member-open-status', class: 'small', 'aria-live': 'polite' });

      async function openMember(k, btn) {
        /* a member flown before from this page: open that job while the daemon still has it */
        let known = {};
        try { known = JSON.parse(localStorage.getItem(MEMBER_FLIGHTS_KEY) || '{}') || {}; } catch (e) { known = {}; }
        const key = id + '/' + k;
        if (known[key]) {
          const { res } = await apiJson('/jobs/' + known[key]);
          if (gen !== viewGen) return;
          if (res.ok) { location.hash = '#/jobs/' + known[key]; return; }
        }
        btn.disabled = true;
        openStatus.className = 'small muted';
        openStatus.textContent = `Member ${k}: fetching its job spec and submitting it as a flight…`;
        try {
          const { res: r1, body: spec } = await apiJson(`/jobs/${id}/members/${k}/spec`);
          if (gen !== viewGen) return;
          if (!r1.ok) throw new Error(problemText(spec, r1));
          /* the name says which member it is (a label: the flight is the member's own) */
          const row = rows.find((x) => x.index === k);
          spec.name = `${doc.name || 'campaign'} · member ${k}${row && row.name ? ' ' + row.name : ''}`;
          const { res: r2, body: job } = await apiJson('/processes/flight/execution', {
            method: 'POST',
            headers: { 'Content-Type': 'application/json', 'Prefer': 'respond-async', 'Accept': 'application/json' },
            body: JSON.stringify({ inputs: spec }),
          });
          if (gen !== viewGen) return;
          if (r2.status !== 201 || !job || !job.jobID) throw new Error(problemText(job, r2));
          rememberName(job.jobID, spec.name);
          known[key] = job.jobID;
          const ks = Object.keys(known);
          if (ks.length > 500) delete known[ks[0]];
          try { localStorage.setItem(MEMBER_FLIGHTS_KEY, JSON.stringify(known)); } catch (e) { /* a nicety */ }
          location.hash = '#/jobs/' + job.jobID;
        } catch (e) {
          openStatus.className = 'small error';
          openStatus.textContent = `Member ${k}: cannot fly it: ${e.message}`;
        } finally { btn.disabled = false; }
      }

      const figs = h('div', { class: 'figures', id: 'figures' });
      /* the histogram needs a structural margin in some member (the renderer refuses it else) */
      const hasMargin = rows.some((r) => typeof r.min_margin_flight === 'number' || minOf(r.min_margin) !== null);
      for (const [nm, label] of CAMPAIGN_FIGURES) {
        if (ASSESSED_CAMPAIGN_FIGURES.has(nm) && !hasMargin) continue;
        const img = h('img', { alt: `${label} (figure “${nm}”)`, 'data-figure': nm, width: '1200', height: '800' });
        const dl = h('button', { type: 'button', class: 'link small' }, 'PNG');
        dl.addEventListener('click', () => download(`/jobs/${id}/figures/${nm}.png`, `${nm}-${id.slice(0, 8)}.png`).catch((e) => toast(e.message)));
        const fig = h('figure', { id: 'fig-' + nm, 'aria-busy': 'true' }, img, h('figcaption', null, h('span', { class: 'title' }, label), dl));
        figs.append(fig);
        campaignFigure(img, `/jobs/${id}/figures/${nm}.png`, gen).finally(() => fig.setAttribute('aria-busy', 'false'));
      }
      /* the design loads (docs/campaign.md "Statistics"): per station the peak moment's
       * distribution and its 99.865 % design value with its basis, and the least margin's */
      const stats = Array.isArray(S.stations) ? S.stations : [];
      const dv = (b) => b && b.design && typeof b.design.value === 'number' ? b.design : null;
      const ci = (d) => d && d[d.basis] && Array.isArray(d[d.basis].ci95) ? ` (95 % ${num(d[d.basis].ci95[0], 4)}–${num(d[d.basis].ci95[1], 4)})` : '';
      const th = (t) => h('th', { class: 'num', scope: 'col' }, t);
      const design = stats.length ? h('table', { id: 'design-loads', class: 'stack' },
        h('caption', null, `Design loads at the output stations (${S.flown ?? '—'} flown members; quantiles type 7)`),
        h('thead', null, h('tr', null, th(`Station [${L}]`), th('n'), th(`Mean peak [${uM}]`), th(`SD [${uM}]`),
          th(`99.865 % design peak [${uM}]`), th('Basis'), th('Design min margin'))),
        h('tbody', null, stats.map((x) => {
          const d = dv(x.peak_moment), m = dv(x.min_margin);
          return h('tr', { 'data-station': x.station },
            h('td', { class: 'num', 'data-label': `Station [${L}]` }, num(x.station)),
            h('td', { class: 'num', 'data-label': 'n' }, x.peak_moment ? String(x.peak_moment.n) : '—'),
            h('td', { class: 'num', 'data-label': 'Mean peak' }, num(x.peak_moment && x.peak_moment.mean)),
            h('td', { class: 'num', 'data-label': 'SD' }, num(x.peak_moment && x.peak_moment.sd)),
            h('td', { class: 'num', 'data-label': '99.865 % design peak', 'data-value': d ? d.value : '' }, d ? num(d.value) + ci(d) : '—'),
            h('td', { 'data-label': 'Basis' }, d ? d.basis : '—'),
            h('td', { class: 'num', 'data-label': 'Design min margin', 'data-value': m ? m.value : '' }, m ? (m.value >= 0 ? '+' : '') + m.value.toFixed(3) + ` (${m.basis})` : '—'));
        }))) : null;
      const failedN = rows.filter((r) => r.status !== 'successful').length;
      results.replaceChildren(avail,
        h('div', { class: 'downloads' }, dlJson, dlCsv),
        h('p', { class: 'small muted', id: 'camp-counts' }, `${rows.length} members, ${rows.length - failedN} flown, ${failedN} failed; stations ${stations.map((s) => num(s)).join(', ')} ${L}` +
          (doc.timing ? `; ${num(doc.timing.cpu_ms_per_member, 3)} ms of core time per member` : '')),
        design ? h('div', { class: 'scroll' }, design) : null,
        h('h2', null, 'Members'), openStatus, h('div', { class: 'scroll' }, table), shownNote,
        h('h2', null, 'Figures'), figs);
      results.hidden = false;
    }

    (async () => {
      let errors = 0;
      while (gen === viewGen) {
        try {
          const { res, body } = await apiJson('/jobs/' + id);
          if (gen !== viewGen) return;
          if (res.status === 404) {
            main.replaceChildren(h('div', { class: 'sheet' }, h('div', { class: 'crumbs' }, h('a', { href: '#/' }, 'Jobs'), ' / campaign'),
              h('h1', null, 'No such job'), h('p', null, problemText(body, res))));
            return;
          }
          if (res.ok) {
            if (body.processID && body.processID !== 'campaign') { location.replace('#/jobs/' + id); return; }
            errors = 0;
            show(body);
          }
          if (info && !['accepted', 'running'].includes(info.status)) return;
        } catch (e) {
          if (++errors === 3) toast('cannot reach the daemon; still trying');
        }
        await sleep(document.hidden ? 5 * POLL_JOB_MS : POLL_JOB_MS);
      }
    })();
  }
  /* a figure fetched as a blob (the bearer token is sent), shown through an object URL */
  async function campaignFigure(img, path, gen) {
    try {
      const res = await api(path);
      if (!res.ok) {
        let b = null;
        try { b = await res.json(); } catch (e) { /* not JSON */ }
        img.alt += ': ' + problemText(b, res);
        img.dataset.error = '1';
        return;
      }
      const blob = await res.blob();
      if (gen !== viewGen) return;
      await new Promise((resolve) => { img.onload = img.onerror = () => resolve(); img.src = objectUrl(blob); });
      img.dataset.loaded = '1';
    } catch (e) { img.alt += ': ' + e.message; img.dataset.error = '1'; }
  }

  /* ---------------------------------------------------------------- router */
  let firstRoute = true;
  function route() {
    const gen = ++viewGen;
    for (const u of [...objectUrls]) revoke(u);
    const hash = location.hash || '#/';
    const m = /^#\/jobs\/([0-9a-fA-F-]{36})$/.exec(hash);
    const c = /^#\/campaigns\/([0-9a-fA-F-]{36})$/.exec(hash);
    if (m) viewJob(gen, m[1].toLowerCase());
    else if (c) viewCampaign(gen, c[1].toLowerCase());
    else if (hash === '#/new') viewNew(gen);
    else if (hash === '#/campaign/new') viewCampaignNew(gen);
    else viewList(gen);
    /* after a navigation the old view's focused control is gone: start from the new view
     * (not on the first load, where Tab should reach the skip link first) */
    if (!firstRoute) {
      window.scrollTo(0, 0);
      main.focus({ preventScroll: true });
    }
    firstRoute = false;
  }
  window.addEventListener('hashchange', route);
  window.addEventListener('unhandledrejection', (e) => {
    /* a bug: tell the user too (the console still shows it, and the tests count it) */
    toast('error: ' + (e.reason && e.reason.message ? e.reason.message : String(e.reason)));
  });
  updateTokenButton();
  route();
  pollHealth();
})();
