// Browser test of the live dashboard (ctest label `browser`): a short real training run
// (`wingman launch`: one learner and two worker processes over DDS), a dashboard subscribed to it,
// and Debian's chromium driven headless by playwright-core. Checks that the page loads without
// console errors, that the return curve gains points while training runs, that a killed worker
// turns to "lost" in the workers table, and saves a screenshot in the output folder.
//
//   node dashboard_test.mjs --wingman build/wingman --out DIR [--domain 91] [--keep]
import {chromium} from 'playwright-core';
import {spawn} from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';

const args = Object.fromEntries(process.argv.slice(2).reduce((acc, a, i, all) => {
  if (a.startsWith('--')) acc.push([a.slice(2), all[i + 1] && !all[i + 1].startsWith('--') ? all[i + 1] : true]);
  return acc;
}, []));
if (!args.wingman || !args.out) {
  console.error('usage: node dashboard_test.mjs --wingman BIN --out DIR [--domain N]');
  process.exit(2);
}
const domain = String(args.domain || 90 + (process.pid % 60));  // a DDS domain of its own
const out = path.resolve(args.out);
fs.mkdirSync(out, {recursive: true});
const work = fs.mkdtempSync(path.join(os.tmpdir(), 'wingman-browser-'));
const runDir = path.join(work, 'browser-run');
const children = [];
let failed = false;

function log(...m) {
  console.log('[browser-test]', ...m);
}
function check(ok, what) {
  log((ok ? 'ok   ' : 'FAIL ') + what);
  if (!ok) failed = true;
  return ok;
}
function start(name, argv) {
  const logFile = fs.openSync(path.join(out, name + '.log'), 'w');
  const child = spawn(args.wingman, argv, {stdio: ['ignore', logFile, logFile]});
  children.push(child);
  return child;
}
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
async function waitFor(what, fn, timeoutMs, everyMs = 250) {
  const t0 = Date.now();
  while (Date.now() - t0 < timeoutMs) {
    const v = await fn();
    if (v) return v;
    await sleep(everyMs);
  }
  throw new Error('timed out waiting for ' + what);
}

async function main() {
  const common = ['--set', `transport.domain_id=${domain}`];
  // A short, small real run: the default map, two workers, no restarts (a killed worker stays dead).
  start('launch', ['launch', '--workers', '2', '--envs-per-worker', '4', ...common,
    '--set', `run.dir=${work}`, '--set', 'run.name=browser-run',
    '--set', 'launch.restart_workers=false', '--set', 'launch.max_seconds=150',
    '--set', 'launch.target_success=0', '--set', 'launch.eval_period_s=1000']);
  const launchLog = path.join(runDir, 'logs', 'launch.log');
  const runId = await waitFor('the run id in logs/launch.log', () => {
    if (!fs.existsSync(launchLog)) return null;
    const m = fs.readFileSync(launchLog, 'utf8').match(/\(id ([^)]+)\)/);
    return m && m[1];
  }, 120000);
  log('run', runId, 'on DDS domain', domain);
  const urlFile = path.join(work, 'url');
  start('dashboard', ['dashboard', '--port', '0', '--url-file', urlFile, '--run-dir', runDir,
    '--run-id', runId, '--record', runDir, ...common]);
  const url = await waitFor('the dashboard URL', () =>
    fs.existsSync(urlFile) && fs.readFileSync(urlFile, 'utf8').trim(), 30000);
  log('dashboard at', url);

  const userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'wingman-chromium-'));
  // A fresh profile (--user-data-dir): playwright passes it for a persistent context.
  const browser = await chromium.launchPersistentContext(userDataDir, {
    headless: true,
    executablePath: '/usr/bin/chromium',
    viewport: {width: 1600, height: 1500},
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  });
  try {
    const page = await browser.newPage();
    const errors = [];
    page.on('console', (msg) => { if (msg.type() === 'error') errors.push(msg.text()); });
    page.on('pageerror', (e) => errors.push(String(e)));
    page.on('requestfailed', (r) => {
      if (!r.url().endsWith('/events')) errors.push('request failed: ' + r.url());
    });
    await page.goto(url, {waitUntil: 'load'});
    await waitFor('the live badge', () => page.locator('#connection.on').count(), 20000);

    // The return curve gains points while training runs.
    const points = () => page.evaluate(() => {
      const el = document.getElementById('chart-return');
      return el ? Number(el.dataset.points) : 0;
    });
    const first = await waitFor('the first points of the return curve', points, 180000, 500);
    log('return curve:', first, 'points');
    const later = await waitFor('more points on the return curve',
        async () => { const n = await points(); return n > first ? n : 0; }, 60000, 500);
    check(later > first, `the return curve gains points while training runs (${first} -> ${later})`);

    // Two workers alive; kill one; its row turns to "lost".
    const alive = () => page.locator('#workers tbody tr[data-state="alive"]').count();
    await waitFor('two alive workers', async () => (await alive()) >= 2, 60000);
    const snap = await (await fetch(url + 'api/snapshot')).json();
    const run = snap.runs.find((r) => r.id === runId);
    const victim = run.workers.find((w) => w.state === 'alive' && w.pid > 0);
    log('killing worker', victim.worker, 'pid', victim.pid);
    process.kill(victim.pid, 'SIGKILL');
    const t0 = Date.now();
    const lostRow = `#workers tbody tr[data-worker="${victim.worker}"][data-state="lost"]`;
    await waitFor('the killed worker shown lost', () => page.locator(lostRow).count(), 20000);
    check(true, `killed worker ${victim.worker} shown lost after ${((Date.now() - t0) / 1000).toFixed(1)} s`);
    check(await alive() >= 1, 'the other worker stays alive');

    await sleep(1500);  // one more redraw of the curves and the world
    const shot = path.join(out, 'dashboard.png');
    await page.screenshot({path: shot, fullPage: true});
    log('screenshot', shot);
    check(errors.length === 0, 'no console errors' + (errors.length ? ': ' + errors.join(' | ') : ''));
  } finally {
    await browser.close();
    fs.rmSync(userDataDir, {recursive: true, force: true});
  }
}

try {
  await main();
} catch (e) {
  check(false, String(e.stack || e));
} finally {
  for (const c of children.reverse()) {
    if (c.exitCode === null) c.kill('SIGTERM');
  }
  await sleep(2000);
  for (const c of children) if (c.exitCode === null) c.kill('SIGKILL');
  if (!args.keep) fs.rmSync(work, {recursive: true, force: true});
}
process.exit(failed ? 1 : 0);
