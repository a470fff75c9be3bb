// brdfkit explore: the page's logic. Every value shown is asked of the server (the library's
// models through its batch path); this file builds the controls, keeps the state, sends the
// requests and draws what comes back.
'use strict';

const $ = (id) => document.getElementById(id);
const PALETTE = ['#f0a030', '#4fa3ff', '#5ed17a', '#ff6b8b', '#c792ea', '#4dd0c8', '#e8e35a', '#ff8a50', '#9aa8ff', '#b0b8c8'];

const S = {
  info: null, models: null, materials: [], byId: {},
  shown: [], solo: null, active: null, edits: {}, colors: {},
  views: {}, errors: {}, albedo: {}, albedoTimer: null, renderJob: null,
  theta_i: 45, phi_i: 0, theta_d: 45, theta_h: 0, phi_d: 90, log: false, exposure: 0,
  probe: [30, 180],
  session: Math.random().toString(36).slice(2) + Date.now().toString(36),
  dirty: false, dirtyAlbedo: false, inflight: false, pendingStart: null,
  latencies: [], timings: [], frames: 0, renderPasses: 0, renderSeq: 0, renderTimer: null, jsonTimer: null,
};
window.__explore = S;

// ---------------------------------------------------------------------------------------------
// Helpers

async function getJSON(url) {
  const r = await fetch(url);
  if (!r.ok) throw new Error(`${url}: ${r.status}`);
  return r.json();
}

function postJSON(url, body) {
  return fetch(url, { method: 'POST', headers: { 'content-type': 'application/json' }, body: JSON.stringify(body) });
}

function el(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === 'class') e.className = v;
    else if (k.startsWith('on')) e.addEventListener(k.slice(2), v);
    else if (v !== undefined && v !== null && v !== false) e.setAttribute(k, v === true ? '' : v);
  }
  for (const c of children) if (c != null) e.append(c);
  return e;
}

const clone = (v) => JSON.parse(JSON.stringify(v));
const round = (v) => (Number.isFinite(v) ? Number(v.toPrecision(4)) : v);

function getAt(obj, path) {
  let o = obj;
  for (const k of path) { if (o == null) return undefined; o = o[k]; }
  return o;
}
function setAt(obj, path, value) {
  let o = obj;
  for (const k of path.slice(0, -1)) o = o[k];
  const last = path[path.length - 1];
  if (value === undefined) delete o[last]; else o[last] = value;
}

const toSrgb = (x) => { x = Math.min(1, Math.max(0, x)); return x <= 0.0031308 ? 12.92 * x : 1.055 * Math.pow(x, 1 / 2.4) - 0.055; };
const toLinear = (x) => (x <= 0.04045 ? x / 12.92 : Math.pow((x + 0.055) / 1.055, 2.4));
const hexOf = (rgb) => '#' + rgb.map((c) => Math.round(toSrgb(c) * 255).toString(16).padStart(2, '0')).join('');
const rgbOfHex = (h) => [1, 3, 5].map((i) => toLinear(parseInt(h.slice(i, i + 2), 16) / 255));
const colorOf = (id) => S.colors[id] || '#ffffff';
const glColor = (hex) => [1, 3, 5].map((i) => parseInt(hex.slice(i, i + 2), 16) / 255);

function entry(id) { return S.byId[id]; }
function materialOf(id) { return S.edits[id] !== undefined ? S.edits[id] : entry(id).material; }
function visibleIds() {
  if (S.solo) return [S.solo];
  return S.shown.filter((id) => S.byId[id]);
}
function focusId() { return S.solo || S.active; }

// ---------------------------------------------------------------------------------------------
// Updating: one /api/views request per visible material, coalesced so that the latest state
// is always drawn and at most one round is in flight.

function requestUpdate(ev, { material = false } = {}) {
  S.dirty = true;
  if (material) S.dirtyAlbedo = true;
  if (S.pendingStart === null) S.pendingStart = ev && ev.timeStamp ? ev.timeStamp : performance.now();
  if (material) scheduleRender();
  if (!S.inflight) runUpdates();
}

