// Browser test of the live dashboard (ctest label `browser`): a short real training run
// (`wingman launch`: one learner and two worker processes over DDS on a DDS domain of the test's
// own, and the dashboard `wingman launch` starts for it), and Debian's chromium driven headless by
// playwright-core. Checks that the page loads without
// console errors, that the return curve gains points while training runs, that a killed worker
// turns to "lost" in the workers table, and saves a screenshot in the output folder.
//
// Bounded: every wait has a timeout and the run's wall budget is launch.max_seconds.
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
// A DDS domain of its own, fresh for each run (100..159: no other Wingman test uses them), so that
// shared-memory ports a killed worker of an earlier run left behind are not reused.
const domain = String(args.domain || 100 + (process.pid % 60));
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
  // A process group of its own: whatever happens, the whole run can be stopped at the end.
  const child = spawn(args.wingman, argv, {stdio: ['ignore', logFile, logFile], detached: true});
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
  // A short, small real run: two workers, no restarts (a killed worker stays dead), a budget in
  // env steps large enough that training outlasts the checks, a wall budget that bounds the test.
  // The dashboard is the one `wingman launch` starts (on a free port: dashboard.port=0).
  const launch = start('launch', ['launch', '--workers', '2', '--envs-per-worker', '4',
    '--set', `transport.domain_id=${domain}`, '--set', `run.dir=${work}`,
    '--set', 'run.name=browser-run', '--set', 'dashboard.port=0',
    '--set', 'launch.restart_workers=false', '--set', 'launch.max_seconds=100',
    '--set', 'train.budget=100000000', '--set', 'launch.target_success=0',
    '--set', 'launch.eval_period_s=1000', '--set', 'eval.episodes=20', '--set', 'eval.tiers=[]',
    // Workers send one-step transitions over DDS: the learner refuses n-step returns there.
    '--set', 'replay.n_step=1']);
  const launchLog = path.join(runDir, 'logs', 'launch.log');
  const runId = await waitFor('the run id in logs/launch.log', () => {
    if (launch.exitCode !== null) throw new Error('wingman launch exited with ' + launch.exitCode);
    if (!fs.existsSync(launchLog)) return null;
    const m = fs.readFileSync(launchLog, 'utf8').match(/\(id ([^)]+)\)/);
    return m && m[1];
  }, 30000);
  log('run', runId, 'on DDS domain', domain);
  // wingman launch prints the dashboard's URL, which the dashboard writes to <run>/dashboard.url.
  const url = await waitFor('the dashboard URL in logs/launch.log', () => {
    const m = fs.readFileSync(launchLog, 'utf8').match(/dashboard: (http:\/\/\S+)/);
    return m && m[1];
  }, 30000);
  check(url === fs.readFileSync(path.join(runDir, 'dashboard.url'), 'utf8').trim(),
      'wingman launch prints the URL the dashboard serves (' + url + ')');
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
    const first = await waitFor('the first points of the return curve', points, 90000, 500)
        .catch((e) => {  // say whether the run itself trained (DDS discovery) or only the page failed
          const learner = fs.readFileSync(path.join(runDir, 'logs', 'learner.log'), 'utf8').trim().split('\n');
          throw new Error(e.message + '; the learner last said: ' + learner[learner.length - 1]);
        });
    log('return curve:', first, 'points');
    const later = await waitFor('more points on the return curve',
        async () => { const n = await points(); return n > first ? n : 0; }, 60000, 500);
    check(later > first, `the return curve gains points while training runs (${first} -> ${later})`);

    // Two workers alive; kill one; its row turns to "lost".
    const alive = () => page.locator('#workers tbody tr[data-state="alive"]').count();
    await waitFor('two alive workers', async () => (await alive()) >= 2, 60000);
    const snap = await (await fetch(url + 'api/snapshot')).json();
    const run = snap.runs.find((r) => r.id === runId);
    // The world view's data: the map's buildings, and recent episodes with their flown path and
    // their scenario's planned FM² path and master path (sent by the workers).
    check(run.world && run.world.buildings.length > 0, `the world has the map's buildings (${run.world ? run.world.buildings.length : 0})`);
    const withPaths = run.recent.filter((e) => e.path.length >= 6 && e.planned_path.length >= 6 &&
        e.master_path.length >= 6);
    check(withPaths.length > 0, `recent episodes carry flown, planned and master paths (${withPaths.length}/${run.recent.length})`);
    const victim = run.workers.find((w) => w.state === 'alive' && w.pid > 0);
    log('killing worker', victim.worker, 'pid', victim.pid);
    process.kill(victim.pid, 'SIGKILL');
    const t0 = Date.now();
    const lostRow = `#workers tbody tr[data-worker="${victim.worker}"][data-state="lost"]`;
    // dashboard.lost_after_s is 3 s; "within a few seconds" is given 10 s here.
    await waitFor('the killed worker shown lost within 10 s', () => page.locator(lostRow).count(), 10000);
    check(true, `killed worker ${victim.worker} shown lost after ${((Date.now() - t0) / 1000).toFixed(1)} s`);
    check(await alive() >= 1, 'the other worker stays alive');

    await sleep(1500);  // one more redraw of the curves and the world
    const shot = path.join(out, 'dashboard.png');
    // The viewport only, with time to spare: with software GL on a loaded 2-core machine the live
    // page can take longer than Playwright's default 30 s to give a frame (seen once in CI).
    await page.screenshot({path: shot, timeout: 120000});
    check(fs.statSync(shot).size > 10000, 'screenshot saved: ' + shot);
    check(errors.length === 0, 'no console errors' + (errors.length ? ': ' + errors.join(' | ') : ''));
  } finally {
    await browser.close();
    fs.rmSync(userDataDir, {recursive: true, force: true});
  }
  // Ctrl-C's path: SIGTERM to the launcher stops the learner, the workers and the dashboard.
  launch.kill('SIGTERM');
  await waitFor('wingman launch to stop', () => launch.exitCode !== null || launch.signalCode !== null,
      90000, 250).catch(() => {});
  check(launch.exitCode === 0, `wingman launch stops cleanly on SIGTERM (exit ${launch.exitCode})`);
  check(fs.existsSync(path.join(runDir, 'summary.json')), 'the run wrote summary.json');
  const dashLog = fs.readFileSync(path.join(runDir, 'logs', 'launch.log'), 'utf8');
  check(!/dashboard.*(did not stop|exited)/.test(dashLog), 'the dashboard ran until the launcher stopped it');
}

try {
  await main();
} catch (e) {
  check(false, String(e.stack || e));
} finally {
  // SIGTERM to `wingman launch` alone: it stops the learner, the workers and the dashboard.
  for (const c of children) if (c.exitCode === null && c.signalCode === null) c.kill('SIGTERM');
  const t0 = Date.now();
  while (children.some((c) => c.exitCode === null && c.signalCode === null) && Date.now() - t0 < 60000) {
    await sleep(250);
  }
  for (const c of children) {
    try {
      process.kill(-c.pid, 'SIGKILL');  // anything left of its process group
    } catch (e) {  // the group is gone: nothing left
    }
  }
  if (fs.existsSync(path.join(runDir, 'logs'))) {  // keep the run's logs next to the screenshot
    fs.cpSync(path.join(runDir, 'logs'), path.join(out, 'run-logs'), {recursive: true});
  }
  if (!args.keep) fs.rmSync(work, {recursive: true, force: true});
}
process.exit(failed ? 1 : 0);
