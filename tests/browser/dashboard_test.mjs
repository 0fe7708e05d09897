// Browser test of the live dashboard (ctest label `browser`): a short real training run
// (`wingman launch`: one learner and two worker processes over DDS on a DDS domain of the test's
// own, and the dashboard `wingman launch` starts for it), and Debian's chromium driven headless by
// playwright-core. Checks that the page loads without
// console errors, that the return curve gains points while training runs, the layout (a first row
// of validation success, return, env steps/s, updates/s and the workers; every other metric in
// sections that fold on a click and stay folded through live updates; no chart with both a count
// series and a 0-1 rate series), that the workers table shows a live worker's env steps/s, that a
// killed worker turns to "lost" in the workers table, and saves a screenshot in the output folder.
// Then a short `wingman launch` that flies a test tier at its end: its live dashboard shows the
// tier before the launcher ends, and `wingman dashboard` replaying the run shows it in the first row.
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
    '--set', 'launch.restart_workers=false', '--set', 'launch.max_seconds=150',
    '--set', 'train.budget=100000000', '--set', 'launch.target_success=0',
    // Periodic evaluations of 20 episodes every 8 s: the validation curve gets points.
    '--set', 'launch.eval_period_s=8', '--set', 'eval.episodes=20', '--set', 'eval.tiers=[]',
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

    // Each layout check reports its own failure; the run goes on to the next ones.
    await each('first row', () => checkFirstRow(page));
    await each('sections', () => checkSections(page));
    await each('scales', () => checkScales(page));
    await each('worker rates', () => checkWorkerRates(page));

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
    await page.locator('#sections .group[data-folded="false"]').first().scrollIntoViewIfNeeded();
    await page.screenshot({path: path.join(out, 'dashboard-sections.png'), timeout: 120000});
    await page.evaluate(() => window.scrollTo(0, 0));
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

  await testTiers();
}

async function each(what, fn) {
  try {
    await fn();
  } catch (e) {
    check(false, what + ': ' + e.message);
  }
}

// The chart's datasets as the page drew them: label and y values (a floating bar gives both ends).
function chartsOnPage(page, selector) {
  return page.evaluate((sel) => [...document.querySelectorAll(sel)].map((el) => {
    const chart = Chart.getChart(el.querySelector('canvas'));
    return {
      id: el.id,
      section: el.closest('.group') ? el.closest('.group').dataset.group : null,
      datasets: chart ? chart.data.datasets.map((d) => ({
        label: d.label,
        values: d.data.flatMap((p) => (p === null ? [] : Array.isArray(p) ? p :
            typeof p === 'object' ? [p.y] : [p])).filter((v) => Number.isFinite(v)),
      })) : [],
    };
  }), selector);
}

// The first row: validation success (with a validation series once an evaluation has run), the
// return, env steps/s and updates/s, each with points, and the workers table.
async function checkFirstRow(page) {
  const ids = ['chart-validation', 'chart-return', 'chart-env_steps_per_s', 'chart-updates_per_s'];
  const ready = async () => {
    const charts = await chartsOnPage(page, '#overview .chart');
    const byId = new Map(charts.map((c) => [c.id, c]));
    const missing = ids.filter((id) => !byId.has(id) ||
        !byId.get(id).datasets.some((d) => d.values.length > 0));
    const validation = byId.get('chart-validation');
    if (!validation || !validation.datasets.some((d) => /validation/.test(d.label) && d.values.length)) {
      missing.push('chart-validation (validation series)');
    }
    return missing.length ? null : charts;
  };
  // The first periodic evaluation comes launch.eval_period_s after the start.
  const charts = await waitFor('the first-row charts with data', ready, 60000, 500).catch(async (e) => {
    const have = (await chartsOnPage(page, '.chart')).map((c) => c.id + '(' + c.datasets.length + ')');
    throw new Error(e.message + '; charts on the page: ' + have.join(' '));
  });
  check(true, 'first row: ' + charts.map((c) => c.id.slice(6)).join(', '));
  const first = await page.evaluate(() => {
    const row = document.getElementById('overview');
    return row.contains(document.getElementById('workers')) &&
        [...row.querySelectorAll('.chart')].every((c) => !c.closest('.group'));
  });
  check(first, 'the workers table is in the first row, with the charts and outside the sections');
}