async function runUpdates() {
  S.inflight = true;
  try {
    while (S.dirty) {
      S.dirty = false;
      const t0 = S.pendingStart;
      S.pendingStart = null;
      S.dirtyAlbedo = false;
      const ids = visibleIds();
      const tf = performance.now();
      await Promise.all(ids.map((id) => fetchViews(id)));
      const tr = performance.now();
      const draw = await drawFrame();
      const dt = performance.now() - t0;
      const ms = ids.map((id) => (S.views[id] ? S.views[id].compute_ms : 0));
      // From the input event: waiting for the previous round, the requests (the server's
      // computation included), the drawing.
      S.timings.push({ total: dt, queued: tf - t0, fetch: tr - tf, server: Math.max(0, ...ms), draw, parts: S.drawParts });
      S.latencies.push(dt);
      S.frames++;
      $('status').textContent = `${S.materials.length} materials · ${ids.length} shown · server ${Math.max(0, ...ms).toFixed(1)} ms · redraw ${dt.toFixed(0)} ms`;
    }
  } finally {
    S.inflight = false;
  }
}

function body(id) {
  return { material: materialOf(id), origin: id };
}

async function fetchViews(id) {
  const m = materialOf(id);
  const key = JSON.stringify(m);
  const req = {
    ...body(id),
    theta_i_deg: S.theta_i, phi_i_deg: S.phi_i, theta_h_deg: S.theta_h, theta_d_deg: S.theta_d, phi_d_deg: S.phi_d,
    lobe_n_theta: 36, lobe_n_phi: 72, curve_n: 180, slice_size: 64, sphere_size: 160, exposure: S.exposure,
    probe: S.probe,
  };
  // rho(theta_o) depends only on the material: asked for (in parallel with the views) when the
  // material changed, first as a quick estimate (256 samples an angle), then, once the edits
  // pause, as the library's rho_hd.
  const albedo = !S.albedo[id] || S.albedo[id].key !== key ? fetchAlbedo(id, key, 256) : null;
  try {
    const r = await postJSON('/api/views', req);
    const j = await r.json();
    if (!r.ok) {
      S.errors[id] = j.error || `error ${r.status}`;
      return;
    }
    delete S.errors[id];
    S.views[id] = j;
  } catch (e) {
    S.errors[id] = String(e);
  }
  if (albedo) await albedo;
}

async function fetchAlbedo(id, key, samples) {
  try {
    const r = await postJSON('/api/albedo', { ...body(id), steps: 24, samples: samples || undefined });
    if (!r.ok) { await r.text(); return; }
    const data = await r.json();
    if (JSON.stringify(materialOf(id)) !== key) return;
    S.albedo[id] = { key, data, preview: !!samples };
    if (samples) scheduleFullAlbedo();
  } catch (e) { /* the views report errors */ }
}

function scheduleFullAlbedo() {
  clearTimeout(S.albedoTimer);
  S.albedoTimer = setTimeout(async () => {
    const ids = visibleIds().filter((id) => S.albedo[id] && S.albedo[id].preview);
    await Promise.all(ids.map((id) => fetchAlbedo(id, S.albedo[id].key, null)));
    if (ids.length) requestAnimationFrame(drawAll);
  }, 400);
}

// Draw in the next animation frame; resolves with the milliseconds the drawing took.
function drawFrame() {
  return new Promise((resolve) => requestAnimationFrame(() => {
    const t = performance.now();
    drawAll();
    Lobe.finish();
    resolve(performance.now() - t);
  }));
}

// ---------------------------------------------------------------------------------------------
// Drawing every view from the last responses

function lobeScale(ids) {
  let vmax = 0;
  for (const id of ids) if (S.views[id]) vmax = Math.max(vmax, S.views[id].lobe.max);
  if (!(vmax > 0)) return () => 0;
  if (!S.log) return (v) => v / vmax;
  return (v) => (v > 0 ? Math.max(0, 1 + Math.log10(v / vmax) / 3) : 0);
}

