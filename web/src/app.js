// Operator page of mapserver: landmarks by class, the tile grid, pending changes (current and
// proposed position, evidence, drives) with approve/reject, revision history, decisions and
// statistics. Talks only to the server it came from (no CDN, no base-map tiles).
'use strict';

const CLASS_COLOURS = {
  pole: '#1f77b4', tree: '#2ca02c', corner: '#9467bd', wall: '#7f7f7f',
  fence: '#8c564b', curb: '#bcbd22', guardrail: '#17becf', lane_marking: '#e377c2',
};
const PROTO_CLASS = {
  LANDMARK_CLASS_POLE: 'pole', LANDMARK_CLASS_TREE: 'tree', LANDMARK_CLASS_CORNER: 'corner',
  LANDMARK_CLASS_WALL: 'wall', LANDMARK_CLASS_FENCE: 'fence', LANDMARK_CLASS_CURB: 'curb',
  LANDMARK_CLASS_GUARDRAIL: 'guardrail', LANDMARK_CLASS_LANE_MARKING: 'lane_marking',
};
const MAX_LANDMARK_BOX_KM2 = 20;

const state = { token: localStorage.getItem('operatorToken') || '', fitted: false };
const map = L.map('map', { zoomControl: true, maxZoom: 22 });
map.setView([53.576, 9.956], 16);  // Replaced by the map's bounds once known.
const layers = {
  tiles: L.layerGroup().addTo(map),
  landmarks: L.layerGroup().addTo(map),
  changes: L.layerGroup().addTo(map),
};
L.control.layers(null, {
  'Tile grid': layers.tiles, Landmarks: layers.landmarks, 'Pending changes': layers.changes,
}).addTo(map);
L.control.scale({ imperial: false }).addTo(map);

function el(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === 'class') e.className = v; else if (k.startsWith('on')) e.addEventListener(k.slice(2), v);
    else e.setAttribute(k, v);
  }
  for (const c of children) e.append(c instanceof Node ? c : document.createTextNode(String(c)));
  return e;
}

function setStatus(text, isError = false) {
  const s = document.getElementById('status');
  s.textContent = text;
  s.className = isError ? 'error' : '';
}

async function api(path, { method = 'GET', body, auth = false } = {}) {
  const headers = {};
  if (auth && state.token) headers.Authorization = 'Bearer ' + state.token;
  if (body !== undefined) headers['Content-Type'] = 'application/json';
  const response = await fetch(path, {
    method, headers, body: body === undefined ? undefined : JSON.stringify(body),
  });
  const text = await response.text();
  let data = null;
  try { data = text ? JSON.parse(text) : null; } catch (e) { data = { message: text }; }
  if (!response.ok) {
    const why = data && data.message ? data.message : response.statusText;
    throw new Error(`${method} ${path.split('?')[0]}: HTTP ${response.status}: ${why}`);
  }
  return data;
}

// Tile id = (1 << 2*level) | Morton(x, y), y from the north (mapdb/tiling.h).
function tileBounds(idText, level) {
  let v = BigInt(idText) & ((1n << BigInt(2 * level)) - 1n);
  let x = 0, y = 0;
  for (let bit = 0; bit < level; ++bit) {
    x |= Number((v >> BigInt(2 * bit)) & 1n) << bit;
    y |= Number((v >> BigInt(2 * bit + 1)) & 1n) << bit;
  }
  const n = 2 ** level;
  const lon = (i) => (i / n) * 360 - 180;
  const lat = (j) => (Math.atan(Math.sinh(Math.PI * (1 - (2 * j) / n))) * 180) / Math.PI;
  return [[lat(y + 1), lon(x)], [lat(y), lon(x + 1)]];
}

function viewBox() {
  const b = map.getBounds();
  return [b.getWest(), b.getSouth(), b.getEast(), b.getNorth()].map((v) => v.toFixed(7)).join(',');
}

function boxAreaKm2() {
  const b = map.getBounds();
  const midLat = ((b.getNorth() + b.getSouth()) / 2) * Math.PI / 180;
  const w = (b.getEast() - b.getWest()) * 111.32 * Math.cos(midLat);
  const h = (b.getNorth() - b.getSouth()) * 110.57;
  return w * h;
}

