// A/B (#/ab/BRAIN[?run=RUN]): the persistence experiment's runs, from the brain's refs
// ab/<run>/<arm><seed> (arm a: fresh, b: loaded, c: control). Per run: each arm's
// sessions' summaries as a table (mean ± sd over seeds) and competence and distance over
// steps for every arm and seed.
'use strict';

(function () {
  const F = window.Flocke;
  const {el, card, enc, num, fmtInt} = F;
  const C = F.charts;

  const ARMS = {
    a: {title: 'A: fresh', short: 'A'},
    b: {title: 'B: loaded', short: 'B'},
    c: {title: 'C: control (fresh + B’s gate)', short: 'C'},
  };
  // The rows flocke-robot's A/B table shows (client/robot/ab_experiment.cpp), in its order.
  const KNOWN_ROWS = [
    ['initial_competence', 'initial competence'],
    ['initial_cpg_weight', 'initial CPG weight'],
    ['steps_to_competence', 'steps to competence ≥ 0.99'],
    ['final_competence', 'final competence'],
    ['final_cpg_weight', 'final CPG weight'],
    ['peak_firing_rate', 'peak firing rate'],
    ['mean_da', 'mean DA'],
    ['seconds', 'duration (s)'],
    ['steps', 'steps'],
    ['prior_steps', 'prior experience (steps)'],
    ['prior_sessions', 'prior experience (sessions)'],
    ['after_steps', 'accumulated after (steps)'],
    ['after_sessions', 'accumulated after (sessions)'],
    ['distance_first_2000_m', 'distance, first 2,000 steps (m)'],
    ['falls_first_2000', 'falls, first 2,000 steps'],
    ['distance_m', 'distance, whole session (m)'],
    ['falls', 'falls, whole session'],
    ['actor_share', 'actor share of the command'],
  ];
  const INTEGRAL = (k) => k === 'steps' || k.startsWith('prior') || k.startsWith('after') || k.startsWith('falls') ||
    k === 'steps_to_competence' || k === 'episode_resets' || k === 'missing_readings';
  // Figures that name something (a seed) rather than measure it: listed, never averaged.
  const LABEL_KEYS = new Set(['fresh_seed', 'seed']);

  const REF_RE = /^ab\/(.+)\/([abc])(\d+)(-\d+)?$/;

  function parseRuns(refs, byId) {
    const runs = new Map();
    for (const [ref, version] of Object.entries(refs || {})) {
      const m = REF_RE.exec(ref);
      if (!m) continue;
      const [, run, arm, seed, suffix] = m;
      if (!runs.has(run)) runs.set(run, {name: run, arms: {a: new Map(), b: new Map(), c: new Map()}, newest: 0});
      const r = runs.get(run);
      const prev = r.arms[arm].get(seed);
      // a losing push kept as ab/<run>/a1-2 counts only when ab/<run>/a1 is missing
      if (!prev || (prev.suffix && !suffix)) r.arms[arm].set(seed, {ref, version, seed: Number(seed), suffix: suffix || ''});
      const v = byId.get(version);
      if (v) r.newest = Math.max(r.newest, num(v.created_unix_ms));
    }
    const list = Array.from(runs.values());
    const numeric = list.every((r) => /^\d+$/.test(r.name));
    list.sort((x, y) => (numeric ? Number(y.name) - Number(x.name) : 0) || y.newest - x.newest || y.name.localeCompare(x.name));
    return list;
  }

  function stat(values) {
    const n = values.length;
    if (n === 0) return null;
    const mean = values.reduce((a, b) => a + b, 0) / n;
    const sd = n > 1 ? Math.sqrt(values.reduce((a, b) => a + (b - mean) * (b - mean), 0) / (n - 1)) : 0;
    return {mean, sd, n};
  }

  // Counts (`whole`: by name, or a figure of no known row whole in every arm and seed, such
  // as late steps or resets) without decimals.
  function cellText(st, whole) {
    // a mean or sd of counts need not be whole: one decimal then (0.5 falls, not 1)
    const f = (v) => (!whole ? v.toFixed(3) : Number.isInteger(v) ? v.toLocaleString('en-US') : v.toFixed(1));
    let t = f(st.mean);
    if (st.n > 1 && st.sd > 0) t += ` ± ${f(st.sd)}`;
    return t;
  }

  function resultsTable(arms, entries) {
    // entries[arm] = [{seed, summary, session}]
    const present = new Set();
    for (const a of arms) for (const e of entries[a]) if (e.summary) for (const [k, v] of Object.entries(e.summary)) if (typeof v === 'number') present.add(k);
    const keys = KNOWN_ROWS.filter(([k]) => present.has(k));
    const known = new Set(KNOWN_ROWS.map(([k]) => k));
    for (const k of Array.from(present).sort()) if (!known.has(k)) keys.push([k, k.replace(/_/g, ' ')]);
    const head = el('tr', null, el('th', {text: ''}), arms.map((a) => el('th', {class: `num arm-${a}`, 'data-arm': a},
      el('span', {class: `chip chip-arm-${a}`, text: ARMS[a].short}), ' ', ARMS[a].title.replace(/^[ABC]: /, ''))));
    const rows = keys.map(([k, label]) => {
      const all = arms.flatMap((a) => entries[a].map((e) => e.summary && e.summary[k]).filter((v) => typeof v === 'number' && Number.isFinite(v)));
      const whole = INTEGRAL(k) || (!known.has(k) && all.every((v) => Number.isInteger(v)));
      return el('tr', {'data-key': k}, el('th', {text: label}), arms.map((a) => {
        const usable = entries[a].filter((e) => e.summary && (e.summary.end === undefined || e.summary.end === 'completed'));
        let values = usable.map((e) => e.summary[k]).filter((v) => typeof v === 'number' && Number.isFinite(v));
        if (k === 'steps_to_competence') values = values.filter((v) => v >= 0);
        const st = stat(values);
        const title = entries[a].filter((e) => e.summary && typeof e.summary[k] === 'number').map((e) => `seed ${e.seed}: ${F.fmtAny(e.summary[k])}`).join('\n');
        if (!st) return el('td', {class: 'num muted', title, text: usable.length && k === 'steps_to_competence' ? 'never' : '–'});
        if (LABEL_KEYS.has(k)) {
          const distinct = Array.from(new Set(values)).sort((x, y) => x - y);
          return el('td', {class: 'num', title, 'data-arm': a, text: distinct.map((v) => F.fmtAny(v)).join(', ')});
        }
        let text = cellText(st, whole);
        if (st.n < usable.length) text += ` (${st.n}/${usable.length})`;
        return el('td', {class: 'num', title, 'data-arm': a, text});
      }));
    });
    const sessions = el('tr', {class: 'sessions-row'}, el('th', {text: 'sessions'}), arms.map((a) => el('td', {class: 'num'},
      entries[a].map((e, i) => [i ? ' ' : '', e.session ? F.sessionLink(e.session.id, e.session.status === 'live') : el('span', {class: 'muted', title: e.error || '', text: `seed ${e.seed}: –`})]))));
    const seeds = el('tr', null, el('th', {text: 'runs (seeds)'}), arms.map((a) => el('td', {class: 'num', text: String(entries[a].length)})));
    return el('table', {class: 'table ab-table'}, el('thead', null, head), el('tbody', null, seeds, rows, sessions));
  }

  // Distance over steps of one session's series: the per-step forward progress summed if
  // the series has it, else the distance of (x, y) from the start.
  function distancePoints(S) {
    const fp = S.cols.forward_progress_m;
    if (fp) {
      const pts = [];
      let cum = 0;
      for (let i = 0; i < S.seq.length; i++) {
        pts.push({x: S.seq[i], y: cum});
        const next = i + 1 < S.seq.length ? S.seq[i + 1] : S.frameCount;
        const n = Math.max(1, next - S.seq[i]);
        const v = n === 1 ? fp.first[i] : (fp.min[i] + fp.max[i]) / 2;
        if (Number.isFinite(v)) cum += v * n;
      }
      if (S.seq.length) pts.push({x: S.frameCount, y: cum});
      return {points: pts, source: 'forward progress'};
    }
    const xs = (S.cols.x_m || {}).first || [];
    const ys = (S.cols.y_m || {}).first || [];
    const pts = [];
    let x0 = null, y0 = null;
    for (let i = 0; i < S.seq.length; i++) {
      const x = xs[i], y = ys[i];
      if (!Number.isFinite(x) || !Number.isFinite(y)) continue;
      if (x0 === null) {
        x0 = x;
        y0 = y;
      }
      pts.push({x: S.seq[i], y: Math.hypot(x - x0, y - y0)});
    }
    return {points: pts, source: 'distance from the start (x, y)'};
  }

  function lineChart(id, canvas, datasets, yTitle) {
    return C.make(id, canvas, {
      type: 'line',
      data: {datasets},
      options: {
        parsing: false,
        normalized: true,
        interaction: {mode: 'nearest', axis: 'x', intersect: false},
        scales: {
          x: {type: 'linear', title: {display: true, text: 'steps'}, ticks: {maxTicksLimit: 8}},
          y: {type: 'linear', title: {display: true, text: yTitle}, ticks: {maxTicksLimit: 6}},
        },
        plugins: {
          legend: {position: 'top', align: 'end'},
          tooltip: {callbacks: {
            title: (items) => (items.length ? `step ${fmtInt(items[0].parsed.x)}` : ''),
            label: (item) => `${item.dataset.label}: ${F.fmt(item.parsed.y, 3)}`,
          }},
        },
      },
    });
  }

  F.pages.ab = async function (ctx, args, query) {
    const name = args[0];
    if (!name) throw new Error('Which brain? The address needs a name: #/ab/BRAIN.');
    const base = `/api/v1/brains/${enc(name)}`;
    const [brain, vl] = await Promise.all([ctx.get(base), ctx.get(`${base}/versions`)]);
    const byId = new Map((vl.versions || []).map((v) => [v.id, v]));
    const runs = parseRuns(brain.refs, byId);

    const head = el('div', {class: 'page-head'},
      el('h1', null, 'A/B runs of ', el('a', {class: 'mono', href: `#/brain/${enc(name)}`, text: name})),
      el('div', {class: 'spacer'}),
      el('a', {class: 'btn btn-quiet', href: `#/brain/${enc(name)}`, text: '← Brain'}));
    if (runs.length === 0) {
      F.render(ctx, head, card(null, el('p', {class: 'muted', text: `Brain ${name} has no refs ab/<run>/<arm><seed>: no A/B run has pushed to it yet (flocke-robot ab).`})));
      ctx.loaded('ab');
      return;
    }
    const run = runs.find((r) => r.name === query.run) || runs[0];

    const runList = el('ul', {class: 'run-list', id: 'ab-runs'}, runs.map((r) => {
      const counts = ['a', 'b', 'c'].map((a) => r.arms[a].size).join('/');
      const when = /^\d{9,10}$/.test(r.name) ? F.absTime(Number(r.name) * 1000) : r.newest ? F.absTime(r.newest) : '';
      return el('li', {class: r === run ? 'active' : ''},
        el('a', {href: `#/ab/${enc(name)}?run=${enc(r.name)}`, 'data-run': r.name},
          el('span', {class: 'mono run-name', title: r.name, text: r.name}), when ? el('span', {class: 'muted small run-when', text: when}) : null,
          el('span', {class: 'run-counts', title: 'seeds per arm A/B/C', text: counts})));
    }));
    const tableBox = el('div', {class: 'table-wrap', id: 'ab-table'}, el('div', {class: 'loading', text: 'Loading the sessions…'}));
    const comp = C.card('ab-competence', 'Competence over steps');
    const dist = C.card('ab-distance', 'Distance over steps');
    const errors = el('div');
    F.render(ctx, head,
      el('div', {class: 'ab-layout'},
        card('Runs (newest first)', runList),
        card(el('div', {class: 'card-title-row'}, el('h2', null, 'Run ', el('span', {class: 'mono', text: run.name}))), tableBox)),
      errors,
      el('div', {class: 'chart-grid'}, comp.section, dist.section));

    const arms = ['a', 'b', 'c'].filter((a) => run.arms[a].size > 0);
    const buckets = Math.max(100, Math.min(4000, Math.round(comp.box.clientWidth || 600)));
    const entries = {};
    const jobs = [];
    for (const a of arms) {
      entries[a] = Array.from(run.arms[a].values()).sort((x, y) => x.seed - y.seed).map((r) => ({arm: a, seed: r.seed, ref: r.ref, version: r.version}));
      for (const e of entries[a]) {
        const v = byId.get(e.version);
        if (!v) {
          e.error = `version ${F.shortId(e.version)} of ${e.ref} is not in the brain's version list`;
          continue;
        }
        if (F.isNoId(v.session_id)) {
          e.error = `${e.ref}: its version names no session`;
          continue;
        }
        jobs.push((async () => {
          try {
            const [s, series] = await Promise.all([
              ctx.get(`/api/v1/sessions/${enc(v.session_id)}`),
              ctx.get(`/api/v1/sessions/${enc(v.session_id)}/series?buckets=${buckets}`)]);
            e.session = s;
            e.summary = F.session.parseSummary(s.summary_json);
            e.series = C.parseSeries(series);
          } catch (err) {
            if (F.isAbort(err)) throw err;
            e.error = `${e.ref} (session ${v.session_id}): ${err.message}`;
          }
        })());
      }
    }
    await Promise.all(jobs);
    if (!ctx.alive) return;

    F.clear(tableBox).appendChild(resultsTable(arms, entries));
    const problems = arms.flatMap((a) => entries[a].filter((e) => e.error).map((e) => e.error));
    if (problems.length) errors.appendChild(el('div', {class: 'error-box'}, problems.map((p) => el('div', {text: p}))));

    const compSets = [];
    const distSets = [];
    const dashes = [[], [6, 3], [2, 2], [10, 3, 2, 3]];
    let source = '';
    for (const a of arms) {
      entries[a].forEach((e, i) => {
        if (!e.series) return;
        const color = C.armColors[a];
        const common = {borderColor: color, backgroundColor: C.alpha(color, 0.15), borderWidth: 1.6, borderDash: dashes[i % dashes.length],
          flockeArm: a, flockeSeed: e.seed, flockeSession: e.session ? e.session.id : ''};
        const label = `${ARMS[a].short} seed ${e.seed}`;
        const cc = e.series.cols.competence;
        compSets.push(Object.assign({label, data: cc ? C.points(e.series.seq, cc.first) : []}, common));
        const d = distancePoints(e.series);
        source = d.source;
        distSets.push(Object.assign({label, data: d.points}, common));
      });
    }
    lineChart('ab-competence', comp.canvas, compSets, 'competence');
    lineChart('ab-distance', dist.canvas, distSets, 'distance (m)');
    if (source) dist.head.appendChild(el('span', {class: 'chart-note', text: source}));
    ctx.loaded('ab');
  };
})();