function drawAll() {
  const ids = visibleIds().filter((id) => S.views[id]);
  const fid = focusId();
  const series = (fn) => ids.map((id) => ({ color: colorOf(id), active: id === fid, ...fn(S.views[id], id) }));
  const wi = [Math.sin(S.theta_i * Math.PI / 180) * Math.cos(S.phi_i * Math.PI / 180), Math.sin(S.theta_i * Math.PI / 180) * Math.sin(S.phi_i * Math.PI / 180), Math.cos(S.theta_i * Math.PI / 180)];

  const parts = {};
  let tp = performance.now();
  const lap = (k) => { const t = performance.now(); parts[k] = t - tp; tp = t; };
  // 3D lobe
  const sc = lobeScale(ids);
  Lobe.setData(ids.map((id) => ({ ...S.views[id].lobe, color: glColor(colorOf(id)) })), sc, wi);
  Lobe.draw();
  const notes = [];
  for (const id of ids) if (S.views[id].delta_only) notes.push(`${entry(id).name}: delta lobes only (f is zero except in the specular directions)`);
  for (const id of visibleIds()) if (S.errors[id]) notes.push(`${entry(id).name}: ${S.errors[id]}`);
  $('lobe-note').textContent = notes.join('\n');
  Lobe.finish();
  lap('lobe');

  // Polar plots
  const anyBelow = ids.some((id) => S.views[id].transmits);
  Plots.polar($('polar-in'), series((v) => ({ values: v.curves.in_plane, below: v.curves.in_plane_below })), {
    log: S.log, full: anyBelow,
    marks: [{ deg: S.theta_i, color: '#ffd84d', label: 'ωi' }, { deg: -S.theta_i, color: '#e08a3a', label: 'r' }],
  });
  Plots.polar($('polar-across'), series((v) => ({ values: v.curves.across })), {
    log: S.log, marks: [{ deg: 0, color: '#e08a3a', label: 'r' }],
  });
  lap('polar');

  // Curves
  const n = 180;
  const xs90 = Array.from({ length: n + 1 }, (_, k) => 90 * k / n);
  const xs180 = Array.from({ length: n + 1 }, (_, k) => -90 + 180 * k / n);
  Plots.xy($('plot-theta-h'), series((v) => ({ xs: xs90, ys: v.curves.theta_h })), { xmin: 0, xmax: 90, xticks: [0, 30, 60, 90], xlabel: `θh (θd ${S.theta_d}°, φd ${S.phi_d}°)`, log: S.log });
  Plots.xy($('plot-theta-d'), series((v) => ({ xs: xs90, ys: v.curves.theta_d })), { xmin: 0, xmax: 90, xticks: [0, 30, 60, 90], xlabel: `θd (θh ${S.theta_h}°, φd ${S.phi_d}°)`, log: S.log });
  Plots.xy($('plot-theta-v'), series((v) => ({ xs: xs180, ys: v.curves.in_plane })), { xmin: -90, xmax: 90, xticks: [-90, -45, 0, 45, 90], xlabel: `θv (θi ${S.theta_i}°)`, log: S.log });
  lap('curves');

  // Albedo: luminance of rho per material.
  const alb = ids.filter((id) => S.albedo[id]).map((id) => {
    const a = S.albedo[id].data;
    return { color: colorOf(id), active: id === fid, xs: a.theta_deg, ys: a.rgb.map((c) => 0.212671 * c[0] + 0.715160 * c[1] + 0.072169 * c[2]) };
  });
  const preview = ids.some((id) => S.albedo[id] && S.albedo[id].preview);
  Plots.xy($('albedo'), alb, { xmin: 0, xmax: 90, xticks: [0, 30, 60, 90], xlabel: 'θo', ylabel: preview ? 'ρ (estimate, 256 samples)' : 'ρ', log: false });
  lap('albedo');

  // Single-material views: the focused material.
  const v = S.views[fid];
  if (v && ids.includes(fid)) {
    Plots.slice($('slice'), v.slice.size, v.slice.rgb, v.slice.max, S.log);
    lap('slice');
    Plots.rgbImage($('sphere-point'), v.sphere.size, atob(v.sphere.rgb_base64));
    lap('sphere');
    const out = $('probe-value');
    if (v.probe) {
      const f = v.probe.f;
      out.textContent = `f = ${f.map((x) => x.toPrecision(7)).join('  ')}`;
      out.dataset.f = JSON.stringify(f);
      out.dataset.wo = JSON.stringify(v.probe.wo);
      out.dataset.wi = JSON.stringify(v.probe.wi);
      out.dataset.material = JSON.stringify(materialOf(fid));
    }
  }
  S.drawParts = parts;
}

// ---------------------------------------------------------------------------------------------
// The path-traced sphere: a progressive render on the server, superseded by the next one.

// A material change stops the running render at once (so that it does not compete with the
// views for the server's cores) and starts the next one once the edits pause.
function scheduleRender() {
  clearTimeout(S.renderTimer);
  if (S.renderJob) {
    fetch(`/api/render/${S.renderJob}`, { method: 'DELETE' }).catch(() => {});
    S.renderJob = null;
    S.renderSeq++;
  }
  S.renderTimer = setTimeout(startRender, 150);
}

