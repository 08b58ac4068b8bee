// End-to-end test of the operator page: the real mapserver over a fixture map, the page in
// Debian's chromium (playwright-core). The page loads and shows landmarks; an operator approves
// the pending move; the tile API then serves the new revision. Saves a screenshot.
//   node tests/web/review_e2e.mjs --bin BUILD/bin --fixture BUILD/bin/fleet_e2e_fixture --out DIR
// Exit 0: passed; 1: failed; 77: skipped (no /usr/bin/chromium).
import { spawn, execFileSync } from 'node:child_process';
import { createRequire } from 'node:module';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const CHROMIUM = '/usr/bin/chromium';
const here = path.dirname(fileURLToPath(import.meta.url));
const webDir = path.resolve(here, '../../web');

function arg(name, fallback) {
  const i = process.argv.indexOf(name);
  return i >= 0 ? process.argv[i + 1] : fallback;
}
function fail(message) {
  console.error('FAIL: ' + message);
  process.exitCode = 1;
  throw new Error(message);
}
function check(condition, message) {
  if (!condition) fail(message);
  console.log('ok: ' + message);
}

if (!fs.existsSync(CHROMIUM)) {
  console.log(`SKIPPED: ${CHROMIUM} is not installed (deploy/install-deps.sh installs it)`);
  process.exit(77);
}
const require = createRequire(path.join(webDir, 'package.json'));
let chromium;
try {
  ({ chromium } = require('playwright-core'));
} catch (e) {
  console.error('FAIL: playwright-core is missing: run `npm ci` in web/ (' + e.message + ')');
  process.exit(1);
}

const binDir = path.resolve(arg('--bin', 'build/bin'));
const fixture = path.resolve(arg('--fixture', path.join(binDir, 'fleet_e2e_fixture')));
const outDir = path.resolve(arg('--out', 'build/web_e2e'));
fs.mkdirSync(outDir, { recursive: true });
const work = fs.mkdtempSync(path.join(os.tmpdir(), 'web-e2e-'));
const webRoot = path.join(work, 'webroot');
execFileSync(path.join(webDir, 'build.sh'), [webRoot], { stdio: 'inherit' });
const facts = JSON.parse(execFileSync(fixture, [work]).toString());
console.log('fixture: ' + JSON.stringify(facts));

let server = null;
let browser = null;
let page = null;
const userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'web-e2e-profile-'));

async function startServer() {
  const log = fs.openSync(path.join(outDir, 'mapserver.log'), 'w');
  server = spawn(path.join(binDir, 'mapserver'), [
    '--db', path.join(work, 'map.sqlite'), '--tokens', path.join(work, 'tokens.txt'),
    '--web-root', webRoot, '--listen', '127.0.0.1:0', '--merge-interval-s', '0',
  ], { stdio: ['ignore', 'pipe', 'pipe'] });
  return new Promise((resolve, reject) => {
    let text = '';
    const timer = setTimeout(() => reject(new Error('mapserver did not start: ' + text)), 10000);
    const onData = (chunk) => {
      fs.writeSync(log, chunk);
      text += chunk.toString();
      const m = text.match(/listening on [^ ]+:(\d+)/);
      if (m) { clearTimeout(timer); resolve(Number(m[1])); }
    };
    server.stdout.on('data', onData);
    server.stderr.on('data', onData);
    server.on('exit', (code) => reject(new Error('mapserver exited ' + code + ': ' + text)));
  });
}

async function getJson(base, p, token) {
  const r = await fetch(base + p, { headers: token ? { Authorization: 'Bearer ' + token } : {} });
  if (!r.ok) fail(`GET ${p}: HTTP ${r.status} ${await r.text()}`);
  return r.json();
}

