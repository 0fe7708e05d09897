// Curves, laid out for a person reading a run: a first row that says whether the policy learns
// and generalises (validation and training success, the test tiers, the return, throughput),
// then every other series in sections grouped by the prefix of its name ("inbox.batches" goes
// to "inbox"), which fold like TensorBoard's tag groups. A chart shows one metric, overlaid over
// the selected runs (colour = run) and over the workers; only families of one unit share a chart
// (the outcome rates, the validation outcome counts), so a count and a 0-1 rate never share an
// axis. Series no rule names still get a chart, so new learner metrics show without a page change.
'use strict';

const RUN_COLOURS = ['#1f6fd1', '#d1551f', '#2e9d4f', '#8a56c9', '#c9a21f', '#1fb3c9', '#c91f7a'];
const OUTCOME_COLOURS = {
  goal: '#2e9d4f', collision: '#d43d3d', collision_building: '#d43d3d', collision_master: '#a3263a',
  timeout: '#e59b1a', out_of_map: '#8a56c9', episodes: '#687083',
};
const MAX_DRAWN_POINTS = 2000;  // per dataset; longer series are drawn with a stride
// The periodic evaluations come every launch.eval_period_s: their points are drawn as markers.
const markers = (name) => (name.startsWith('eval.') ? 2.5 : 0);

// The first row, in page order. `series` lists [name, worker] pairs: worker -1 is the run's own
// series, '*' every worker's.
const OVERVIEW = [
  {id: 'validation', title: 'Success: validation (periodic evaluations) and training (last 100 episodes)',
   unit: 'rate', series: [['eval.success_rate', -1, 'validation'], ['rate_goal', -1, 'training'],
     ['success_rate', -1, 'training']]},
  {id: 'tiers', title: 'Test tiers: success of the final policy (95% interval) and baselines',
   unit: 'rate', tiers: true},
  {id: 'return', title: 'Episode return: training rolling mean ± std, validation mean', unit: 'return',
   band: true, series: [['eval.mean_return', -1, 'validation']]},
  {id: 'env_steps_per_s', title: 'Env steps/s: received by the learner and per worker',
   unit: 'per_s', series: [['env_steps_per_s', -1, 'learner'], ['steps_per_s', -1, 'learner'],
     ['env_steps_per_s', '*']]},
  {id: 'updates_per_s', title: 'Learner updates/s', unit: 'per_s', series: [['updates_per_s', -1, 'learner']]},
];
// Series only the first row draws, or that only feed the band (rate_goal is drawn in both the
// first row and the outcome rates). `wingman train` runs name the training success
// "success_rate" and the env steps/s "steps_per_s".
const CLAIMED = new Set(['eval.success_rate', 'eval.mean_return', 'return_mean', 'return_std',
  'episode_return', 'updates_per_s', 'success_rate', 'steps_per_s']);
// Sections in page order; any other prefix follows in alphabetical order.
const SECTION_ORDER = ['episodes', 'learner', 'eval', 'workers', 'inbox'];
const SECTION_TITLES = {
  episodes: 'Episodes (training, rolling)', learner: 'Learner', eval: 'Validation evaluations',
  workers: 'Per worker', inbox: 'Learner inbox (transport)',
};
// Sections folded until the user opens them: transport plumbing, many charts.
const FOLDED_BY_DEFAULT = new Set(['inbox']);
const EPISODE_SERIES = new Set(['episode_length', 'min_separation']);
const EVAL_OUTCOMES = /^eval\.(episodes|goal|collision\w*|timeout|out_of_map|other)$/;

// The unit a series is in: 'rate' (0-1), 'count', 'per_s', or 'value' (anything else).
function unitOf(name) {
  const leaf = name.slice(name.lastIndexOf('.') + 1);
  if (/_per_s$/.test(leaf)) return 'per_s';
  if (/^rate_|_rate$|^success|epsilon|_frac(tion)?$/.test(leaf)) return 'rate';
  if (EVAL_OUTCOMES.test(name) || name.startsWith('inbox.') ||
      /^(episodes|workers_alive|workers_stalled|lost_batches|rejected|samples_lost|samples_rejected)$/.test(leaf)) {
    return 'count';
  }
  return 'value';
}