async function startRender() {
  const my = ++S.renderSeq;
  const id = focusId();
  if (!id) return;
  const status = $('env-status');
  let r;
  try {
    r = await postJSON('/api/render', { ...body(id), size: 160, passes: 24, spp: 2, session: S.session, exposure: S.exposure });
  } catch (e) { status.textContent = String(e); return; }
  const j = await r.json();
  if (!r.ok) { status.textContent = j.error; return; }
  if (my !== S.renderSeq) return;
  S.renderJob = j.job;
  let after = 0;
  const canvas = $('sphere-env');
  while (my === S.renderSeq) {
    let g;
    try { g = await fetch(`/api/render/${j.job}?after=${after}`); } catch (e) { status.textContent = String(e); return; }
    if (my !== S.renderSeq) return;
    const state = g.headers.get('x-render-state');
    if (g.ok && (g.headers.get('content-type') || '').startsWith('image/png')) {
      const bmp = await createImageBitmap(await g.blob());
      if (my !== S.renderSeq) return;
      canvas.getContext('2d').drawImage(bmp, 0, 0, canvas.width, canvas.height);
      after = Number(g.headers.get('x-render-pass'));
      S.renderPasses++;
      status.textContent = `pass ${after}/${j.passes}, ${g.headers.get('x-render-spp')} spp`;
    } else {
      await g.text();
    }
    if (state !== 'running') break;
  }
  if (my === S.renderSeq) S.renderJob = null;
}

// ---------------------------------------------------------------------------------------------
// The material list

function assignColors() {
  let k = 0;
  for (const id of S.shown) if (!S.colors[id]) S.colors[id] = PALETTE[(k = Object.keys(S.colors).length) % PALETTE.length];
  void k;
}

function renderList() {
  const list = $('material-list');
  const filter = $('filter').value.trim().toLowerCase();
  list.innerHTML = '';
  const groups = { 'command-line': 'Command line', fitted: 'Fitted', data: 'Data (--data)', gallery: 'Built-in gallery' };
  for (const [g, title] of Object.entries(groups)) {
    const items = S.materials.filter((m) => m.group === g && (!filter || m.name.toLowerCase().includes(filter) || m.id.toLowerCase().includes(filter)));
    if (!items.length) continue;
    list.append(el('div', { class: 'group' }, title));
    for (const m of items) {
      const shown = S.shown.includes(m.id);
      const row = el('div', { class: 'mat' + (m.id === S.active ? ' active' : ''), 'data-id': m.id, title: m.problem || m.source });
      const cb = el('input', { type: 'checkbox', 'aria-label': 'show ' + m.name });
      cb.checked = shown;
      cb.addEventListener('change', (ev) => { toggleShown(m.id, cb.checked); requestUpdate(ev); ev.stopPropagation(); });
      cb.addEventListener('click', (ev) => ev.stopPropagation());
      const sw = el('span', { class: 'swatch' });
      sw.style.background = shown ? colorOf(m.id) : 'transparent';
      sw.style.border = '1px solid ' + (shown ? colorOf(m.id) : '#555');
      const solo = el('button', { class: 'solo' + (S.solo === m.id ? ' on' : ''), title: 'solo: show only this material' }, 'S');
      solo.addEventListener('click', (ev) => {
        ev.stopPropagation();
        if (S.solo === m.id) S.solo = null; else { S.solo = m.id; toggleShown(m.id, true); setActive(m.id, ev); return; }
        renderList(); requestUpdate(ev, { material: true });
      });
      row.append(cb, sw, el('span', { class: 'name' + (m.problem ? ' problem' : '') }, m.name + (S.edits[m.id] !== undefined ? ' *' : '')), solo);
      row.addEventListener('click', (ev) => setActive(m.id, ev));
      list.append(row);
    }
  }
}

function toggleShown(id, on) {
  if (on && !S.shown.includes(id)) S.shown.push(id);
  if (!on) S.shown = S.shown.filter((x) => x !== id);
  assignColors();
  renderList();
}

function setActive(id, ev) {
  S.active = id;
  if (S.solo) S.solo = id;
  toggleShown(id, true);
  renderPanel();
  showJson();
  $('json-error').textContent = '';
  requestUpdate(ev, { material: true });
}

// ---------------------------------------------------------------------------------------------
// The parameter panel, built from GET /api/models (the catalogue's parameters and ranges)

function modelInfo(name) { return S.models.models.find((m) => m.name === name); }

function commit(ev, structural) {
  const id = S.active;
  const root = S.edits[id];
  showJson();
  $('json-error').textContent = '';
  if (structural) renderPanel();
  renderListLater();
  requestUpdate(ev, { material: true });
  void root;
}

let listTimer = null;
function renderListLater() { clearTimeout(listTimer); listTimer = setTimeout(renderList, 300); }

// The editable copy of the active material.
function editRoot() {
  const id = S.active;
  if (S.edits[id] === undefined) S.edits[id] = clone(entry(id).material);
  return S.edits[id];
}