// Sections by name prefix: they exist, hold every chart not in the first row, and fold and unfold
// on a click; a folded section stays folded while the page takes live updates.
async function checkSections(page) {
  const groups = () => page.evaluate(() => [...document.querySelectorAll('#sections .group')].map((g) => ({
    name: g.dataset.group, folded: g.dataset.folded === 'true',
    // Folded means not shown: the body takes no space on the page.
    bodyHidden: !g.querySelector('.group-body').checkVisibility(),
    charts: g.querySelectorAll('.chart').length,
  })));
  const expected = ['episodes', 'learner', 'eval', 'inbox', 'workers'];
  const have = await waitFor('the sections ' + expected.join(', '), async () => {
    const g = await groups();
    return expected.every((n) => g.some((x) => x.name === n && x.charts > 0)) ? g : null;
  }, 30000, 500).catch(async (e) => {
    throw new Error(e.message + '; sections: ' + JSON.stringify(await groups()));
  });
  check(true, 'sections: ' + have.map((g) => `${g.name} (${g.charts}${g.folded ? ', folded' : ''})`).join(', '));
  const loose = await page.evaluate(() => [...document.querySelectorAll('.chart')]
      .filter((c) => !c.closest('#overview') && !c.closest('#sections .group')).map((c) => c.id));
  check(loose.length === 0, 'every chart is in the first row or in a section' + (loose.length ? ': ' + loose : ''));

  const toggle = (name) => page.locator(`#sections .group[data-group="${name}"] .group-toggle`).click();
  const state = async (name) => (await groups()).find((g) => g.name === name);
  const open = have.find((g) => !g.folded);
  if (!check(open !== undefined, 'a section is open')) return;
  await toggle(open.name);
  let s = await state(open.name);
  check(s.folded && s.bodyHidden, `a click folds section "${open.name}"`);
  // Live updates: points, ticks, redraws (every 0.5 s) go on; the section stays folded.
  const pointsBefore = await page.evaluate(() => Number(document.getElementById('chart-return').dataset.points));
  await waitFor('new points while the section is folded', async () =>
    (await page.evaluate(() => Number(document.getElementById('chart-return').dataset.points))) !== pointsBefore,
  30000, 500);
  s = await state(open.name);
  check(s.folded && s.bodyHidden, `section "${open.name}" stays folded through live updates`);
  await toggle(open.name);
  s = await state(open.name);
  check(!s.folded && !s.bodyHidden, `a second click unfolds section "${open.name}"`);
  const drawn = await waitFor(`the charts of "${open.name}" drawn after unfolding`, async () => {
    const charts = await chartsOnPage(page, `#sections .group[data-group="${open.name}"] .chart`);
    return charts.length && charts.every((c) => c.datasets.some((d) => d.values.length)) ? charts.length : 0;
  }, 10000, 250);
  check(drawn > 0, `section "${open.name}" shows its ${drawn} charts with data again`);
  const folded = have.find((g) => g.folded);
  if (folded) {
    await toggle(folded.name);
    s = await state(folded.name);
    check(!s.folded && !s.bodyHidden, `a click unfolds section "${folded.name}", folded at first`);
  }
}

// The units, judged here from the names and the values, not from the page's own rules: a series
// is a rate when its values lie in [0, 1] and its name says rate or success, or when they lie in
// [0, 1] and are not all whole; a count when its values are whole numbers, some above 1.
function unitOfSeries(d) {
  const v = d.values;
  if (!v.length) return null;
  const inUnit = v.every((x) => x >= 0 && x <= 1);
  const whole = v.every((x) => Number.isInteger(x));
  if (inUnit && (/rate|success/i.test(d.label) || !whole)) return 'rate';
  if (whole && v.some((x) => x > 1)) return 'count';
  return null;
}

