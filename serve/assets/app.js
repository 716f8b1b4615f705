// The swarmgrid dashboard: plain JS and SVG over the JSON API (docs/dashboard.md). It polls the
// server every two seconds; the server caches per store version, so polling costs the
// coordinator nothing.
'use strict';

const POLL_MS = 2000;
const SVG = 'http://www.w3.org/2000/svg';
const token = new URLSearchParams(location.search).get('token');

const state = {
  dbs: [],
  db: 0,
  overview: null,
  axes: [],        // [{column, values}] first field of every axis with more than one value
  x: null,
  y: null,
  pins: {},        // column -> value (as text)
  heatmap: null,
  heatmapKey: '',
  cell: null,      // {values: {col: v}, key}
  cellData: null,
  sort: {key: 'seed', dir: 1},
  job: null,
};

// ---- helpers -----------------------------------------------------------------------------

const $ = (id) => document.getElementById(id);

function el(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === 'class') e.className = v;
    else if (k === 'text') e.textContent = v;
    else if (k === 'style') Object.assign(e.style, v);  // CSSOM: the page's CSP forbids style attributes
    else if (k.startsWith('on')) e.addEventListener(k.slice(2), v);
    else if (v !== null && v !== undefined && v !== false) e.setAttribute(k, v);
  }
  for (const c of children) if (c !== null && c !== undefined) e.append(c);
  return e;
}