function renderPanel() {
  const c = $('params');
  c.innerHTML = '';
  const e = entry(S.active);
  $('active-name').textContent = e ? '— ' + e.name : '';
  if (!e) return;
  materialSection(c, []);
}

function row(label, ...controls) {
  return el('div', { class: 'row' }, el('label', { title: label }, label), ...controls);
}

function selectControl(label, options, value, onchange, path) {
  const s = el('select', { 'data-path': path });
  for (const o of options) {
    const [v, text] = Array.isArray(o) ? o : [o, o];
    const opt = el('option', { value: v }, text);
    if (v === value) opt.selected = true;
    s.append(opt);
  }
  s.addEventListener('change', (ev) => onchange(s.value, ev));
  return row(label, s);
}

// A slider for a number in [lo, hi] (log-scaled if asked), with a number box.
function numberControl(label, path, value, f) {
  const lo = f.ui_min, hi = Math.max(f.ui_max, value || 0), log = f.log && lo > 0;
  const toPos = (v) => (log ? 1000 * Math.log(Math.max(v, lo) / lo) / Math.log(hi / lo) : 1000 * (v - lo) / (hi - lo));
  const fromPos = (p) => (log ? lo * Math.pow(hi / lo, p / 1000) : lo + (hi - lo) * p / 1000);
  const key = path.join('.');
  const slider = el('input', { type: 'range', min: 0, max: 1000, step: 1, 'data-path': key });
  slider.value = toPos(value);
  const box = el('input', { type: 'number', class: 'num', step: 'any', min: f.min, max: f.max, 'data-path-box': key });
  box.value = round(value);
  slider.addEventListener('input', (ev) => {
    const v = round(fromPos(Number(slider.value)));
    box.value = v;
    setAt(editRoot(), path, v);
    commit(ev, false);
  });
  box.addEventListener('change', (ev) => {
    const v = Number(box.value);
    setAt(editRoot(), path, v);
    slider.value = toPos(v);
    commit(ev, false);
  });
  return row(label, slider, box);
}

function colorControl(label, path, f) {
  let v = getAt(editRootView(), path);
  if (v === undefined && f.default !== undefined) v = f.default;
  const arr = Array.isArray(v) ? v.slice() : [v ?? 0, v ?? 0, v ?? 0];
  let level = Math.max(...arr);
  let base = level > 0 ? arr.map((c) => c / level) : [1, 1, 1];
  const key = path.join('.');
  const picker = el('input', { type: 'color', 'data-path-color': key });
  picker.value = hexOf(base);
  const hi = Math.max(f.ui_max, level);
  const slider = el('input', { type: 'range', min: 0, max: 1000, step: 1, 'data-path': key });
  slider.value = 1000 * level / hi;
  const out = el('output', {}, String(round(level)));
  const store = (ev) => {
    const c = base.map((x) => round(x * level));
    setAt(editRoot(), path, c[0] === c[1] && c[1] === c[2] ? c[0] : c);
    out.textContent = String(round(level));
    commit(ev, false);
  };
  picker.addEventListener('input', (ev) => {
    const rgb = rgbOfHex(picker.value);
    const m = Math.max(...rgb);
    base = m > 0 ? rgb.map((c) => c / m) : [1, 1, 1];
    if (level === 0) level = Math.min(hi, m);
    store(ev);
  });
  slider.addEventListener('input', (ev) => { level = hi * Number(slider.value) / 1000; store(ev); });
  return row(label, picker, slider, out);
}

// The material as stored (the edit if any), for reading values while building controls.
function editRootView() { return materialOf(S.active); }

function tripleControl(container, label, path, f) {
  const v = getAt(editRootView(), path);
  if (Array.isArray(v)) {
    ['r', 'g', 'b'].forEach((c, i) => container.append(numberControl(`${label}.${c}`, path.concat(i), v[i], f)));
  } else {
    container.append(numberControl(label, path, v ?? 0, f));
  }
}

function etaControl(label, path, f) {
  const v = getAt(editRootView(), path);
  const presets = S.models.ior_presets;
  const isName = typeof v === 'string';
  const num = isName ? (presets.find((p) => p.name === v) || { eta: 1.5 }).eta : v;
  const wrap = el('div');
  wrap.append(numberControl(label, path, num, f));
  wrap.append(selectControl(label + ' preset', [['', '(number)'], ...presets.map((p) => [p.name, `${p.name} (${p.eta})`])], isName ? v : '', (val, ev) => {
    setAt(editRoot(), path, val === '' ? num : val);
    commit(ev, true);
  }, path.join('.') + '#preset'));
  return wrap;
}