async function checkScales(page) {
  const charts = await chartsOnPage(page, '.chart');
  let counts = 0, rates = 0;
  const mixed = [];
  for (const c of charts) {
    const units = new Set(c.datasets.map(unitOfSeries).filter((u) => u));
    counts += units.has('count');
    rates += units.has('rate');
    if (units.has('count') && units.has('rate')) mixed.push(c.id);
  }
  // Not vacuous: the page has charts of counts (the validation outcomes, the inbox) and of rates.
  check(counts > 0 && rates > 0, `charts of counts (${counts}) and of rates (${rates}) are on the page`);
  check(mixed.length === 0, `no chart has both a count and a rate series (${charts.length} charts)` +
      (mixed.length ? ': ' + mixed.join(', ') : ''));
}

// The workers table's env steps/s of every live worker whose counter advances: above 0 in every
// one of several readings a tick apart (from the second reading it steps in on), and of the order of the rate its env steps counter gives
// over the readings (within a factor of 4; over at least four readings).
async function checkWorkerRates(page) {
  const read = () => page.evaluate(() => {
    const heads = [...document.querySelectorAll('#workers thead th')].map((th) => th.textContent.trim());
    const col = (name) => heads.indexOf(name);
    const num = (td) => Number(td.textContent.replace(/,/g, ''));
    return [...document.querySelectorAll('#workers tbody tr[data-state="alive"]')].map((tr) => ({
      worker: tr.dataset.worker, rate: num(tr.children[col('steps/s')]),
      steps: num(tr.children[col('env steps')]), at: performance.now() / 1000,
    }));
  });
  const readings = [];
  for (let i = 0; i < 10; ++i) {
    readings.push(await read());
    await sleep(600);
  }
  const workers = [...new Set(readings.flat().map((r) => r.worker))];
  let checked = 0;
  for (const w of workers) {
    // A worker that came up during the readings has a rate once the dashboard has heard it step
    // (its counter went on between two readings): its readings count from then on.
    const all = readings.map((rs) => rs.find((r) => r.worker === w)).filter((r) => r);
    const first = all.findIndex((r, i) => i > 0 && r.steps > all[i - 1].steps && all[i - 1].steps > 0);
    const rows = first < 0 ? [] : all.slice(first);
    if (rows.length < 2 || rows[rows.length - 1].steps <= rows[0].steps) continue;
    ++checked;
    const counter = (rows[rows.length - 1].steps - rows[0].steps) / (rows[rows.length - 1].at - rows[0].at);
    const shown = rows.map((r) => r.rate).sort((a, b) => a - b);
    const median = shown[Math.floor(shown.length / 2)];
    check(shown[0] > 0, `worker ${w}: steps/s above 0 in all ${rows.length} readings (lowest ${shown[0]})`);
    // The counter's rate over one or two ticks of a worker that has just begun to step says
    // little (its first heartbeats come in bursts on a busy machine): the order is checked over
    // three ticks or more.
    if (rows.length < 4) continue;
    check(median > counter / 4 && median < counter * 4,
        `worker ${w}: steps/s ${median} (median) is of the order of its counter's ${counter.toFixed(0)}/s`);
  }
  check(checked > 0, `live workers with an advancing env steps counter: ${checked}`);
}

