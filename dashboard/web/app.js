// The page: one EventSource on /events. A "snapshot" (re)builds the state of every run; "points"
// append to curves; "run" announces a run or its live flag; "world" sets a run's map; "tick"
// carries the workers tables and the recent flown paths; "tiers" gives a finished run's test
// tiers. Curves redraw at most twice a second.
'use strict';

const state = {
  runs: new Map(),      // run id -> {id, live, series: Map, t0, workers, recent, world, ...}
  selected: new Set(),  // runs overlaid on the charts
  userChoice: new Set(),  // runs the user deselected (not re-selected automatically)
  dirty: true,
};
const charts = new Charts(document.getElementById('overview-charts'), document.getElementById('sections'));
charts.onUnfold = () => {  // an opened section shows its curves at once, not at the next tick
  state.dirty = false;
  charts.redraw(state.runs, state.selected);
};
const worldView = new WorldView(document.getElementById('world'), document.getElementById('world-note'));
const MAX_AUTO_SELECTED = 4;
// Points kept per series on the page; beyond it every other older point is dropped (2:1, like
// the server's max_points), so a long run at hundreds of episodes per second stays light.
const MAX_KEPT_POINTS = 8000;
const WORLD_REDRAW_MS = 2000;  // new flown paths are drawn at most this often

function thin(s) {
  const keep = (a) => a.filter((_, i) => i % 2 === 0 || i === a.length - 1);
  s.x = keep(s.x);
  s.t = keep(s.t);
  s.v = keep(s.v);
}

function seriesKey(name, worker) {
  return name + '|' + worker;
}

function ensureRun(id) {
  let run = state.runs.get(id);
  if (!run) {
    run = {id, live: true, series: new Map(), t0: Infinity, workers: [], recent: [], world: null,
           episodes: 0, env_steps: 0, outcomes: {}, tiers: []};
    state.runs.set(id, run);
    if (!state.userChoice.has(id) && state.selected.size < MAX_AUTO_SELECTED) state.selected.add(id);
    renderRunPicker();
  }
  return run;
}

function loadSnapshot(snap) {
  state.runs.clear();
  for (const r of snap.runs) {
    const run = ensureRun(r.id);
    run.live = r.live;
    run.episodes = r.episodes;
    run.env_steps = r.env_steps;
    run.outcomes = r.outcomes;
    run.workers = r.workers;
    run.recent = r.recent;
    run.world = r.world;
    run.tiers = r.test_tiers || [];
    for (const s of r.series) {
      run.series.set(seriesKey(s.name, s.worker), {name: s.name, worker: s.worker, x: s.x, t: s.t, v: s.v});
      if (s.t.length) run.t0 = Math.min(run.t0, s.t[0]);
    }
  }
  renderRunPicker();
  renderWorkers();
  renderSummary();
  renderWorld();
  state.dirty = true;
}

function addPoints(msg) {
  const run = ensureRun(msg.run);
  for (const [name, worker, x, t, v] of msg.p) {
    const k = seriesKey(name, worker);
    let s = run.series.get(k);
    if (!s) {
      s = {name, worker, x: [], t: [], v: []};
      run.series.set(k, s);
    }
    s.x.push(x);
    s.t.push(t);
    s.v.push(v);
    if (s.v.length > MAX_KEPT_POINTS) thin(s);
    if (t < run.t0) run.t0 = t;
  }
  if (state.selected.has(run.id)) state.dirty = true;
}

function onTick(tick) {
  for (const [id, t] of Object.entries(tick)) {
    const run = ensureRun(id);
    run.workers = t.workers;
    run.episodes = t.episodes;
    run.env_steps = t.env_steps;
    run.outcomes = t.outcomes;
    if (t.recent) {
      run.recent = t.recent;
      if (id === worldRunId()) renderWorldSoon();
    }
  }
  renderWorkers();
  renderSummary();
}

function renderRunPicker() {
  const box = document.getElementById('runs');
  box.replaceChildren();
  const ids = [...state.runs.keys()];
  ids.forEach((id, i) => {
    const label = document.createElement('label');
    const cb = document.createElement('input');
    cb.type = 'checkbox';
    cb.checked = state.selected.has(id);
    cb.dataset.run = id;
    cb.addEventListener('change', () => {
      if (cb.checked) state.selected.add(id); else state.selected.delete(id);
      state.userChoice.add(id);
      state.dirty = true;
      renderWorkers();
      renderSummary();
    });
    const sw = document.createElement('span');
    sw.className = 'swatch';
    sw.style.background = RUN_COLOURS[i % RUN_COLOURS.length];
    const run = state.runs.get(id);
    label.append(cb, sw, document.createTextNode(id + (run.live ? '' : ' (finished)')));
    box.appendChild(label);
  });
  const pick = document.getElementById('world-run');
  const current = pick.value;
  pick.replaceChildren(...ids.map((id) => new Option(id, id)));
  if (ids.includes(current)) pick.value = current;
}

const fmt = (v, digits = 0) => (v === null || v === undefined ? '–' :
    Number(v).toLocaleString('en-US', {maximumFractionDigits: digits, minimumFractionDigits: digits}));