function roughnessControl(container, objPath, f) {
  const o = getAt(editRootView(), objPath);
  const aniso = o.alpha_x !== undefined || o.alpha_y !== undefined;
  const cb = el('input', { type: 'checkbox', 'data-path': objPath.concat('anisotropic').join('.') });
  cb.checked = aniso;
  cb.addEventListener('change', (ev) => {
    const r = getAt(editRoot(), objPath);
    if (cb.checked) { const a = r.alpha ?? 0.2; delete r.alpha; r.alpha_x = a; r.alpha_y = a; }
    else { const a = r.alpha_x ?? 0.2; delete r.alpha_x; delete r.alpha_y; r.alpha = a; }
    commit(ev, true);
  });
  container.append(row('anisotropic', cb));
  if (aniso) {
    container.append(numberControl('alpha_x', objPath.concat('alpha_x'), o.alpha_x ?? 0.2, f));
    container.append(numberControl('alpha_y', objPath.concat('alpha_y'), o.alpha_y ?? 0.2, f));
  } else {
    container.append(numberControl('alpha', objPath.concat('alpha'), o.alpha ?? 0.2, f));
  }
}

function fieldsSection(container, objPath, fields, model) {
  for (const f of fields) fieldControl(container, objPath, f, model);
}

function fieldControl(container, objPath, f, model) {
  const path = objPath.concat(f.name);
  const v = getAt(editRootView(), path);
  const label = f.name;
  switch (f.kind) {
    case 'color': container.append(colorControl(label, path, f)); break;
    case 'number': container.append(numberControl(label, path, v ?? f.default ?? f.ui_min, f)); break;
    case 'triple': tripleControl(container, label, path, f); break;
    case 'roughness': roughnessControl(container, objPath, f); break;
    case 'bool': {
      const cb = el('input', { type: 'checkbox', 'data-path': path.join('.') });
      cb.checked = !!v;
      cb.addEventListener('change', (ev) => { setAt(editRoot(), path, cb.checked ? true : undefined); commit(ev, false); });
      container.append(row(label, cb));
      break;
    }
    case 'eta': container.append(etaControl(label, path, f)); break;
    case 'masking':
      container.append(selectControl(label, [['', '(default)'], ...f.allowed], v || '', (val, ev) => {
        setAt(editRoot(), path, val || undefined); commit(ev, true);
      }, path.join('.')));
      break;
    case 'distribution': {
      const t = v && v.type;
      container.append(selectControl(label, f.allowed, t, (val, ev) => {
        setAt(editRoot(), path, clone(S.models.distributions[val].default)); commit(ev, true);
      }, path.join('.') + '.type'));
      const sub = el('div', { class: 'sub' });
      if (t && S.models.distributions[t]) fieldsSection(sub, path, S.models.distributions[t].params, null);
      container.append(sub);
      break;
    }
    case 'fresnel': fresnelControl(container, path, f, v); break;
    case 'lobes': {
      const lobes = v || [];
      lobes.forEach((_, i) => {
        const sub = el('div', { class: 'sub' });
        const rm = el('button', { title: 'remove this lobe' }, '−');
        rm.addEventListener('click', (ev) => { getAt(editRoot(), path).splice(i, 1); commit(ev, true); });
        sub.append(el('h3', {}, `lobe ${i + 1} `, rm));
        fieldsSection(sub, path.concat(i), S.models.lobe, null);
        container.append(sub);
      });
      const add = el('button', {}, '+ lobe');
      add.addEventListener('click', (ev) => { const r = editRoot(); const l = getAt(r, path) || []; l.push(clone(S.models.lobe_default)); setAt(r, path, l); commit(ev, true); });
      container.append(add);
      break;
    }
    case 'components': {
      (v || []).forEach((_, i) => {
        const sub = el('div', { class: 'sub' });
        const rm = el('button', { title: 'remove this component' }, '−');
        rm.addEventListener('click', (ev) => { const l = getAt(editRoot(), path); if (l.length > 1) { l.splice(i, 1); commit(ev, true); } });
        sub.append(el('h3', {}, `component ${i + 1} `, rm));
        sub.append(colorControl('weight', path.concat(i, 'weight'), S.models.weight));
        materialSection(sub, path.concat(i, 'bsdf'));
        container.append(sub);
      });
      const add = el('button', {}, '+ component');
      add.addEventListener('click', (ev) => { getAt(editRoot(), path).push({ weight: 0.5, bsdf: { type: 'lambertian', reflectance: 0.5 } }); commit(ev, true); });
      container.append(add);
      break;
    }
    case 'file': container.append(row(label, el('input', { type: 'text', value: v || '', readonly: true, title: v || '' }))); break;
    case 'format':
      container.append(selectControl(label, [['', '(from the extension)'], ...f.allowed], v || '', (val, ev) => {
        setAt(editRoot(), path, val || undefined); commit(ev, true);
      }, path.join('.')));
      break;
    default: break;
  }
  void model;
}