try {
  const port = await startServer();
  const base = `http://127.0.0.1:${port}`;
  // A fresh profile folder (playwright passes it as --user-data-dir).
  browser = await chromium.launchPersistentContext(userDataDir, {
    executablePath: CHROMIUM,
    headless: true,
    viewport: { width: 1400, height: 900 },
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  });
  page = await browser.newPage();
  const external = [];
  page.on('request', (req) => { if (!req.url().startsWith(base)) external.push(req.url()); });
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));

  await page.goto(base + '/');
  await page.waitForSelector('body[data-ready="true"]', { timeout: 15000 });
  await page.waitForFunction(() => Number(document.getElementById('map').dataset.landmarks || 0) > 0);
  const shown = await page.evaluate(() => Number(document.getElementById('map').dataset.landmarks));
  check(shown === facts.landmarks, `the page shows all ${facts.landmarks} landmarks (${shown})`);
  // Leaflet draws the vector layer on a later animation frame than the one that sets the count.
  await page.waitForFunction(
    (n) => document.querySelectorAll('.leaflet-overlay-pane path.leaflet-interactive').length >= n,
    facts.landmarks, { timeout: 10000 }).catch(() => {});
  const markers = await page.locator('.leaflet-overlay-pane path.leaflet-interactive').count();
  check(markers >= facts.landmarks, `landmark markers are drawn (${markers} paths)`);
  check((await page.locator('#legend .legend-item').count()) === 8, 'the legend lists every class');
  check((await page.textContent('#stats')).includes('observation batches'), 'statistics are shown');
  check((await page.locator('#revisions li').count()) >= 1, 'the revision history is shown');

  await page.fill('#token', facts.operator_token);
  await page.click('#save-token');
  const card = page.locator(`[data-change-id="${facts.move_change_id}"]`);
  await card.waitFor({ timeout: 10000 });
  check((await page.locator('.change').count()) === 2, 'two pending changes are listed');
  const cardText = await card.textContent();
  check(cardText.includes('move') && cardText.includes('drive-0') && cardText.includes('3 drives'),
    'the move shows its evidence and drives: ' + cardText.replace(/\s+/g, ' '));
  await page.screenshot({ path: path.join(outDir, 'review_before.png') });

  const before = await getJson(base, `/api/v1/tiles/${facts.tile_id}?format=json`);
  check(Number(before.revision) === facts.tile_revision, `tile ${facts.tile_id} is at revision ${before.revision}`);
  await page.fill(`[data-comment="${facts.move_change_id}"]`, 'checked on site');
  await page.click(`[data-approve="${facts.move_change_id}"]`);
  await page.waitForFunction((id) => document.getElementById('status').textContent.includes(`change ${id}: applied`),
    facts.move_change_id, { timeout: 10000 });
  await page.waitForFunction(() => document.querySelectorAll('.change').length === 1);
  check(true, 'the approved change left the pending list');

  const after = await getJson(base, `/api/v1/tiles/${facts.tile_id}?format=json`);
  check(Number(after.revision) > facts.tile_revision, `the tile API serves revision ${after.revision} > ${facts.tile_revision}`);
  const moved = (after.landmarks || []).find((l) => Number(l.id) === facts.landmark_id);
  check(moved && Number(moved.revision) === Number(after.revision), 'the moved landmark carries the new revision');
  const diff = await getJson(base, `/api/v1/tiles/${facts.tile_id}/changes?since=${facts.tile_revision}&format=json`);
  check((diff.changed || []).some((l) => Number(l.id) === facts.landmark_id), 'the tile changes list the moved landmark');
  const audit = await getJson(base, '/api/v1/audit?format=json', facts.operator_token);
  const d = audit.entries[0].decision;
  check(d.operator === 'alice' && d.comment === 'checked on site', 'the audit log records alice and her comment');
  await page.waitForFunction(() => document.getElementById('audit').textContent.includes('alice approve'));
  await page.screenshot({ path: path.join(outDir, 'review_after.png') });
  check(external.length === 0, 'no request left the server (' + external.join(', ') + ')');
  check(errors.length === 0, 'no script errors (' + errors.join('; ') + ')');
  console.log('screenshots: ' + path.join(outDir, 'review_before.png') + ', ' + path.join(outDir, 'review_after.png'));
} catch (e) {
  if (page) {
    await page.screenshot({ path: path.join(outDir, 'failure.png') }).catch(() => {});
    console.error('page status: ' + (await page.textContent('#status').catch(() => '?')));
  }
  if (!process.exitCode) {
    console.error('FAIL: ' + (e && e.stack ? e.stack : e));
    process.exitCode = 1;
  }
} finally {
  if (browser) await browser.close();
  if (server) server.kill('SIGTERM');
  fs.rmSync(userDataDir, { recursive: true, force: true });
}