// A short `wingman launch` that ends by itself and flies one test tier at its end: its dashboard
// shows the tier while the launcher still runs (the tiers are flown before the dashboard is
// stopped), with the success summary.json gives. Then `wingman dashboard` replays the finished
// run: the first row shows the tier with the baselines.
async function testTiers() {
  const tierDomain = String(100 + ((Number(domain) - 100 + 1) % 60));
  const launch = start('tier-launch', ['launch', '--workers', '1', '--envs-per-worker', '4',
    '--set', `transport.domain_id=${tierDomain}`, '--set', `run.dir=${work}`,
    '--set', 'run.name=tier-run', '--set', 'dashboard.port=0', '--set', 'launch.max_seconds=200',
    '--set', 'train.budget=20000', '--set', 'launch.target_success=0',
    '--set', 'launch.eval_period_s=1000', '--set', 'eval.episodes=20', '--set', 'eval.tiers=[T2]',
    '--set', 'replay.n_step=1']);
  const tierDir = path.join(work, 'tier-run');
  const launchLog = path.join(tierDir, 'logs', 'launch.log');
  const liveUrl = await waitFor('the tier run\'s dashboard URL', () => {
    if (launch.exitCode !== null) throw new Error('wingman launch exited with ' + launch.exitCode);
    if (!fs.existsSync(launchLog)) return null;
    const m = fs.readFileSync(launchLog, 'utf8').match(/dashboard: (http:\/\/\S+)/);
    return m && m[1];
  }, 60000);
  const userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'wingman-chromium-'));
  const browser = await chromium.launchPersistentContext(userDataDir, {
    headless: true, executablePath: '/usr/bin/chromium', viewport: {width: 1600, height: 1200},
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--no-first-run'],
  });
  const tierBar = async (page) => {
    const c = (await chartsOnPage(page, '#chart-tiers'))[0];
    return c && c.datasets.some((d) => d.label === 'policy' && d.values.length === 1) ? c : null;
  };
  try {
    const live = await browser.newPage();
    await live.goto(liveUrl, {waitUntil: 'load'});
    const shown = await waitFor('the test tier on the live dashboard', async () => {
      if (launch.exitCode !== null) return 'exited';
      return tierBar(live);
    }, 240000, 250);
    check(shown !== 'exited', 'the live dashboard shows the test tier before wingman launch ends');
    await waitFor('the tier run to finish', () => launch.exitCode !== null || launch.signalCode !== null,
        120000, 500);
    if (!check(launch.exitCode === 0, `wingman launch with a test tier exits 0 (${launch.exitCode})`)) return;
    const summary = JSON.parse(fs.readFileSync(path.join(tierDir, 'summary.json'), 'utf8'));
    if (!check(Array.isArray(summary.test_tiers) && summary.test_tiers.length === 1,
        'the run wrote its test tier to summary.json')) return;
    if (shown !== 'exited') {
      const value = shown.datasets.find((d) => d.label === 'policy').values[0];
      check(Math.abs(value - summary.test_tiers[0].success_rate) < 1e-9,
          `the live tiers chart shows T2's success ${value.toFixed(3)} (summary.json)`);
    }

    const urlFile = path.join(work, 'replay.url');
    const dash = start('replay-dashboard', ['dashboard', '--run-dir', tierDir, '--no-dds', '--port', '0',
      '--url-file', urlFile]);
    try {
      const url = await waitFor('the replay dashboard URL', () =>
        (fs.existsSync(urlFile) ? fs.readFileSync(urlFile, 'utf8').trim() : null), 30000);
      const page = await browser.newPage();
      const errors = [];
      page.on('pageerror', (e) => errors.push(String(e)));
      await page.goto(url, {waitUntil: 'load'});
      const tiers = await waitFor('the test tiers chart with its bar', () => tierBar(page), 30000, 500);
      const policy = tiers.datasets.find((d) => d.label === 'policy').values[0];
      check(Math.abs(policy - summary.test_tiers[0].success_rate) < 1e-9,
          `the replayed tiers chart shows T2's success ${policy.toFixed(3)} (summary.json)`);
      check(tiers.datasets.some((d) => d.label === 'straight') && tiers.datasets.some((d) => d.label === 'avoider'),
          'the tiers chart shows the baselines');
      check(await page.evaluate(() => document.querySelector('#overview-charts #chart-tiers') !== null),
          'the tiers chart is in the first row');
      await checkScales(page);
      await page.screenshot({path: path.join(out, 'dashboard-tiers.png'), timeout: 120000});
      check(errors.length === 0, 'no page errors on the replay' + (errors.length ? ': ' + errors.join(' | ') : ''));
    } finally {
      dash.kill('SIGTERM');
    }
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