function fresnelControl(container, path, f, v) {
  const t = v && v.type;
  container.append(selectControl('fresnel', f.allowed, t, (val, ev) => {
    setAt(editRoot(), path, clone(S.models.fresnel_defaults[val])); commit(ev, true);
  }, path.join('.') + '.type'));
  const sub = el('div', { class: 'sub' });
  const fields = (S.models.fresnels[t] || { params: [] }).params;
  if (t === 'conductor') {
    const mode = v.material !== undefined ? 'material' : v.reflectance !== undefined ? 'reflectance' : 'eta-k';
    sub.append(selectControl('form', [['material', 'preset'], ['reflectance', 'reflectance'], ['eta-k', 'eta and k']], mode, (val, ev) => {
      const nv = val === 'material' ? { type: 'conductor', material: 'Au' } : val === 'reflectance' ? { type: 'conductor', reflectance: [0.9, 0.6, 0.3] } : { type: 'conductor', eta: [0.2, 0.4, 1.5], k: [3.4, 2.5, 1.8] };
      setAt(editRoot(), path, nv); commit(ev, true);
    }, path.join('.') + '.form'));
    if (mode === 'material') {
      sub.append(selectControl('material', S.models.conductors.map((c) => [c.name, c.label]), v.material, (val, ev) => {
        setAt(editRoot(), path.concat('material'), val); commit(ev, false);
      }, path.concat('material').join('.')));
    } else if (mode === 'reflectance') {
      sub.append(colorControl('reflectance', path.concat('reflectance'), fields.find((x) => x.name === 'reflectance')));
    } else {
      for (const name of ['eta', 'k']) {
        if (typeof v[name] === 'string') sub.append(row(name, el('input', { type: 'text', value: v[name], readonly: true })));
        else sub.append(colorControl(name, path.concat(name), fields.find((x) => x.name === name)));
      }
    }
  } else {
    fieldsSection(sub, path, fields, null);
  }
  container.append(sub);
}

function materialSection(container, path) {
  const m = getAt(editRootView(), path);
  const names = S.models.models.map((x) => x.name);
  container.append(selectControl('model', names, m.type, (val, ev) => {
    const r = editRoot();
    const ex = clone(modelInfo(val).example);
    if (path.length === 0) { S.edits[S.active] = ex; } else setAt(r, path, ex);
    commit(ev, true);
  }, path.concat('type').join('.')));
  const info = modelInfo(m.type);
  if (info) {
    const p = el('p', { class: 'hint' }, info.summary);
    container.append(p);
    fieldsSection(container, path, info.params, m.type);
  }
}

// ---------------------------------------------------------------------------------------------
// The JSON editor: validated by the server, its message shown beside the text.

function showJson() {
  const ta = $('json');
  if (document.activeElement === ta) return;
  ta.value = JSON.stringify(materialOf(S.active), null, 2);
}

function onJsonInput(ev) {
  clearTimeout(S.jsonTimer);
  const t = ev.timeStamp;
  S.jsonTimer = setTimeout(() => validateJson(t), 250);
}

async function validateJson(t) {
  const id = S.active;
  const text = $('json').value;
  const err = $('json-error');
  let r, j;
  try {
    r = await postJSON('/api/validate', { text, origin: id });
    j = await r.json();
  } catch (e) { err.textContent = String(e); return; }
  if (id !== S.active || text !== $('json').value) return;
  if (!r.ok) {
    err.textContent = j.error || `error ${r.status}`;
    err.dataset.status = String(r.status);
    return;
  }
  err.textContent = '';
  delete err.dataset.status;
  S.edits[id] = JSON.parse(text);
  renderPanel();
  renderList();
  requestUpdate({ timeStamp: t }, { material: true });
}

// ---------------------------------------------------------------------------------------------
// Export

function renderExports() {
  const c = $('exports');
  c.innerHTML = '';
  for (const x of S.info.exports) {
    // Mitsuba 3 and pbrt-v4 come from the fitter's exporter; a format the server lacks stays
    // disabled with its reason as the tooltip.
    const b = el('button', { 'data-format': x.format, disabled: !x.available, title: x.available ? `download the material as ${x.label}` : x.reason }, `Export ${x.label}`);
    b.addEventListener('click', () => doExport(x.format));
    c.append(b);
  }
}

