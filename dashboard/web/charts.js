// Curves: one Chart.js line chart per panel, created when a run first has one of its series.
// Every selected run is overlaid on the same axes (colour = run). Whatever series a run sends
// that no panel claims gets a panel of its own, so new learner metrics show without a page change.
'use strict';

const RUN_COLOURS = ['#1f6fd1', '#d1551f', '#2e9d4f', '#8a56c9', '#c9a21f', '#1fb3c9', '#c91f7a'];
const OUTCOME_COLOURS = {
  goal: '#2e9d4f', collision: '#d43d3d', timeout: '#e59b1a', out_of_map: '#8a56c9',
};
const MAX_DRAWN_POINTS = 2000;  // per dataset; longer series are drawn with a stride

// Panels in page order. `names` lists series exactly; `match` claims names by pattern.
const PANELS = [
  {id: 'return', title: 'Episode return: rolling mean ± std', band: true},
  {id: 'rates', title: 'Outcome rates (rolling window)', rates: true, ymin: 0, ymax: 1},
  {id: 'loss', title: 'Loss', match: (n) => /loss/.test(n)},
  {id: 'value', title: 'Mean Q / entropy', match: (n) => /(^|_)q(_|$)|q_mean|mean_q|entropy/.test(n)},
  {id: 'ppo', title: 'KL and clip fraction', match: (n) => /(^|_)kl($|_)|approx_kl|clip/.test(n)},
  {id: 'epsilon', title: 'ε (exploration)', match: (n) => /epsilon/.test(n)},
  {id: 'updates', title: 'Learner updates/s', names: ['updates_per_s']},
  {id: 'steps', title: 'Env steps/s: total and per worker', names: ['env_steps_per_s'], workers: true},
  {id: 'lag', title: 'Policy lag per worker (versions)', names: ['policy_lag'], workers: true},
  {id: 'replay', title: 'Replay fill', match: (n) => /replay/.test(n)},
  {id: 'episode', title: 'Episode length and min separation', names: ['episode_length', 'min_separation']},
];
// Series drawn by the band panel, or kept only for the tables.
const HIDDEN = new Set(['episode_return', 'return_mean', 'return_std']);

function panelIdFor(name, worker) {
  if (HIDDEN.has(name)) return name === 'return_mean' ? 'return' : null;
  if (name.startsWith('rate_')) return 'rates';
  for (const p of PANELS) {
    if (p.band || p.rates) continue;
    if (worker >= 0 && !p.workers) continue;
    if ((p.names && p.names.includes(name)) || (p.match && p.match(name))) return p.id;
  }
  // Grouped by prefix: "inbox.batches" and "inbox.queued" share the panel "inbox".
  const group = name.includes('.') ? name.slice(0, name.indexOf('.')) : name;
  return 'auto:' + group + (worker >= 0 ? ':w' : '');
}

class Charts {
  constructor(container) {
    this.container = container;
    this.charts = new Map();  // panel id -> {chart, el, panel}
    this.xAxis = 'steps';
  }

  setXAxis(axis) {
    this.xAxis = axis;
  }

  panel(id) {
    let entry = this.charts.get(id);
    if (entry) return entry;
    let panel = PANELS.find((p) => p.id === id);
    if (!panel) {
      const [, name, perWorker] = id.split(':');
      panel = {id, title: name + (perWorker ? ' per worker' : ''), auto: true};
    }
    const el = document.createElement('div');
    el.className = 'chart';
    el.id = 'chart-' + id.replace(/[^a-zA-Z0-9_-]/g, '_');
    el.dataset.points = '0';
    const h = document.createElement('h3');
    h.textContent = panel.title;
    const box = document.createElement('div');
    box.className = 'canvas-box';
    const canvas = document.createElement('canvas');
    box.appendChild(canvas);
    el.append(h, box);
    // Keep the page order of PANELS; automatic panels go last.
    const order = (pid) => {
      const i = PANELS.findIndex((p) => p.id === pid);
      return i < 0 ? PANELS.length : i;
    };
    const later = [...this.charts.values()].filter((e) => order(e.panel.id) > order(id));
    later.sort((a, b) => order(a.panel.id) - order(b.panel.id));
    const next = later[0];
    this.container.insertBefore(el, next ? next.el : null);
    const chart = new Chart(canvas.getContext('2d'), {
      type: 'line',
      data: {datasets: []},
      options: {
        animation: false,
        parsing: false,
        normalized: true,
        responsive: true,
        maintainAspectRatio: false,
        elements: {point: {radius: 0}, line: {borderWidth: 1.5, tension: 0}},
        interaction: {mode: 'nearest', axis: 'x', intersect: false},
        plugins: {
          legend: {labels: {boxWidth: 12, filter: (item) => !item.text.endsWith('\u200b')}},
          tooltip: {filter: (item) => !item.dataset.label.endsWith('\u200b')},
        },
        scales: {
          x: {type: 'linear', title: {display: true, text: 'env steps'}},
          y: {min: panel.ymin, max: panel.ymax},
        },
      },
    });
    entry = {chart, el, panel};
    this.charts.set(id, entry);
    return entry;
  }