// The chart a series belongs to: {id, section, title, unit}, or null when the first row has it.
function chartFor(name, worker) {
  if (worker >= 0) {
    if (name === 'env_steps_per_s') return null;
    return {id: 'w:' + name, section: 'workers', title: name + ' per worker', unit: unitOf(name)};
  }
  if (CLAIMED.has(name) || name === 'env_steps_per_s') return null;
  if (name.startsWith('rate_')) {
    return {id: 'rates', section: 'episodes', title: 'Outcome rates (last 100 episodes)', unit: 'rate'};
  }
  if (EVAL_OUTCOMES.test(name)) {
    return {id: 'eval:outcomes', section: 'eval', title: 'Validation outcomes (episodes of each evaluation)',
      unit: 'count'};
  }
  if (EPISODE_SERIES.has(name)) return {id: name, section: 'episodes', title: name, unit: unitOf(name)};
  const dot = name.indexOf('.');
  const section = dot < 0 ? 'learner' : name.slice(0, dot);
  // "inbox.rejected.bad_shape" and its siblings share the chart "inbox.rejected".
  const last = name.lastIndexOf('.');
  const id = last > dot ? name.slice(0, last) : name;
  return {id, section, title: id, unit: unitOf(name)};
}

function sectionRank(s) {
  const i = SECTION_ORDER.indexOf(s);
  return i < 0 ? SECTION_ORDER.length : i;
}

function lineOptions(unit) {
  return {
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
      y: unit === 'rate' ? {min: 0, max: 1} : {beginAtZero: unit === 'count' || unit === 'per_s'},
    },
  };
}

function barOptions() {
  return {
    animation: false,
    responsive: true,
    maintainAspectRatio: false,
    plugins: {
      legend: {labels: {boxWidth: 12}},
      tooltip: {callbacks: {label: (c) => c.dataset.label + ': ' + (Array.isArray(c.raw) ?
          c.raw.map((v) => v.toFixed(3)).join(' – ') : Number(c.raw).toFixed(3))}},
    },
    scales: {x: {type: 'category'}, y: {min: 0, max: 1}},
  };
}

class Charts {
  // `overview`: the first row's chart grid; `sections`: the folding sections' container.
  constructor(overview, sections) {
    this.overview = overview;
    this.sections = sections;
    this.charts = new Map();    // chart id -> {chart, el, def, section}
    this.groups = new Map();    // section name -> {el, body, count}
    this.xAxis = 'steps';
    this.folded = this.loadFolded();
    this.onUnfold = null;       // set by the page: a folded section's charts redraw when opened
  }

  setXAxis(axis) {
    this.xAxis = axis;
  }

  // Folded state per section, kept across live updates, reconnects and reloads.
  loadFolded() {
    try {
      const saved = JSON.parse(localStorage.getItem('wingman.folded') || 'null');
      if (saved && typeof saved === 'object') return new Map(Object.entries(saved));
    } catch (e) {  // no storage (private window) or a bad value: the defaults
    }
    return new Map();
  }

  isFolded(section) {
    return this.folded.has(section) ? this.folded.get(section) : FOLDED_BY_DEFAULT.has(section);
  }

  setFolded(section, folded) {
    this.folded.set(section, folded);
    try {
      localStorage.setItem('wingman.folded', JSON.stringify(Object.fromEntries(this.folded)));
    } catch (e) {  // storage unavailable: the state still holds for this page
    }
    const g = this.groups.get(section);
    if (g) this.showFolded(section, g);
    if (!folded && this.onUnfold) this.onUnfold();
  }

  showFolded(section, g) {
    const folded = this.isFolded(section);
    g.el.dataset.folded = String(folded);
    g.button.setAttribute('aria-expanded', String(!folded));
    g.body.hidden = folded;
  }

  group(section) {
    let g = this.groups.get(section);
    if (g) return g;
    const el = document.createElement('section');
    el.className = 'group';
    el.dataset.group = section;
    el.id = 'group-' + section.replace(/[^a-zA-Z0-9_-]/g, '_');
    const head = document.createElement('h2');
    const button = document.createElement('button');
    button.type = 'button';
    button.className = 'group-toggle';
    const title = document.createElement('span');
    title.textContent = SECTION_TITLES[section] || section;
    const count = document.createElement('span');
    count.className = 'count';
    button.append(title, count);
    button.addEventListener('click', () => this.setFolded(section, !this.isFolded(section)));
    head.appendChild(button);
    const body = document.createElement('div');
    body.className = 'group-body charts';
    el.append(head, body);
    g = {el, body, button, count, charts: 0};
    const later = [...this.groups.entries()].filter(([s]) =>
      sectionRank(s) > sectionRank(section) ||
      (sectionRank(s) === sectionRank(section) && s > section));
    later.sort(([a], [b]) => sectionRank(a) - sectionRank(b) || a.localeCompare(b));
    this.sections.insertBefore(el, later.length ? later[0][1].el : null);
    this.groups.set(section, g);
    this.showFolded(section, g);
    return g;
  }

