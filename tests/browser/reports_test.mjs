// Browser test of the report pages: a real fftuned on loopback, populated through its API, and
// Debian's Chromium driven by playwright-core (no browser download). For every page type: it
// renders without console errors, every image returns 200 and decodes, every same-origin link
// resolves, and a full-page screenshot is kept as a test artifact.
//
// usage: node reports_test.mjs --fftuned PATH --artifacts DIR
import { spawn } from 'node:child_process';
import { mkdtempSync, mkdirSync, readFileSync, existsSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { chromium } from 'playwright-core';

const args = Object.fromEntries(process.argv.slice(2).reduce((acc, a, i, all) => (a.startsWith('--') ? [...acc, [a.slice(2), all[i + 1]]] : acc), []));
const fftuned = args.fftuned;
const artifacts = args.artifacts ?? 'test-artifacts';
mkdirSync(artifacts, { recursive: true });
const chromiumPath = process.env.CHROMIUM ?? '/usr/bin/chromium';
if (!existsSync(chromiumPath)) {
  console.error(`Chromium not found at ${chromiumPath} (Debian package chromium)`);
  process.exit(1);
}

const dir = mkdtempSync(join(tmpdir(), 'fftune-browser-'));
const portFile = join(dir, 'port');
const daemon = spawn(fftuned, ['serve', '--port', '0', '--storage', `sqlite:${join(dir, 'db.sqlite')}`, '--port-file', portFile], { stdio: ['ignore', 'ignore', 'inherit'] });
let failures = 0;
const fail = (msg) => { failures++; console.error(`FAIL ${msg}`); };

async function waitForPort() {
  for (let i = 0; i < 200; i++) {
    if (existsSync(portFile)) { const p = parseInt(readFileSync(portFile, 'utf8'), 10); if (p > 0) return p; }
    await new Promise((r) => setTimeout(r, 25));
  }
  throw new Error('fftuned did not start');
}

async function main() {
  const port = await waitForPort();
  const base = `http://127.0.0.1:${port}`;
  const post = async (path, body) => {
    const r = await fetch(base + '/api/v1' + path, { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(body) });
    if (r.status !== 201) throw new Error(`${path}: ${r.status} ${await r.text()}`);
    return r.json();
  };
  const dai = await post('/axes', { name: 'x stage <b>bold?</b>', preset: 'dai-double-mass' });
  const pkm = await post('/axes', { name: 'PKM', preset: 'bristow-pkm' });
  const t1 = await post('/references', { name: 'trajectory one', sample_time: 2e-4, kind: 'fourth_order', distance: 0.06, velocity: 0.6, acceleration: 30, jerk: 2000, snap: 6e6, dwell: 0.05 });
  const star = await post('/references', { name: 'star', sample_time: 2.5e-4, kind: 'star' });
  await post(`/axes/${dai.id}/simulate`, { reference_id: t1.id });
  await post(`/axes/${dai.id}/simulate`, { reference_id: t1.id, noise_std: 1e-8, seed: 4 });
  await post(`/axes/${pkm.id}/simulate`, { reference_id: star.id });
  const session = await post(`/axes/${dai.id}/ilc-sessions`, { reference_id: t1.id });
  const run = await fetch(`${base}/api/v1/ilc-sessions/${session.id}/run`, { method: 'POST', body: JSON.stringify({ iterations: 3 }) }).then((r) => r.json());
  const ltv = await fetch(`${base}/api/v1/jobs`, { method: 'POST', body: JSON.stringify({ kind: 'ltv_q_tuning', params: { axis_id: pkm.id, reference_id: star.id, lti_bandwidth_hz: 300 } }) }).then((r) => r.json());
  for (const id of [run.job_id, ltv.id]) {
    const j = await fetch(`${base}/api/v1/jobs/${id}?wait=60`).then((r) => r.json());
    if (j.status !== 'succeeded') throw new Error(`job ${id}: ${j.status} ${j.error ?? ''}`);
  }

  const browser = await chromium.launch({
    executablePath: chromiumPath,
    headless: true,
    args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  });
  const pages = [
    { name: 'index', path: '/reports', status: 200, text: 'Tuning history' },
    { name: 'axis-siso', path: `/reports/axes/${dai.id}`, status: 200, text: '176.08 Hz' },
    { name: 'axis-mimo', path: `/reports/axes/${pkm.id}`, status: 200, text: 'loop at a time' },
    { name: 'ilc-session', path: `/reports/ilc-sessions/${session.id}`, status: 200, text: 'Convergence' },
    { name: 'job-ltv-q-tuning', path: `/reports/jobs/${ltv.id}`, status: 200, text: 'Table II' },
    { name: 'not-found', path: '/reports/axes/987654', status: 404, text: 'There is no axis 987654' },
  ];
  for (const spec of pages) {
    const context = await browser.newContext({ viewport: { width: 1280, height: 900 } });
    const page = await context.newPage();
    const consoleErrors = [];
    page.on('console', (m) => { if (m.type() === 'error' && !(spec.status !== 200 && m.text().includes('404'))) consoleErrors.push(m.text()); });
    page.on('pageerror', (e) => consoleErrors.push(String(e)));
    const response = await page.goto(base + spec.path, { waitUntil: 'networkidle' });
    if (response.status() !== spec.status) fail(`${spec.name}: status ${response.status()} != ${spec.status}`);
    const body = await page.textContent('body');
    if (!body.includes(spec.text)) fail(`${spec.name}: page lacks "${spec.text}"`);
    if (spec.name === 'axis-siso' && body.includes('<b>') === false && (await page.$('main b'))) fail('user HTML was rendered, not escaped');
    // Every image loaded and decoded.
    const images = await page.$$eval('img', (imgs) => imgs.map((i) => ({ src: i.src, ok: i.complete && i.naturalWidth > 0, w: i.naturalWidth, h: i.naturalHeight })));
    for (const img of images) if (!img.ok) fail(`${spec.name}: image did not load: ${img.src}`);
    // Every same-origin link resolves.
    const links = await page.$$eval('a[href]', (as) => as.map((a) => a.href));
    for (const href of new Set(links)) {
      if (!href.startsWith(base)) continue;
      const r = await fetch(href, { redirect: 'follow' });
      if (r.status !== 200) fail(`${spec.name}: link ${href} answered ${r.status}`);
    }
    for (const e of consoleErrors) fail(`${spec.name}: console error: ${e}`);
    await page.screenshot({ path: join(artifacts, `report-${spec.name}.png`), fullPage: true });
    await page.emulateMedia({ media: 'print' });
    await page.screenshot({ path: join(artifacts, `report-${spec.name}-print.png`), fullPage: true });
    console.log(`ok ${spec.name}: ${images.length} images, ${new Set(links).size} links`);
    await context.close();
  }
  await browser.close();
}

try {
  await main();
} catch (e) {
  fail(String(e.stack ?? e));
} finally {
  daemon.kill('SIGTERM');
  await new Promise((r) => daemon.on('exit', r));
  rmSync(dir, { recursive: true, force: true });
}
console.log(failures === 0 ? 'all browser checks passed' : `${failures} browser check(s) failed`);
process.exit(failures === 0 ? 0 : 1);