function svg(tag, attrs = {}, text) {
  const e = document.createElementNS(SVG, tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  return e;
}

async function api(path) {
  const headers = token ? {Authorization: 'Bearer ' + token} : {};
  const res = await fetch('/api/db/' + state.db + path, {headers, cache: 'no-store'});
  const body = await res.json().catch(() => ({error: res.statusText}));
  if (!res.ok) throw new Error(body.error || res.statusText);
  return body;
}

// Numbers as a person reads them: 4 significant digits, exponents for large and small ones.
function num(v, digits = 4) {
  if (v === null || v === undefined) return '–';
  if (typeof v !== 'number') return String(v);
  if (v === 0) return '0';
  const a = Math.abs(v);
  if (a >= 1e6 || a < 1e-3) {
    const [m, e] = v.toExponential(digits - 1).split('e');
    return m + 'e' + (e.startsWith('+') ? e.slice(1) : e);
  }
  return String(Number(v.toPrecision(digits)));
}

function pct(v) {
  return (100 * v).toFixed(1) + ' %';
}

function duration(s) {
  if (s === null || s === undefined || !isFinite(s) || s < 0) return '–';
  s = Math.round(s);
  if (s >= 86400) return Math.floor(s / 86400) + 'd ' + Math.floor((s % 86400) / 3600) + 'h';
  if (s >= 3600) return Math.floor(s / 3600) + 'h ' + String(Math.floor((s % 3600) / 60)).padStart(2, '0') + 'm';
  if (s >= 60) return Math.floor(s / 60) + 'm ' + String(s % 60).padStart(2, '0') + 's';
  return s + 's';
}

function utc(t) {
  if (!t) return '–';
  return new Date(t * 1000).toISOString().replace('T', ' ').slice(0, 19) + ' UTC';
}

// Round ticks (1, 2, 2.5, 5 × 10^k) over [lo, hi], about `target` of them.
function niceTicks(lo, hi, target) {
  const span = hi - lo;
  if (!(span > 0)) return [lo];
  const raw = span / target;
  const mag = Math.pow(10, Math.floor(Math.log10(raw)));
  let step = mag;
  for (const m of [1, 2, 2.5, 5, 10]) {
    if (m * mag >= raw) { step = m * mag; break; }
  }
  const out = [];
  for (let v = Math.ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) out.push(Number(v.toPrecision(12)));
  return out;
}

// The colour scale the server sends (viridis at ten stops, the figures' own), interpolated.
function colourAt(stops, t) {
  t = Math.min(1, Math.max(0, t));
  const x = t * (stops.length - 1);
  const i = Math.min(stops.length - 2, Math.floor(x));
  const f = x - i;
  const a = hexRgb(stops[i]), b = hexRgb(stops[i + 1]);
  const c = a.map((v, k) => Math.round(v + f * (b[k] - v)));
  return 'rgb(' + c.join(',') + ')';
}

function hexRgb(h) {
  return [1, 3, 5].map((i) => parseInt(h.slice(i, i + 2), 16));
}

function showBanner(text) {
  const b = $('banner');
  b.textContent = text;
  b.hidden = !text;
}

// ---- overview ----------------------------------------------------------------------------

function renderOverview(o) {
  $('search-name').textContent = o.name;
  const pill = $('state-pill');
  pill.textContent = o.state === 'idle' ? 'idle: no coordinator' : o.state;
  pill.className = 'pill ' + o.state;
  $('clock').textContent = 'updated ' + utc(o.updated_at);
  $('description').textContent = o.description || '';
  const c = o.counts;
  const total = Math.max(1, c.total);
  const bar = $('progress');
  bar.replaceChildren();
  for (const [k, label] of [['done', 'done'], ['failed', 'failed'], ['leased', 'running'], ['pending', 'pending']]) {
    if (c[k] > 0) {
      bar.append(el('span', {class: 'seg ' + k, style: {width: (100 * c[k] / total) + '%'}, title: c[k] + ' ' + label}));
    }
  }
  const tiles = [
    ['Done', c.done.toLocaleString('en-US'), 'of ' + c.total.toLocaleString('en-US') + ' (' + pct(c.done / total) + ')', 'done'],
    ['Failed', c.failed.toLocaleString('en-US'), c.failed ? 'see below' : 'none', c.failed ? 'failed' : ''],
    ['Running', c.leased.toLocaleString('en-US'), 'leased to workers', 'leased'],
    ['Pending', c.pending.toLocaleString('en-US'), 'waiting', 'pending'],
    ['Rate', o.rate > 0 ? num(o.rate, 3) : '–', 'jobs/s, last 5 min', ''],
    ['ETA', o.state === 'finished' ? 'finished' : duration(o.eta_seconds),
     o.state === 'finished' ? utc(o.finished_at) : o.state === 'idle' ? 'no activity' : 'at this rate', ''],
  ];
  $('tiles').replaceChildren(...tiles.map(([label, value, sub, cls]) =>
    el('div', {class: 'tile ' + cls, 'data-tile': label.toLowerCase()},
      el('div', {class: 'tile-label', text: label}),
      el('div', {class: 'tile-value', text: value}),
      el('div', {class: 'tile-sub', text: sub}))));

  const w = $('workers');
  w.replaceChildren(el('thead', {}, el('tr', {},
    ...['Worker', 'Host', 'Threads', 'Results', 'Last heartbeat'].map((h, i) => el('th', {class: i >= 2 ? 'num' : '', text: h})))));
  const wb = el('tbody');
  for (const k of o.workers) {
    const age = k.seconds_since_seen;
    const live = o.state !== 'finished' && age < 30 ? 'live' : age < 120 ? 'late' : 'gone';
    wb.append(el('tr', {},
      el('td', {}, el('span', {class: 'dot ' + live}), k.id),
      el('td', {text: k.host}),
      el('td', {class: 'num', text: k.threads}),
      el('td', {class: 'num', text: k.results.toLocaleString('en-US')}),
      el('td', {class: 'num', text: duration(age) + ' ago'})));
  }
  if (!o.workers.length) wb.append(el('tr', {}, el('td', {colspan: 5, class: 'muted', text: 'No worker has connected yet.'})));
  w.append(wb);
  $('workers-note').textContent = o.workers.length + (o.workers.length === 1 ? ' worker' : ' workers');

  const f = $('failed');
  f.replaceChildren(el('thead', {}, el('tr', {},
    el('th', {class: 'num', text: 'Job'}), el('th', {text: 'Key'}), el('th', {class: 'num', text: 'Attempts'}), el('th', {text: 'Error'}))));
  const fb = el('tbody');
  for (const j of o.failed.jobs) {
    fb.append(el('tr', {},
      el('td', {class: 'num', text: j.id}), el('td', {class: 'mono', text: j.key}),
      el('td', {class: 'num', text: j.attempts}), el('td', {class: 'error', text: j.error || ''})));
  }
  if (!o.failed.jobs.length) fb.append(el('tr', {}, el('td', {colspan: 4, class: 'muted', text: 'No job has failed.'})));
  f.append(fb);
  $('failed-note').textContent = o.failed.total > o.failed.jobs.length
    ? 'first ' + o.failed.jobs.length + ' of ' + o.failed.total : o.failed.total + ' failed';

  const p = $('provenance');
  p.replaceChildren(el('thead', {}, el('tr', {},
    ...['Run', 'Event', 'Started', 'Ended', 'Jobs added', 'Release', 'Host', 'Endpoint', 'Command'].map((h) => el('th', {text: h})))));
  const pb = el('tbody');
  for (const r of o.provenance) {
    pb.append(el('tr', {},
      el('td', {class: 'num', text: r.id}), el('td', {text: r.event}),
      el('td', {text: utc(r.started_at)}), el('td', {text: r.ended_at ? utc(r.ended_at) : 'not ended'}),
      el('td', {class: 'num', text: r.jobs_added.toLocaleString('en-US')}),
      el('td', {class: 'mono', text: r.release, title: r.compiler + ' ' + r.cxx_flags}),
      el('td', {text: r.host}), el('td', {class: 'mono', text: r.endpoint ?? '–'}),
      el('td', {class: 'mono small', text: r.command_line})));
  }
  p.append(pb);
  $('file-note').textContent = o.path + ' · sim_version ' + o.sim_version + ' · created ' + utc(o.created_at);
  $('spec').textContent = JSON.stringify(o.spec, null, 2);
}

// ---- heatmap controls -----------------------------------------------------------------------

function setAxes(o) {
  const axes = o.axes.map((a) => ({column: a.fields[0].column, values: a.fields[0].values, size: a.size}));
  const key = JSON.stringify(axes.map((a) => [a.column, a.values]));
  if (key === state.axesKey) return;
  state.axesKey = key;
  state.axes = axes;
  const many = axes.filter((a) => a.size > 1);
  const names = axes.map((a) => a.column);
  if (!names.includes(state.x)) state.x = (many[0] || axes[0] || {}).column || null;
  if (!names.includes(state.y) || state.y === state.x) {
    state.y = ((many[1] || axes.find((a) => a.column !== state.x)) || {}).column || null;
  }
  renderControls();
}

function renderControls() {
  const box = $('heatmap-controls');
  box.replaceChildren();
  if (state.axes.length < 2) return;
  const pick = (label, which) => {
    const s = el('select', {'aria-label': label, id: 'axis-' + which,
      onchange: (e) => { state[which] = e.target.value; if (state.x === state.y) state[which === 'x' ? 'y' : 'x'] = state.axes.find((a) => a.column !== state[which]).column; renderControls(); refreshHeatmap(); }});
    for (const a of state.axes) s.append(el('option', {value: a.column, selected: a.column === state[which] ? '' : null, text: a.column}));
    return el('label', {class: 'control'}, label + ' ', s);
  };
  box.append(pick('x', 'x'), pick('y', 'y'));
  for (const a of state.axes) {
    if (a.column === state.x || a.column === state.y || a.size <= 1) continue;
    if (!(a.column in state.pins)) state.pins[a.column] = String(a.values[0]);
    const s = el('select', {'aria-label': a.column, onchange: (e) => { state.pins[a.column] = e.target.value; refreshHeatmap(); }});
    for (const v of a.values) s.append(el('option', {value: String(v), selected: String(v) === state.pins[a.column] ? '' : null, text: String(v)}));
    box.append(el('label', {class: 'control pin'}, a.column + ' = ', s));
  }
}

function heatmapQuery() {
  const q = new URLSearchParams();
  if (state.x) q.set('x', state.x);
  if (state.y) q.set('y', state.y);
  for (const a of state.axes) {
    if (a.column !== state.x && a.column !== state.y && a.size > 1) q.append('fix', a.column + '=' + state.pins[a.column]);
  }
  return q.toString();
}

// ---- heatmap ---------------------------------------------------------------------------------

function drawHeatmap(h) {
  const box = $('heatmap');
  const nx = h.x.values.length, ny = h.y.values.length;
  const width = Math.max(420, Math.min(720, box.clientWidth || 640));
  const left = 58, bottom = 46, top = 12, barGap = 22, barW = 14, barLabels = 62;
  const plotMax = width - left - barGap - barW - barLabels;
  const cs = Math.max(6, Math.floor(Math.min(plotMax / nx, 560 / ny)));
  const pw = cs * nx, ph = cs * ny;
  const W = left + pw + barGap + barW + barLabels, H = top + ph + bottom;
  const root = svg('svg', {width: W, height: H, viewBox: `0 0 ${W} ${H}`, class: 'heatmap-svg', role: 'img',
    'aria-label': h.title});
  const [lo, hi] = h.ln_range;
  const cellX = (ix) => left + ix * cs, cellY = (iy) => top + (ny - 1 - iy) * cs;

  // Cells: grey where no result has landed yet.
  const byIndex = new Map(h.cells.map((c) => [c.ix + ',' + c.iy, c]));
  const g = svg('g', {class: 'cells'});
  for (let iy = 0; iy < ny; ++iy) {
    for (let ix = 0; ix < nx; ++ix) {
      const c = byIndex.get(ix + ',' + iy);
      const attrs = {x: cellX(ix), y: cellY(iy), width: cs, height: cs, 'data-ix': ix, 'data-iy': iy,
        'data-x': h.x.values[ix], 'data-y': h.y.values[iy]};
      if (c) {
        Object.assign(attrs, {class: 'cell filled', fill: c.ln_mean_cost === null ? '#b0b4bb' : colourAt(h.colours, (c.ln_mean_cost - lo) / (hi - lo)),
          'data-n': c.n, 'data-mean': c.mean_cost, 'data-sem': c.sem_cost === null ? '' : c.sem_cost,
          'data-ln': c.ln_mean_cost === null ? '' : c.ln_mean_cost});
      } else {
        Object.assign(attrs, {class: 'cell empty', fill: '#eceef1'});
      }
      g.append(svg('rect', attrs));
    }
  }
  root.append(g);
  root.append(svg('rect', {x: left - 0.5, y: top - 0.5, width: pw + 1, height: ph + 1, class: 'frame'}));

  // The diagonal vl2 = vr2 of the paper's figure, where both axes have the same values.
  if (h.diagonal && JSON.stringify(h.x.values) === JSON.stringify(h.y.values)) {
    root.append(svg('line', {x1: left, y1: top + ph, x2: left + pw, y2: top, class: 'diagonal'}));
  }
  // The paper's controller (vl2, vr2) = (−0.7, −1.0).
  let paperDrawn = false;
  if (h.diagonal) {
    const vx = h.x.column === 'vl2' ? -0.7 : -1.0, vy = h.y.column === 'vr2' ? -1.0 : -0.7;
    const ix = h.x.values.indexOf(vx), iy = h.y.values.indexOf(vy);
    if (ix >= 0 && iy >= 0) {
      paperDrawn = true;
      const cx = cellX(ix) + cs / 2, cy = cellY(iy) + cs / 2, r = cs * 0.22;
      root.append(svg('path', {d: `M${cx} ${cy - r}L${cx + r} ${cy}L${cx} ${cy + r}L${cx - r} ${cy}Z`, class: 'paper-mark'}));
    }
  }
  if (h.best) {
    root.append(svg('circle', {cx: cellX(h.best.ix) + cs / 2, cy: cellY(h.best.iy) + cs / 2, r: cs * 0.36, class: 'best-halo'}));
    root.append(svg('circle', {cx: cellX(h.best.ix) + cs / 2, cy: cellY(h.best.iy) + cs / 2, r: cs * 0.36, class: 'best-mark',
      'data-ix': h.best.ix, 'data-iy': h.best.iy}));
  }
  if (state.cell && state.cell.x === h.x.column && state.cell.y === h.y.column) {
    const ix = h.x.values.indexOf(state.cell.xv), iy = h.y.values.indexOf(state.cell.yv);
    if (ix >= 0 && iy >= 0) root.append(svg('rect', {x: cellX(ix) + 1, y: cellY(iy) + 1, width: cs - 2, height: cs - 2, class: 'selected'}));
  }

  // Axes: a label at every value when they fit, else at every 2nd, 5th, ...
  const every = (n, room) => [1, 2, 5, 10, 20, 50].find((k) => k * cs >= room) || Math.ceil(n / 10);
  const xe = every(nx, 30), ye = every(ny, 18);
  for (let ix = 0; ix < nx; ++ix) {
    const x = cellX(ix) + cs / 2;
    root.append(svg('line', {x1: x, y1: top + ph, x2: x, y2: top + ph + (ix % xe ? 3 : 5), class: 'tick'}));
    if (ix % xe === 0) root.append(svg('text', {x, y: top + ph + 17, class: 'tick-label', 'text-anchor': 'middle'}, String(h.x.values[ix])));
  }
  for (let iy = 0; iy < ny; ++iy) {
    const y = cellY(iy) + cs / 2;
    root.append(svg('line', {x1: left - (iy % ye ? 3 : 5), y1: y, x2: left, y2: y, class: 'tick'}));
    if (iy % ye === 0) root.append(svg('text', {x: left - 8, y: y + 4, class: 'tick-label', 'text-anchor': 'end'}, String(h.y.values[iy])));
  }
  root.append(svg('text', {x: left + pw / 2, y: H - 8, class: 'axis-label', 'text-anchor': 'middle'}, h.x.column));
  root.append(svg('text', {x: 14, y: top + ph / 2, class: 'axis-label', 'text-anchor': 'middle',
    transform: `rotate(-90 14 ${top + ph / 2})`}, h.y.column));

  // Colour bar with round ticks of ln(mean cost).
  const bx = left + pw + barGap;
  const defs = svg('defs');
  const grad = svg('linearGradient', {id: 'scale', x1: 0, y1: 1, x2: 0, y2: 0});
  h.colours.forEach((c, i) => grad.append(svg('stop', {offset: (i / (h.colours.length - 1)), 'stop-color': c})));
  defs.append(grad);
  root.append(defs);
  root.append(svg('rect', {x: bx, y: top, width: barW, height: ph, fill: h.cells.length ? 'url(#scale)' : '#eceef1', class: 'bar'}));
  if (h.cells.length) {
    for (const t of niceTicks(lo, hi, Math.max(3, Math.floor(ph / 60)))) {
      const y = top + ph - (t - lo) / (hi - lo) * ph;
      root.append(svg('line', {x1: bx + barW, y1: y, x2: bx + barW + 4, y2: y, class: 'tick'}));
      root.append(svg('text', {x: bx + barW + 7, y: y + 4, class: 'tick-label'}, String(t)));
    }
  }
  box.replaceChildren(root);

  // Hover and click: one listener for the grid.
  root.addEventListener('mousemove', (e) => hover(e, h));
  root.addEventListener('mouseleave', () => { $('tooltip').hidden = true; });
  root.addEventListener('click', (e) => {
    const r = e.target.closest('rect.cell');
    if (!r) return;
    selectCell(h, Number(r.dataset.ix), Number(r.dataset.iy));
  });

  const foot = $('heatmap-foot');
  foot.replaceChildren();
  const filled = h.cells.length, all = nx * ny;
  foot.append(el('span', {id: 'cells-filled', 'data-filled': filled, text: filled + ' of ' + all + ' cells with results · ' + h.results.toLocaleString('en-US') + ' results'}));
  if (h.best) {
    const b = byIndex.get(h.best.ix + ',' + h.best.iy);
    foot.append(el('span', {class: 'legend'}, el('span', {class: 'swatch ring'}),
      'best: ' + h.x.column + ' = ' + h.x.values[h.best.ix] + ', ' + h.y.column + ' = ' + h.y.values[h.best.iy] +
      ', ln(mean cost) ' + num(b.ln_mean_cost, 5)));
  }
  if (paperDrawn) foot.append(el('span', {class: 'legend'}, el('span', {class: 'swatch diamond'}), "paper's controller (−0.7, −1.0)"));
  if (h.diagonal) {
    foot.append(el('span', {class: 'legend'}, el('span', {class: 'swatch dash'}), 'vl2 = vr2'));
  }
  $('heatmap-title').textContent = h.title;
}

function hover(e, h) {
  const r = e.target.closest ? e.target.closest('rect.cell') : null;
  const tip = $('tooltip');
  if (!r) { tip.hidden = true; return; }
  const ix = Number(r.dataset.ix), iy = Number(r.dataset.iy);
  const c = h.cells.find((k) => k.ix === ix && k.iy === iy);
  tip.replaceChildren(
    el('div', {class: 'tip-head', text: h.x.column + ' = ' + h.x.values[ix] + ', ' + h.y.column + ' = ' + h.y.values[iy]}));
  if (c) {
    const rows = [['n', c.n], ['mean cost', num(c.mean_cost, 5)], ['sem', num(c.sem_cost, 3)],
      ['ln(mean cost)', num(c.ln_mean_cost, 5)], ['mean pc', num(c.mean_pc, 3)]];
    const t = el('table');
    for (const [k, v] of rows) t.append(el('tr', {}, el('th', {text: k}), el('td', {text: String(v)})));
    tip.append(t);
  } else {
    tip.append(el('div', {class: 'muted', text: 'no result yet'}));
  }
  tip.hidden = false;
  const pad = 14;
  let x = e.clientX + pad, y = e.clientY + pad;
  const w = tip.offsetWidth, hh = tip.offsetHeight;
  if (x + w > window.innerWidth - 8) x = e.clientX - w - pad;
  if (y + hh > window.innerHeight - 8) y = e.clientY - hh - pad;
  tip.style.left = x + 'px';
  tip.style.top = y + 'px';
}

// ---- cell view -------------------------------------------------------------------------------

function selectCell(h, ix, iy) {
  const values = {};
  values[h.x.column] = h.x.values[ix];
  values[h.y.column] = h.y.values[iy];
  for (const [k, v] of Object.entries(h.fixed)) values[k] = v;
  state.cell = {values, x: h.x.column, y: h.y.column, xv: h.x.values[ix], yv: h.y.values[iy]};
  state.job = null;
  $('job-view').hidden = true;
  drawHeatmap(h);
  refreshCell();
}

async function refreshCell() {
  if (!state.cell) return;
  const q = new URLSearchParams();
  for (const [k, v] of Object.entries(state.cell.values)) q.set(k, String(v));
  for (const a of state.axes) {
    if (!(a.column in state.cell.values) && a.size === 1) q.set(a.column, String(a.values[0]));
  }
  try {
    state.cellData = await api('/cell?' + q.toString());
    renderCell();
  } catch (err) {
    showBanner(err.message);
  }
}

const JOB_COLUMNS = [
  ['seed', 'Seed', (j) => j.seed, true],
  ['state', 'State', (j) => j.state, false],
  ['cost', 'Cost', (j) => j.cost, true],
  ['ln_cost', 'ln cost', (j) => (j.cost > 0 ? Math.log(j.cost) : null), true],
  ['d', 'd(T) cm', (j) => j.d, true],
  ['u', 'u(T)', (j) => j.u, true],
  ['pc', 'pc(T)', (j) => j.pc, true],
  ['wall_seconds', 'Wall s', (j) => j.wall_seconds, true],
  ['worker', 'Worker', (j) => j.worker, false],
];

function renderCell() {
  const d = state.cellData;
  $('cell-empty').hidden = true;
  $('cell-body').hidden = false;
  // The heatmap's axes first, then the pinned ones, in the spec's order.
  const order = [state.cell.x, state.cell.y, ...state.axes.map((a) => a.column)];
  const names = [...new Set(order.filter((k) => k in d.cell)), ...Object.keys(d.cell).filter((k) => !order.includes(k))];
  $('cell-title').textContent = 'Cell ' + names.map((k) => k + ' = ' + d.cell[k]).join(', ');
  const s = d.stats;
  const chips = s ? [['n', s.n], ['mean cost', num(s.mean_cost, 5)], ['sem', num(s.sem_cost, 3)],
    ['std', num(s.std_cost, 3)], ['min', num(s.min_cost, 4)], ['mean pc', num(s.mean_pc, 3)],
    ['ln(mean cost)', num(Math.log(s.mean_cost), 5)]] : [['n', 0]];
  $('cell-stats').replaceChildren(...chips.map(([k, v]) => el('span', {class: 'chip', 'data-stat': k},
    el('span', {class: 'chip-k', text: k}), el('span', {class: 'chip-v', text: String(v)}))));
  if (s) {
    const chip = $('cell-stats').querySelector('[data-stat="mean cost"]');
    chip.dataset.value = s.mean_cost;
  }
  const t = $('cell-jobs');
  const head = el('tr');
  for (const [key, label, , numeric] of JOB_COLUMNS) {
    const arrow = state.sort.key === key ? (state.sort.dir > 0 ? ' ▲' : ' ▼') : '';
    head.append(el('th', {class: (numeric ? 'num ' : '') + 'sort', 'data-key': key, text: label + arrow,
      onclick: () => { state.sort = {key, dir: state.sort.key === key ? -state.sort.dir : 1}; renderCell(); }}));
  }
  const col = JOB_COLUMNS.find((c) => c[0] === state.sort.key);
  const jobs = [...d.jobs].sort((a, b) => {
    const va = col[2](a), vb = col[2](b);
    if (va === vb) return a.seed - b.seed;
    if (va === null || va === undefined) return 1;
    if (vb === null || vb === undefined) return -1;
    return (va < vb ? -1 : 1) * state.sort.dir;
  });
  const body = el('tbody');
  for (const j of jobs) {
    const tr = el('tr', {class: 'job' + (state.job === j.id ? ' selected' : ''), 'data-job': j.id, 'data-cost': j.cost === undefined ? '' : j.cost,
      onclick: () => selectJob(j.id)});
    for (const [key, , get, numeric] of JOB_COLUMNS) {
      const v = get(j);
      let text = v === undefined || v === null ? '–' : v;
      if (numeric && typeof v === 'number' && key !== 'seed') text = num(v, key === 'cost' ? 5 : 4);
      const td = el('td', {class: (numeric ? 'num' : '') + (key === 'state' ? ' state ' + j.state : ''), text: String(text)});
      if (key === 'state' && j.error) td.title = j.error;
      tr.append(td);
    }
    body.append(tr);
  }
  t.replaceChildren(el('thead', {}, head), body);
}

async function selectJob(id) {
  state.job = id;
  renderCell();
  try {
    const j = await api('/job/' + id);
    $('job-view').hidden = false;
    $('job-title').textContent = 'Job ' + j.id + ' · seed ' + j.seed + (j.result ? ' · cost ' + num(j.result.cost, 6) : ' · ' + j.state);
    drawSeries(j);
    const T = j.scenario.duration;
    const times = [0, T / 4, T / 2, T].map((t) => Number((Math.round(t * 10) / 10).toFixed(1)));
    $('snapshot-times').value = [...new Set(times)].join(', ');
    $('snapshot').hidden = true;
    $('snapshot-status').textContent = '';
    state.jobData = j;
  } catch (err) {
    showBanner(err.message);
  }
}

function drawSeries(j) {
  const box = $('series');
  box.replaceChildren();
  const s = j.series;
  if (!s.t.length) {
    box.append(el('p', {class: 'muted', text: j.series_every > 0 ? 'No series stored for this job yet.' :
      'This search stores no time series (its spec sets no series_every); final values: d = ' +
      (j.result ? num(j.result.d) + ' cm, u = ' + num(j.result.u) + ', pc = ' + num(j.result.pc) : '–') + '.'}));
    return;
  }
  const w = Math.max(140, Math.floor(((box.clientWidth || 480) - 16) / 3));
  for (const [key, label, fixed] of [['pc', 'pc(t)', [0, 1]], ['u', 'u(t)', null], ['d', 'd(t), cm', null]]) {
    box.append(lineChart(s.t, s[key], label, fixed, w));
  }
}

function lineChart(ts, vs, label, fixed, W) {
  const H = 130, l = 40, r = 8, t = 18, b = 22;
  const root = svg('svg', {width: W, height: H, viewBox: `0 0 ${W} ${H}`, class: 'chart'});
  const t0 = ts[0], t1 = ts[ts.length - 1] || 1;
  let lo = fixed ? fixed[0] : Math.min(...vs), hi = fixed ? fixed[1] : Math.max(...vs);
  if (!(hi > lo)) hi = lo + 1;
  const X = (v) => l + (v - t0) / (t1 - t0 || 1) * (W - l - r);
  const Y = (v) => t + (1 - (v - lo) / (hi - lo)) * (H - t - b);
  root.append(svg('text', {x: l, y: 12, class: 'chart-title'}, label));
  for (const v of niceTicks(lo, hi, 3)) {
    root.append(svg('line', {x1: l, x2: W - r, y1: Y(v), y2: Y(v), class: 'grid'}));
    root.append(svg('text', {x: l - 4, y: Y(v) + 3, class: 'tick-label small', 'text-anchor': 'end'},
      Math.abs(v) < 1e5 ? String(v) : num(v, 3)));
  }
  for (const v of niceTicks(t0, t1, 3)) {
    root.append(svg('text', {x: X(v), y: H - 6, class: 'tick-label small', 'text-anchor': 'middle'}, String(v)));
  }
  const d = ts.map((tv, i) => (i ? 'L' : 'M') + X(tv).toFixed(1) + ' ' + Y(vs[i]).toFixed(1)).join('');
  root.append(svg('path', {d, class: 'line'}));
  return root;
}

$('snapshot-form').addEventListener('submit', (e) => {
  e.preventDefault();
  if (state.job === null) return;
  const at = $('snapshot-times').value.split(/[\s,]+/).filter(Boolean).join(',');
  const q = new URLSearchParams({at, size: '200'});
  if (token) q.set('token', token);
  const img = $('snapshot');
  const status = $('snapshot-status');
  status.textContent = 'simulating and drawing…';
  img.onload = () => { status.textContent = 'job ' + state.job + ', simulated again from its scenario and seed'; img.hidden = false; };
  img.onerror = async () => {
    img.hidden = true;
    const res = await fetch(img.src).catch(() => null);
    const body = res ? await res.json().catch(() => ({})) : {};
    status.textContent = body.error || 'the snapshot could not be drawn.';
  };
  img.src = '/api/db/' + state.db + '/job/' + state.job + '/snapshot.png?' + q.toString();
});

// ---- polling ---------------------------------------------------------------------------------

async function refreshHeatmap() {
  if (state.axes.length < 2) {
    $('heatmap').replaceChildren(el('p', {class: 'muted', text: 'This search has fewer than two axes: there is no grid to draw.'}));
    return;
  }
  try {
    const query = heatmapQuery();
    const h = await api('/heatmap?' + query);
    const key = query + '|' + h.version;
    if (key !== state.heatmapKey) {
      const resultsChanged = state.heatmap && state.heatmap.version !== h.version;
      state.heatmap = h;
      state.heatmapKey = key;
      drawHeatmap(h);
      if (resultsChanged && state.cell) refreshCell();
    }
    showBanner('');
  } catch (err) {
    showBanner(err.message);
  }
}

// A method search (a spec with a space and a method): its candidates as `query best` gives
// them, and the best ln(mean cost) found by each generation.
async function refreshMethod(o) {
  const panel = $('method-panel');
  panel.hidden = !o.spec.method;
  $('grid-row').hidden = !!o.spec.method;  // a method search has a space, not a grid
  if (!o.spec.method) return;
  const rows = await api('/best');
  const answer = rows.find((r) => r.strategy_best);
  $('method-note').textContent = o.spec.method.name + ' · budget ' + o.spec.method.budget.toLocaleString('en-US') +
    ' simulations · ' + rows.length + ' candidates with results' + (answer ? ' · answer #' + answer.candidate : '');
  const space = (o.spec.space || []).map((f) => f.field.replace('controller.', ''));
  const t = $('candidates');
  const cols = ['candidate', 'generation', ...space, 'n', 'ln_mean_cost', 'sem_cost'];
  t.replaceChildren(el('thead', {}, el('tr', {}, ...cols.map((c) => el('th', {class: 'num', text: c.replaceAll('_', ' ')})))));
  const body = el('tbody');
  // The 50 lowest means, and the strategy's answer first when it is not among them (a
  // CMA-ES incumbent with hundreds of seeds can rank below lucky candidates with few).
  const shown = rows.slice(0, 50);
  if (answer && !shown.includes(answer)) shown.unshift(answer);
  for (const r of shown) {
    const tr = el('tr', {class: r.strategy_best ? 'answer' : '', 'data-candidate': r.candidate});
    for (const c of cols) tr.append(el('td', {class: 'num', text: typeof r[c] === 'number' && c !== 'candidate' && c !== 'generation' && c !== 'n' ? num(r[c], c === 'sem_cost' ? 3 : 5) : String(r[c] ?? '–')}));
    body.append(tr);
  }
  t.append(body);
  // Best so far by generation.
  const byGen = new Map();
  for (const r of rows) {
    if (r.generation === null || r.ln_mean_cost === null) continue;
    byGen.set(r.generation, Math.min(byGen.get(r.generation) ?? Infinity, r.ln_mean_cost));
  }
  const gens = [...byGen.keys()].sort((a, b) => a - b);
  let best = Infinity;
  const bests = gens.map((g) => (best = Math.min(best, byGen.get(g))));
  const box = $('convergence');
  box.replaceChildren();
  if (gens.length) box.append(lineChart(gens, bests, 'best ln(mean cost) by generation', null, 420));
  await refreshStrategy();
}

// The strategy's stored state after each completed batch, newest first: the latest
// STRATEGY_ROWS steps (the API gives the total, so a second request fetches the tail).
const STRATEGY_ROWS = 50;

function vectorText(v) {
  return v && v.length ? v.map((x) => num(x, 3)).join(', ') : '–';
}

function survivorsText(race) {
  if (!race) return '–';
  const shown = race.survivors.slice(0, 5).map((s) => '#' + s.id).join(' ');
  return race.alive + ' of ' + race.candidates + (shown ? ': ' + shown + (race.alive > 5 ? ' …' : '') : '');
}

async function refreshStrategy() {
  let page = await api('/strategy?limit=' + STRATEGY_ROWS);
  if (page.total > STRATEGY_ROWS) page = await api('/strategy?from=' + (page.total - STRATEGY_ROWS) + '&limit=' + STRATEGY_ROWS);
  const space = page.space.map((f) => f.column).join(', ');
  $('strategy-note').textContent = page.total + ' steps' + (page.total > page.steps.length ? ', the latest ' + page.steps.length + ' shown' : '') +
    ' · vectors over (' + space + ')';
  const cmaes = page.method === 'cmaes';
  const cols = ['step', 'generation', 'phase', 'simulations', 'best'];
  if (cmaes) cols.push('σ', 'mean', 'sd', 'cov. diagonal', 'eigenvalues');
  if (page.method !== 'random') cols.push('survivors');
  const t = $('strategy-states');
  t.replaceChildren(el('thead', {}, el('tr', {}, ...cols.map((c) => el('th', {text: c})))));
  const body = el('tbody');
  for (const r of [...page.steps].reverse()) {
    const s = r.state;
    const cells = [
      el('td', {class: 'num', text: String(r.step)}),
      el('td', {class: 'num', text: String(s.generation)}),
      el('td', {text: s.phase + (r.finished ? ' (finished)' : '')}),
      el('td', {class: 'num', text: r.simulations_used.toLocaleString('en-US')}),
      el('td', {class: 'num', text: r.best_candidate === null ? '–' : '#' + r.best_candidate}),
    ];
    if (cmaes) {
      cells.push(el('td', {class: 'num', text: num(s.sigma, 4)}),
        el('td', {class: 'vec', text: vectorText(s.mean)}),
        el('td', {class: 'vec', text: vectorText(s.sd)}),
        el('td', {class: 'vec', text: vectorText(s.covariance_diagonal)}),
        el('td', {class: 'vec', text: vectorText(s.eigenvalues)}));
    }
    if (page.method !== 'random') cells.push(el('td', {class: 'mono', text: survivorsText(s.race)}));
    body.append(el('tr', {'data-step': r.step}, ...cells));
  }
  t.append(body);
}

async function tick() {
  try {
    const o = await api('/overview');
    state.overview = o;
    renderOverview(o);
    setAxes(o);
    await refreshMethod(o);
    await refreshHeatmap();
  } catch (err) {
    showBanner('Cannot reach the server: ' + err.message);
  }
}

async function poll() {
  await tick();
  setTimeout(poll, POLL_MS);
}

async function start() {
  const headers = token ? {Authorization: 'Bearer ' + token} : {};
  try {
    const res = await fetch('/api/dbs', {headers});
    const body = await res.json();
    if (!res.ok) throw new Error(body.error);
    state.dbs = body;
  } catch (err) {
    showBanner('Cannot reach the server: ' + err.message);
    setTimeout(start, POLL_MS);
    return;
  }
  const sel = $('db-select');
  for (const d of state.dbs) sel.append(el('option', {value: d.id, text: d.name + ' — ' + d.path}));
  sel.hidden = state.dbs.length < 2;
  sel.addEventListener('change', () => {
    state.db = Number(sel.value);
    Object.assign(state, {axesKey: '', x: null, y: null, pins: {}, heatmap: null, heatmapKey: '', cell: null, job: null});
    $('cell-body').hidden = true;
    $('cell-empty').hidden = false;
    tick();
  });
  window.addEventListener('resize', () => { if (state.heatmap) drawHeatmap(state.heatmap); });
  poll();
}

start();