  // The chart `def` describes, created on first use.
  chart(def) {
    let entry = this.charts.get(def.id);
    if (entry) return entry;
    const el = document.createElement('div');
    el.className = 'chart';
    el.id = 'chart-' + def.id.replace(/[^a-zA-Z0-9_-]/g, '_');
    el.dataset.points = '0';
    el.dataset.unit = def.unit;
    const h = document.createElement('h3');
    h.textContent = def.title;
    const box = document.createElement('div');
    box.className = 'canvas-box';
    const canvas = document.createElement('canvas');
    box.appendChild(canvas);
    el.append(h, box);
    let parent;
    if (def.section) {
      const g = this.group(def.section);
      // Alphabetical within a section: charts keep their place as new ones appear.
      const next = [...g.body.children].find((c) => c.dataset.title > def.title);
      el.dataset.title = def.title;
      g.body.insertBefore(el, next || null);
      g.count.textContent = String(++g.charts);
      parent = g;
    } else {
      // The first row keeps OVERVIEW's order whatever arrives first.
      const rank = (id) => OVERVIEW.findIndex((o) => o.id === id);
      const next = [...this.overview.children].find((c) => rank(c.dataset.chart) > rank(def.id));
      this.overview.insertBefore(el, next || null);
    }
    el.dataset.chart = def.id;
    const chart = new Chart(canvas.getContext('2d'), def.tiers ?
      {type: 'bar', data: {labels: [], datasets: []}, options: barOptions()} :
      {type: 'line', data: {datasets: []}, options: lineOptions(def.unit)});
    entry = {chart, el, def, section: def.section, parent};
    this.charts.set(def.id, entry);
    return entry;
  }

  // Rebuilds the datasets of every chart from the runs' series (selected runs only). Charts in
  // folded sections are left as they are until their section opens.
  redraw(runs, selected) {
    const datasets = new Map();  // chart id -> {def, list}
    const push = (def, ds) => {
      if (!datasets.has(def.id)) datasets.set(def.id, {def, list: []});
      datasets.get(def.id).list.push(ds);
    };
    const runIds = [...runs.keys()];
    const many = selected.size > 1;
    for (const run of runs.values()) {
      if (!selected.has(run.id)) continue;
      const runIndex = runIds.indexOf(run.id);
      const colour = RUN_COLOURS[runIndex % RUN_COLOURS.length];
      const xOf = this.xFunction(run);
      const prefix = many ? run.id + ' ' : '';
      this.overviewDatasets(run, colour, xOf, prefix, push);
      const shades = new Map();  // chart id -> series of this run drawn in it so far
      for (const s of run.series.values()) {
        const def = chartFor(s.name, s.worker);
        if (!def || (def.section && this.isFolded(def.section) && this.charts.has(def.id))) continue;
        const leaf = def.id === 'rates' ? s.name.slice(5) :
          def.id === 'eval:outcomes' ? s.name.slice(5) : null;
        const shade = shades.get(def.id) || 0;
        shades.set(def.id, shade + 1);
        const c = leaf && OUTCOME_COLOURS[leaf] ? OUTCOME_COLOURS[leaf] : shadeOf(colour, shade);
        const label = prefix + (leaf || s.name) + (s.worker >= 0 ? ' w' + s.worker : '');
        push(def, {
          label, data: points(s, xOf), borderColor: c, backgroundColor: c,
          borderDash: leaf && runIndex > 0 ? [6, 3] : undefined,
          borderWidth: s.worker >= 0 ? 1 : 2,
          pointRadius: markers(s.name),
        });
      }
    }
    const tiers = this.tierData(runs, selected);
    if (tiers) datasets.set('tiers', {def: OVERVIEW.find((o) => o.id === 'tiers'), list: tiers});
    for (const [id, {def, list}] of datasets) {
      const {chart, el} = this.chart(def);
      if (def.tiers) {
        chart.data.labels = list.labels;
        chart.data.datasets = list.datasets;
        el.dataset.points = String(list.labels.length);
      } else {
        chart.data.datasets = list;
        chart.options.scales.x.title.text = this.xAxis === 'steps' ? 'env steps' : 'wall time (min)';
        el.dataset.points = String(list.reduce((n, d) => n + d.data.length, 0));
      }
      chart.update('none');
    }
    // Charts whose runs were all deselected keep their frame but lose their curves.
    for (const [id, entry] of this.charts) {
      if (datasets.has(id) || (entry.section && this.isFolded(entry.section))) continue;
      if (entry.def.tiers) entry.chart.data.labels = [];
      entry.chart.data.datasets = [];
      entry.chart.update('none');
      entry.el.dataset.points = '0';
    }
  }