async function loadStats() {
  const info = await api('/api/v1/map?format=json');
  const stats = await api('/api/v1/fleet/stats?format=json').catch(() => null);
  const rows = [
    ['map revision', info.revision], ['active landmarks', info.landmarkCount],
    ['tiles', info.tileCount], ['tile level', info.tileLevel],
    ['database', ((Number(info.dbSizeBytes) || 0) / 1048576).toFixed(1) + ' MiB'],
  ];
  if (stats) {
    rows.push(['observation batches', stats.batches], ['drives', stats.drives],
      ['vehicles', stats.vehicles], ['observations', stats.observations],
      ['candidates', stats.candidates], ['negative evidence', stats.negative],
      ['changes pending / applied / rejected',
        `${stats.pendingChanges} / ${stats.appliedChanges} / ${stats.rejectedChanges}`]);
  }
  const table = document.getElementById('stats');
  table.replaceChildren(...rows.map(([k, v]) => el('tr', {}, el('td', {}, k), el('td', { 'data-stat': k }, v))));
  const legend = document.getElementById('legend');
  legend.replaceChildren(...(info.counts || []).map((c) => {
    const name = PROTO_CLASS[c.landmarkClass] || c.landmarkClass;
    return el('span', { class: 'legend-item' },
      el('span', { class: 'swatch', style: `background:${CLASS_COLOURS[name] || '#000'}` }),
      `${name} ${c.count}`);
  }));
  if (!state.fitted && info.bounds) {
    const b = info.bounds;
    map.fitBounds([[b.minLatDeg, b.minLonDeg], [b.maxLatDeg, b.maxLonDeg]], { padding: [20, 20] });
    state.fitted = true;
  }
  return info;
}

async function loadTiles(level) {
  const list = await api(`/api/v1/tiles?bbox=${viewBox()}&format=json`);
  layers.tiles.clearLayers();
  for (const t of list.tiles || []) {
    const rect = L.rectangle(tileBounds(t.id, level), { color: '#99a', weight: 1, fill: false, interactive: false });
    rect.addTo(layers.tiles);
    L.marker(tileBounds(t.id, level)[1], {
      icon: L.divIcon({ className: 'tile-label', html: `tile ${t.id} r${t.revision}`, iconSize: [160, 12], iconAnchor: [160, -2] }),
      interactive: false,
    }).addTo(layers.tiles);
  }
}

async function loadLandmarks() {
  layers.landmarks.clearLayers();
  if (boxAreaKm2() > MAX_LANDMARK_BOX_KM2) {
    setStatus('zoom in to see landmarks');
    return 0;
  }
  const geojson = await api(`/api/v1/landmarks?bbox=${viewBox()}&format=geojson`);
  L.geoJSON(geojson, {
    pointToLayer: (f, latlng) => L.circleMarker(latlng, {
      radius: 4, weight: 1, color: '#222', fillOpacity: 0.9,
      fillColor: CLASS_COLOURS[f.properties.class] || '#000',
    }),
    style: (f) => ({ color: CLASS_COLOURS[f.properties.class] || '#000', weight: 2 }),
    onEachFeature: (f, layer) => layer.bindPopup(
      `<b>${f.properties.class}</b> ${f.id || ''}<br>landmark ${f.properties.landmark_id}, revision ${f.properties.revision}`),
  }).addTo(layers.landmarks);
  const n = (geojson.features || []).length;
  document.getElementById('map').dataset.landmarks = String(n);
  return n;
}

function firstPoint(landmark) {
  const g = landmark && landmark.geometryWgs84 && landmark.geometryWgs84[0];
  return g ? [g.latDeg, g.lonDeg] : null;
}

function describe(change) {
  const e = change.evidence || {};
  const cls = PROTO_CLASS[(change.after || change.before || {}).landmarkClass] || '';
  const kind = (change.kind || '').replace('CHANGE_KIND_', '').toLowerCase();
  return { kind, cls, e };
}

async function decide(change, verdict, comment) {
  try {
    const query = comment ? `?format=json&comment=${encodeURIComponent(comment)}` : '?format=json';
    const result = await api(`/api/v1/changes/${change.id}/${verdict}${query}`, { method: 'POST', auth: true });
    state.lastAction = `change ${change.id}: ${result.status.replace('CHANGE_STATUS_', '').toLowerCase()}` +
      (result.appliedRevision && result.appliedRevision !== '0' ? ` at revision ${result.appliedRevision}` : '');
    await refresh();
  } catch (err) {
    setStatus(err.message, true);
  }
}