// The workers table's columns (index.html's header), named on each cell.
const WORKER_FIELDS = ['run', 'worker', 'state', 'heartbeat_age_s', 'env_steps', 'episodes',
  'env_steps_per_s', 'policy_version', 'policy_lag', 'samples_sent', 'samples_lost',
  'samples_rejected', 'publish_failures'];

function renderWorkers() {
  const body = document.querySelector('#workers tbody');
  const rows = [];
  for (const run of state.runs.values()) {
    if (!state.selected.has(run.id)) continue;
    for (const w of run.workers) {
      const tr = document.createElement('tr');
      tr.dataset.run = run.id;
      tr.dataset.worker = w.worker;
      tr.dataset.state = w.state;
      const age = w.heartbeat_age_s === null ? '–' : fmt(w.heartbeat_age_s, 1) + ' s ago';
      const cells = [run.id, w.worker, null, age, fmt(w.env_steps), fmt(w.episodes),
        fmt(w.env_steps_per_s), fmt(w.policy_version), fmt(w.policy_lag), fmt(w.samples_sent),
        fmt(w.samples_lost), fmt(w.samples_rejected), fmt(w.publish_failures)];
      cells.forEach((c, i) => {
        const td = document.createElement('td');
        td.dataset.field = WORKER_FIELDS[i];
        if (i === 2) {
          td.className = 'state';
          const badge = document.createElement('span');
          badge.className = w.state;
          badge.textContent = w.state;
          td.appendChild(badge);
        } else {
          td.textContent = c;
        }
        tr.appendChild(td);
      });
      rows.push(tr);
    }
  }
  body.replaceChildren(...rows);
}

function renderSummary() {
  const box = document.getElementById('summary');
  const cards = [];
  for (const run of state.runs.values()) {
    if (!state.selected.has(run.id)) continue;
    const mean = run.series.get(seriesKey('return_mean', -1));
    const goal = run.series.get(seriesKey('rate_goal', -1));
    const validation = run.series.get(seriesKey('eval.success_rate', -1));
    const last = (s) => (s && s.v.length ? s.v[s.v.length - 1] : null);
    const alive = run.workers.filter((w) => w.state === 'alive').length;
    const stats = [
      ['env steps', fmt(run.env_steps)], ['episodes', fmt(run.episodes)],
      ['return (mean)', fmt(last(mean), 2)], ['goal rate', goal ? fmt(100 * last(goal), 1) + '%' : '–'],
      ['validation success', validation ? fmt(100 * last(validation), 1) + '%' : '–'],
      ['workers alive', run.live ? alive + ' / ' + run.workers.length : 'finished'],
    ];
    for (const [label, value] of stats) {
      const d = document.createElement('div');
      d.className = 'stat';
      d.innerHTML = '<div class="run"></div><b></b> <span></span>';
      d.children[0].textContent = run.id;
      d.children[1].textContent = value;
      d.children[2].textContent = label;
      cards.push(d);
    }
  }
  box.replaceChildren(...cards);
}

function worldRunId() {
  return document.getElementById('world-run').value || [...state.runs.keys()][0];
}

function renderWorld() {
  const run = state.runs.get(worldRunId());
  worldView.set(run ? run.world : null, run ? run.recent : []);
  state.worldDrawnAt = Date.now();
}

// Rebuilding the 3D scene for every tick would keep a software-rendered page busy.
function renderWorldSoon() {
  if (state.worldTimer) return;
  const wait = Math.max(0, (state.worldDrawnAt || 0) + WORLD_REDRAW_MS - Date.now());
  state.worldTimer = setTimeout(() => {
    state.worldTimer = null;
    renderWorld();
  }, wait);
}

function connect() {
  const badge = document.getElementById('connection');
  const source = new EventSource('/events');
  source.onopen = () => {
    badge.textContent = 'live';
    badge.className = 'badge on';
  };
  source.onerror = () => {  // EventSource reconnects by itself; the server resends a snapshot
    badge.textContent = 'reconnecting';
    badge.className = 'badge off';
  };
  source.addEventListener('snapshot', (e) => loadSnapshot(JSON.parse(e.data)));
  source.addEventListener('points', (e) => addPoints(JSON.parse(e.data)));
  source.addEventListener('tick', (e) => onTick(JSON.parse(e.data)));
  source.addEventListener('run', (e) => {
    const msg = JSON.parse(e.data);
    const run = ensureRun(msg.run);
    if (msg.live !== undefined) {
      run.live = msg.live;
      renderRunPicker();
    }
  });
  source.addEventListener('tiers', (e) => {
    const msg = JSON.parse(e.data);
    ensureRun(msg.run).tiers = msg.tiers;
    state.dirty = true;
  });
  source.addEventListener('world', (e) => {
    const msg = JSON.parse(e.data);
    ensureRun(msg.run).world = msg.world;
    if (msg.run === worldRunId()) renderWorld();
  });
}

document.getElementById('x-axis').addEventListener('change', (e) => {
  charts.setXAxis(e.target.value);
  state.dirty = true;
});
document.getElementById('world-run').addEventListener('change', renderWorld);
setInterval(() => {
  if (!state.dirty) return;
  state.dirty = false;
  charts.redraw(state.runs, state.selected);
}, 500);
connect();
