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
  const job = (kind, params) => fetch(`${base}/api/v1/jobs`, { method: 'POST', body: JSON.stringify({ kind, params }) }).then((r) => r.json());
  // Seed 000's pipeline on the double mass (reduced ΔF ranges) and seed 003's comparison on the piezo.
  const pipeline = await job('pipeline', { axis_id: dai.id, reference_id: t1.id, ilc_iterations: 4, d: [0, 8], m: [0, 12], n: [0, 3] });
  const piezo = await post('/axes', { name: 'piezo', preset: 'feng-piezo' });
  const tri = await post('/references', { name: 'triangle', sample_time: 1e-4, kind: 'triangle', period: 0.1, amplitude: 2e-6, periods: 2, delay: 0.01, dwell: 0.03 });
  const compare = await job('compare', { axis_id: piezo.id, methods: ['zpetc', 'noilc', 'basis_ls', 'mdi'], schedule: [{ reference_id: tri.id, iterations: 4 }] });
  // Seed 003's MDI-ILC as a tuning session on the virtual piezo, task by task.
  const tuning = await post(`/axes/${piezo.id}/tuning-sessions`, { method: 'mdi', stage: 'sim', estimator: 'least_squares' });
  const tuningRun = await fetch(`${base}/api/v1/tuning-sessions/${tuning.id}/run`, { method: 'POST', body: JSON.stringify({ schedule: [{ reference_id: tri.id, iterations: 4 }] }) }).then((r) => r.json());
  const results = {};
  for (const id of [run.job_id, ltv.id, pipeline.id, compare.id, tuningRun.job_id ?? tuningRun.id]) {
    let j = await fetch(`${base}/api/v1/jobs/${id}?wait=60`).then((r) => r.json());
    if (j.status === 'queued' || j.status === 'running') j = await fetch(`${base}/api/v1/jobs/${id}?wait=60`).then((r) => r.json());
    if (j.status !== 'succeeded') throw new Error(`job ${id}: ${j.status} ${j.error ?? ''}`);
    results[id] = j.result;
  }
  const controllerId = Object.values(results[pipeline.id].controller_ids).at(-1);  // basis + ΔF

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
    { name: 'job-pipeline', path: `/reports/jobs/${pipeline.id}`, status: 200, text: 'ΔF' },
    { name: 'job-compare', path: `/reports/jobs/${compare.id}`, status: 200, text: 'noilc' },
    { name: 'controller', path: `/reports/controllers/${controllerId}`, status: 200, text: 'Provenance' },
    { name: 'tuning-session', path: `/reports/tuning-sessions/${tuning.id}`, status: 200, text: 'θ' },
    { name: 'compare', path: `/reports/compare?controllers=${Object.values(results[compare.id].controller_ids).join(',')}&references=${tri.id}`, status: 200, text: 'side by side' },
    { name: 'history-filtered', path: `/reports?kind=pipeline&axis=${dai.id}`, status: 200, text: 'filtered by' },
    { name: 'history-bad-filter', path: '/reports?from=2026-02-30', status: 400, text: "The 'from' date must be a calendar day" },
    { name: 'not-found', path: '/reports/axes/987654', status: 404, text: 'There is no axis 987654' },
  ];
  for (const spec of pages) {
    const context = await browser.newContext({ viewport: { width: 1280, height: 900 } });
    const page = await context.newPage();
    const consoleErrors = [];
    page.on('console', (m) => { if (m.type() === 'error' && !(spec.status !== 200 && m.text().includes(`status of ${spec.status}`))) consoleErrors.push(m.text()); });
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

  // The history's filter form changes the listed rows (no JavaScript: a GET form).
  {
    const context = await browser.newContext({ viewport: { width: 1280, height: 900 } });
    const page = await context.newPage();
    await page.goto(base + '/reports', { waitUntil: 'networkidle' });
    const jobRows = () => page.$$eval('table[data-section="jobs"] tbody tr', (rows) => rows.filter((r) => r.querySelector('a')).length);
    const before = await jobRows();
    await page.fill('input[name="kind"]', 'compare');
    await Promise.all([page.waitForNavigation(), page.click('form.filters button[type="submit"]')]);
    const after = await jobRows();
    if (!page.url().includes('kind=compare')) fail(`filter form: URL ${page.url()} lacks kind=compare`);
    if (!(before >= 4 && after === 1)) fail(`filter form: jobs listed ${before} → ${after}, expected ≥ 4 → 1`);
    const kinds = await page.$$eval('table[data-section="jobs"] tbody tr td:nth-child(3)', (tds) => tds.map((t) => t.textContent));
    if (kinds.some((k) => k !== 'compare')) fail(`filter form: kinds listed ${kinds}`);
    console.log(`ok history filter: jobs ${before} → ${after}`);
    await context.close();
  }

  // A job's page refreshes while the job waits or runs, and shows the finished state by itself.
  {
    // A 10 s triangle (100 000 samples): each of these comparisons takes ~2 s (NOILC and MDI over
    // 8 iterations), and with one worker the second waits for the first.
    const long = await post('/references', { name: 'long triangle', sample_time: 1e-4, kind: 'triangle', period: 0.1, amplitude: 2e-6, periods: 100, delay: 0.01, dwell: 0.03 });
    const slow = { axis_id: piezo.id, methods: ['noilc', 'mdi_ls'], schedule: [{ reference_id: long.id, iterations: 8 }] };
    const busy = [(await job('compare', slow)).id];
    const queued = await job('compare', slow);
    const context = await browser.newContext({ viewport: { width: 1280, height: 900 } });
    const page = await context.newPage();
    await page.goto(`${base}/reports/jobs/${queued.id}`, { waitUntil: 'load' });
    const first = await page.textContent('body');
    const refreshes = (await page.$('meta[http-equiv="refresh"]')) !== null;
    if (!/queued|running/.test(first) || !refreshes) fail(`running job page: not shown as waiting/refreshing (refresh ${refreshes}: ${first.replace(/\s+/g, " ").slice(0, 300)})`);
    let finished = false;
    for (let i = 0; i < 240 && !finished; i++) {
      await new Promise((r) => setTimeout(r, 500));
      try {
        finished = (await page.textContent('body')).includes('succeeded') && (await page.$('meta[http-equiv="refresh"]')) === null;
      } catch { /* the page is reloading itself */ }
    }
    if (!finished) fail('running job page: did not update to the finished state within 120 s');
    await page.screenshot({ path: join(artifacts, 'report-job-finished.png'), fullPage: true });
    console.log(`ok running job page: jobs ${busy} ahead, ${queued.id} waited and finished`);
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