async function loadChanges() {
  const box = document.getElementById('changes');
  layers.changes.clearLayers();
  if (!state.token) {
    box.replaceChildren(el('p', {}, 'Enter an operator token to review changes.'));
    return;
  }
  const list = await api('/api/v1/changes?status=pending&format=json', { auth: true });
  const changes = list.changes || [];
  document.getElementById('pending-count').textContent = `(${changes.length})`;
  box.replaceChildren(...changes.map((change) => {
    const { kind, cls, e } = describe(change);
    const before = firstPoint(change.before), after = firstPoint(change.after);
    const comment = el('input', { type: 'text', placeholder: 'comment', 'data-comment': change.id });
    const card = el('div', { class: 'change', 'data-change-id': change.id },
      el('div', {}, el('span', { class: 'kind' }, kind), ` ${cls} `,
        change.landmarkId && change.landmarkId !== '0' ? `landmark ${change.landmarkId}` : 'new landmark'),
      el('div', {}, `${e.observationCount || 0} observations, ${e.driveCount || 0} drives, ` +
        `${e.vehicleCount || 0} vehicles` + (e.offsetM ? `, offset ${Number(e.offsetM).toFixed(2)} m` : '')),
      el('div', {}, 'drives: ' + (change.driveIds || []).join(', ')),
      comment,
      el('button', { 'data-approve': change.id, onclick: () => decide(change, 'approve', comment.value) }, 'Approve'),
      el('button', {
        'data-reject': change.id,
        onclick: () => (comment.value ? decide(change, 'reject', comment.value)
          : setStatus('a rejection needs a comment', true)),
      }, 'Reject'));
    const focus = after || before;
    card.addEventListener('mouseenter', () => card.classList.add('selected'));
    card.addEventListener('mouseleave', () => card.classList.remove('selected'));
    card.addEventListener('dblclick', () => focus && map.setView(focus, 20));
    if (before) {
      L.circleMarker(before, { radius: 7, color: '#555', dashArray: '3', fill: false })
        .bindTooltip(`change ${change.id}: current`).addTo(layers.changes);
    }
    if (after) {
      L.circleMarker(after, { radius: 7, color: '#d33', weight: 2, fillOpacity: 0.3 })
        .bindPopup(`<b>${kind}</b> ${cls} (change ${change.id})<br>${e.driveCount} drives: ` +
          `${(change.driveIds || []).join(', ')}`).addTo(layers.changes);
    }
    if (before && after) L.polyline([before, after], { color: '#d33', weight: 2 }).addTo(layers.changes);
    if (kind === 'retire' && before) {
      L.polyline([[before[0] - 3e-6, before[1] - 5e-6], [before[0] + 3e-6, before[1] + 5e-6]], { color: '#d33', weight: 3 }).addTo(layers.changes);
    }
    return card;
  }));
  if (changes.length === 0) box.replaceChildren(el('p', {}, 'No pending changes.'));
}

async function loadRevisions() {
  const list = await api('/api/v1/revisions?limit=20&format=json');
  document.getElementById('revisions').replaceChildren(...(list.revisions || []).map((r) => el('li', {},
    `r${r.revision} ${new Date(r.timeUnixS * 1000).toISOString().slice(0, 19).replace('T', ' ')} ` +
    `${r.author}: ${r.comment} (${r.numChanges} changes)`)));
}

async function loadAudit() {
  const target = document.getElementById('audit');
  if (!state.token) { target.replaceChildren(); return; }
  const log = await api('/api/v1/audit?limit=20&format=json', { auth: true });
  target.replaceChildren(...(log.entries || []).map((a) => {
    const d = a.decision || {};
    return el('li', {}, `${new Date(d.decidedUnixS * 1000).toISOString().slice(0, 19).replace('T', ' ')} ` +
      `${d.operator} ${(d.verdict || '').replace('VERDICT_', '').toLowerCase()} change ${d.changeId}` +
      (a.revision && a.revision !== '0' ? ` -> r${a.revision}` : '') + (d.comment ? `: ${d.comment}` : ''));
  }));
}

async function refresh() {
  try {
    const info = await loadStats();
    await Promise.all([loadTiles(info.tileLevel), loadLandmarks(), loadChanges(), loadRevisions(), loadAudit()]);
    document.body.dataset.revision = String(info.revision);
    document.body.dataset.ready = 'true';
    setStatus(`map revision ${info.revision}` + (state.lastAction ? `; ${state.lastAction}` : ''));
  } catch (err) {
    setStatus(err.message, true);
  }
}

document.getElementById('token').value = state.token;
document.getElementById('save-token').addEventListener('click', () => {
  state.token = document.getElementById('token').value.trim();
  localStorage.setItem('operatorToken', state.token);
  refresh();
});
document.getElementById('refresh').addEventListener('click', refresh);
let moveTimer = null;
map.on('moveend', () => {
  clearTimeout(moveTimer);
  moveTimer = setTimeout(() => Promise.all([loadLandmarks(), loadStats().then((i) => loadTiles(i.tileLevel))])
    .catch((err) => setStatus(err.message, true)), 200);
});
refresh();