async function doExport(format) {
  const id = S.active;
  const r = await postJSON('/api/export', { material: materialOf(id), origin: id, format });
  if (!r.ok) { const j = await r.json(); $('json-error').textContent = j.error; return; }
  const blob = await r.blob();
  const cd = r.headers.get('content-disposition') || '';
  const m = /filename="([^"]+)"/.exec(cd);
  const a = el('a', { href: URL.createObjectURL(blob), download: m ? m[1] : 'material.json' });
  document.body.append(a);
  a.click();
  a.remove();
}

// ---------------------------------------------------------------------------------------------
// Controls of the incident direction and of the half/difference angles

function bindAngle(id, key) {
  const s = $(id), o = $(id + '-out');
  s.addEventListener('input', (ev) => {
    S[key] = Number(s.value);
    o.textContent = `${S[key]}°`;
    requestUpdate(ev);
  });
}

function setIncidence(theta, phi, ev) {
  S.theta_i = Math.round(Math.min(89, Math.max(0, theta)));
  S.phi_i = Math.round(((phi % 360) + 360) % 360);
  $('theta-i').value = S.theta_i; $('theta-i-out').textContent = `${S.theta_i}°`;
  $('phi-i').value = S.phi_i; $('phi-i-out').textContent = `${S.phi_i}°`;
  requestUpdate(ev);
}

function bindSphereDrag() {
  const c = $('sphere-point');
  let down = false;
  const at = (ev) => {
    const r = c.getBoundingClientRect();
    let x = 2 * (ev.clientX - r.left) / r.width - 1;
    let y = 1 - 2 * (ev.clientY - r.top) / r.height;
    const len = Math.hypot(x, y);
    if (len > 1) { x /= len; y /= len; }
    const z = Math.sqrt(Math.max(0, 1 - x * x - y * y));
    setIncidence(Math.acos(z) * 180 / Math.PI, Math.atan2(y, x) * 180 / Math.PI, ev);
  };
  c.addEventListener('pointerdown', (ev) => { down = true; c.setPointerCapture(ev.pointerId); at(ev); });
  c.addEventListener('pointermove', (ev) => { if (down) at(ev); });
  c.addEventListener('pointerup', () => { down = false; });
}

// ---------------------------------------------------------------------------------------------

async function main() {
  const [info, models, mats] = await Promise.all([getJSON('/api/info'), getJSON('/api/models'), getJSON('/api/materials')]);
  S.info = info;
  S.models = models;
  S.materials = mats.materials;
  for (const m of S.materials) S.byId[m.id] = m;
  const cli = S.materials.filter((m) => m.group === 'command-line' && !m.problem);
  S.active = cli.length ? cli[0].id : (S.byId['gallery/ggx-gold'] ? 'gallery/ggx-gold' : S.materials[0].id);
  S.shown = cli.length ? cli.map((m) => m.id) : [S.active];
  assignColors();
  if (!Lobe.init($('lobe'))) $('lobe-note').textContent = Lobe.error();
  bindAngle('theta-i', 'theta_i');
  bindAngle('phi-i', 'phi_i');
  bindAngle('theta-d', 'theta_d');
  bindAngle('theta-h', 'theta_h');
  bindAngle('phi-d', 'phi_d');
  bindSphereDrag();
  $('log-scale').addEventListener('change', (ev) => { S.log = $('log-scale').checked; requestUpdate(ev); });
  $('exposure').addEventListener('input', (ev) => { S.exposure = Number($('exposure').value); requestUpdate(ev, { material: true }); });
  $('filter').addEventListener('input', renderList);
  $('json').addEventListener('input', onJsonInput);
  // On leaving the editor, lay the text out again if it holds the material as applied.
  $('json').addEventListener('blur', () => {
    let same = false;
    try { same = JSON.stringify(JSON.parse($('json').value)) === JSON.stringify(materialOf(S.active)); } catch (e) { same = false; }
    if (same) setTimeout(showJson, 0);
  });
  for (const [k, i] of [['probe-theta', 0], ['probe-phi', 1]]) {
    $(k).addEventListener('change', (ev) => { S.probe[i] = Number($(k).value); requestUpdate(ev); });
  }
  renderList();
  renderPanel();
  showJson();
  renderExports();
  requestUpdate(null, { material: true });
  S.ready = true;
}

main().catch((e) => { $('status').textContent = 'failed to start: ' + e; });