  // Rebuilds every chart's datasets from the runs' series (selected runs only).
  redraw(runs, selected) {
    const datasets = new Map();  // panel id -> datasets
    const push = (id, ds) => {
      if (!datasets.has(id)) datasets.set(id, []);
      datasets.get(id).push(ds);
    };
    const runIds = [...runs.keys()];
    for (const run of runs.values()) {
      if (!selected.has(run.id)) continue;
      const runIndex = runIds.indexOf(run.id);
      const colour = RUN_COLOURS[runIndex % RUN_COLOURS.length];
      const xOf = this.xFunction(run);
      let shade = 0;
      for (const s of run.series.values()) {
        const id = panelIdFor(s.name, s.worker);
        if (!id) continue;
        if (id === 'return') {
          this.bandDatasets(run, colour, xOf).forEach((ds) => push(id, ds));
          continue;
        }
        const label = (selected.size > 1 ? run.id + ' ' : '') + s.name +
            (s.worker >= 0 ? ' w' + s.worker : '');
        const outcome = s.name.startsWith('rate_') ? s.name.slice(5) : null;
        const c = outcome ? OUTCOME_COLOURS[outcome] || colour : shadeOf(colour, shade++);
        push(id, {
          label, data: points(s, xOf), borderColor: c, backgroundColor: c,
          borderDash: outcome && runIndex > 0 ? [6, 3] : (s.worker >= 0 ? [] : undefined),
          borderWidth: s.worker >= 0 ? 1 : 2,
        });
      }
    }
    for (const [id, ds] of datasets) {
      const {chart, el} = this.panel(id);
      chart.data.datasets = ds;
      chart.options.scales.x.title.text = this.xAxis === 'steps' ? 'env steps' : 'wall time (min)';
      chart.update('none');
      el.dataset.points = String(ds.reduce((n, d) => n + d.data.length, 0));
    }
    // Panels whose runs were all deselected keep their frame but lose their curves.
    for (const [id, entry] of this.charts) {
      if (!datasets.has(id)) {
        entry.chart.data.datasets = [];
        entry.chart.update('none');
        entry.el.dataset.points = '0';
      }
    }
  }

  xFunction(run) {
    if (this.xAxis === 'steps') return (s, i) => s.x[i];
    const t0 = run.t0;
    return (s, i) => (s.t[i] - t0) / 60;
  }

  // Rolling mean with a ±1 std band: upper edge, lower edge filled to the upper, mean line.
  bandDatasets(run, colour, xOf) {
    const mean = run.series.get(key('return_mean', -1));
    const std = run.series.get(key('return_std', -1));
    if (!mean) return [];
    const m = points(mean, xOf);
    const stride = Math.max(1, Math.ceil(mean.v.length / MAX_DRAWN_POINTS));
    const up = [], lo = [];
    for (let i = 0, j = 0; i < mean.v.length; i += stride, ++j) {
      const sd = std && i < std.v.length ? std.v[i] : 0;
      up.push({x: m[j].x, y: mean.v[i] + sd});
      lo.push({x: m[j].x, y: mean.v[i] - sd});
    }
    const prefix = run.id + ' ';
    const band = colour + '33';
    return [
      {label: prefix + 'upper\u200b', data: up, borderWidth: 0, borderColor: band, fill: false},
      {label: prefix + 'lower\u200b', data: lo, borderWidth: 0, borderColor: band,
       backgroundColor: band, fill: '-1'},
      {label: prefix + 'return (mean)', data: m, borderColor: colour, backgroundColor: colour,
       borderWidth: 2, fill: false},
    ];
  }
}

function key(name, worker) {
  return name + '|' + worker;
}

function points(s, xOf) {
  const stride = Math.max(1, Math.ceil(s.v.length / MAX_DRAWN_POINTS));
  const out = [];
  for (let i = 0; i < s.v.length; i += stride) out.push({x: xOf(s, i), y: s.v[i]});
  const last = s.v.length - 1;
  if (last >= 0 && last % stride !== 0) out.push({x: xOf(s, last), y: s.v[last]});
  return out;
}

// Lighter or darker variants of a run's colour for its several series in one panel.
function shadeOf(hex, k) {
  if (k === 0) return hex;
  const f = [0, 0.35, -0.3, 0.55, -0.5][k % 5];
  const c = [1, 3, 5].map((i) => parseInt(hex.slice(i, i + 2), 16));
  const mixed = c.map((v) => Math.round(f > 0 ? v + (255 - v) * f : v * (1 + f)));
  return '#' + mixed.map((v) => v.toString(16).padStart(2, '0')).join('');
}