  // The first row's line charts of one run.
  overviewDatasets(run, colour, xOf, prefix, push) {
    for (const def of OVERVIEW) {
      if (def.band) this.bandDatasets(run, colour, xOf, prefix).forEach((ds) => push(def, ds));
      let shade = 0;
      for (const [name, worker, label] of def.series || []) {
        for (const s of run.series.values()) {
          if (s.name !== name || (worker === '*' ? s.worker < 0 : s.worker !== worker)) continue;
          const training = name === 'rate_goal' || name === 'success_rate';
          const c = training ? shadeOf(colour, 3) : shadeOf(colour, shade++);
          push(def, {
            label: prefix + (label || (s.worker >= 0 ? 'w' + s.worker : name)), data: points(s, xOf), borderColor: c,
            backgroundColor: c, borderWidth: s.worker >= 0 ? 1 : 2,
            borderDash: training ? [4, 3] : undefined,
            pointRadius: markers(s.name),
          });
        }
      }
    }
  }

  // The test tiers of the selected runs that have them: one bar per tier and run, the 95%
  // interval as a floating bar, and the scripted baselines of the first such run.
  tierData(runs, selected) {
    const withTiers = [...runs.values()].filter((r) => selected.has(r.id) && r.tiers && r.tiers.length);
    if (!withTiers.length) return null;
    const runIds = [...runs.keys()];
    const labels = [...new Set(withTiers.flatMap((r) => r.tiers.map((t) => t.tier)))];
    const datasets = [];
    const at = (run, tier, f) => {
      const t = run.tiers.find((x) => x.tier === tier);
      return t ? f(t) : null;
    };
    for (const run of withTiers) {
      const colour = RUN_COLOURS[runIds.indexOf(run.id) % RUN_COLOURS.length];
      const prefix = withTiers.length > 1 ? run.id + ' ' : '';
      datasets.push({label: prefix + 'policy', backgroundColor: colour,
        data: labels.map((l) => at(run, l, (t) => t.success_rate))});
      datasets.push({label: prefix + '95% interval', backgroundColor: colour + '55',
        data: labels.map((l) => at(run, l, (t) => (t.ci95 ? [t.ci95[0], t.ci95[1]] : null)))});
    }
    const first = withTiers[0];
    const baselines = [...new Set(first.tiers.flatMap((t) => Object.keys(t.baselines || {})))];
    baselines.forEach((b, i) => datasets.push({label: b, backgroundColor: ['#8a8f99', '#c2c6ce'][i % 2],
      data: labels.map((l) => at(first, l, (t) => (t.baselines ? t.baselines[b] : null)))}));
    return {labels, datasets};
  }

  xFunction(run) {
    if (this.xAxis === 'steps') return (s, i) => s.x[i];
    const t0 = run.t0;
    return (s, i) => (s.t[i] - t0) / 60;
  }

  // Rolling mean with a ±1 std band: upper edge, lower edge filled to the upper, mean line.
  bandDatasets(run, colour, xOf, prefix) {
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
    const band = colour + '33';
    return [
      {label: prefix + 'upper\u200b', data: up, borderWidth: 0, borderColor: band, fill: false},
      {label: prefix + 'lower\u200b', data: lo, borderWidth: 0, borderColor: band,
       backgroundColor: band, fill: '-1'},
      {label: prefix + 'training (mean)', data: m, borderColor: colour, backgroundColor: colour,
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

// Lighter or darker variants of a run's colour for its several series in one chart.
function shadeOf(hex, k) {
  if (k === 0) return hex;
  const f = [0, 0.35, -0.3, 0.55, -0.5][k % 5];
  const c = [1, 3, 5].map((i) => parseInt(hex.slice(i, i + 2), 16));
  const mixed = c.map((v) => Math.round(f > 0 ? v + (255 - v) * f : v * (1 + f)));
  return '#' + mixed.map((v) => v.toString(16).padStart(2, '0')).join('');
}
