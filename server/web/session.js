// Session (#/session/ID): the session, its summary, its whole telemetry thinned to one
// bucket per chart pixel (Series) as Chart.js charts, the sim trajectory from above, and
// a replay on the server. Live session (#/live/ID): the same charts seeded from the
// series, then growing with the frames the live socket streams.
'use strict';

(function () {
  const F = window.Flocke;
  const {el, fmt, fmtInt, fmtAny, card, isNoId, enc, num} = F;
  const C = F.charts;

  const MAX_POINTS = 2000;
  const LEG_COLORS = {FL: '#2563eb', FR: '#dc2626', RL: '#16a34a', RR: '#9333ea'};
  const LEGS = ['FL', 'FR', 'RL', 'RR'];
  const JOINTS = {freenove: ['yaw', 'pitch', 'knee'], go2: ['hip', 'thigh', 'calf']};
  const DASHES = [[], [6, 3], [2, 2]];

  function vectorCols(prefix, body) {
    const joints = JOINTS[body] || ['1', '2', '3'];
    const cols = [];
    for (let i = 0; i < 12; i++) {
      const leg = LEGS[Math.floor(i / 3)];
      cols.push({name: `${prefix}[${i}]`, label: `${leg} ${joints[i % 3]}`, color: LEG_COLORS[leg], dash: DASHES[i % 3]});
    }
    return cols;
  }

  // The session page's charts, in order. band: min/max of each bucket; else its first frame.
  function chartDefs(body) {
    return [
      {id: 'competence', title: 'Competence', band: true, cols: [{name: 'competence', label: 'competence', color: '#2563eb'}], y: {suggestedMin: 0, suggestedMax: 1}},
      {id: 'cpg_weight', title: 'CPG weight', band: true, cols: [{name: 'cpg_weight', label: 'CPG weight', color: '#9333ea'}], y: {suggestedMin: 0, suggestedMax: 1}},
      {id: 'actor_share', title: 'Actor share of the command', band: true, cols: [{name: 'actor_share', label: 'actor share', color: '#0891b2'}], y: {suggestedMin: 0, suggestedMax: 1}},
      {id: 'neuromodulators', title: 'Dopamine & norepinephrine', band: true, cols: [
        {name: 'dopamine', label: 'DA', color: '#16a34a'}, {name: 'norepinephrine', label: 'NE', color: '#ea580c'}]},
      {id: 'firing_fraction', title: 'Firing fraction', band: true, cols: [{name: 'firing_fraction', label: 'firing fraction', color: '#db2777'}], y: {suggestedMin: 0}},
      {id: 'reward', title: 'Reward', band: true, cols: [{name: 'reward', label: 'reward', color: '#ca8a04'}]},
      {id: 'correction', title: 'Correction (mean |correction|)', band: true, cols: [{name: 'mean_abs_correction', label: 'mean |correction|', color: '#475569'}], y: {suggestedMin: 0}},
      {id: 'speed', title: 'Speed (forward velocity, m/s)', band: true, cols: [{name: 'forward_velocity_m_s', label: 'forward velocity', color: '#0d9488'}]},
      {id: 'joint_angles', title: 'Joint angles (rad)', band: false, cols: vectorCols('joint_angle_rad', body), legendSmall: true},
      {id: 'commands', title: 'Commands', band: false, cols: vectorCols('command', body), y: {suggestedMin: -1, suggestedMax: 1}, legendSmall: true},
      {id: 'imu', title: 'IMU: roll, pitch, yaw (rad) and gyro (rad/s)', band: false, cols: [
        {name: 'roll_rad', label: 'roll', color: '#2563eb'}, {name: 'pitch_rad', label: 'pitch', color: '#dc2626'},
        {name: 'yaw_rad', label: 'yaw', color: '#16a34a'},
        {name: 'gyro_x_rad_s', label: 'gyro x', color: '#93c5fd', axis: 'y2', dash: [4, 3]},
        {name: 'gyro_y_rad_s', label: 'gyro y', color: '#fca5a5', axis: 'y2', dash: [4, 3]},
        {name: 'gyro_z_rad_s', label: 'gyro z', color: '#86efac', axis: 'y2', dash: [4, 3]}],
      y: {title: {display: true, text: 'rad'}}, y2: {title: {display: true, text: 'rad/s'}}},
    ];
  }

  function drawSeriesChart(def, canvas, S) {
    const chart = C.seriesChart(def.id, canvas, def, S);
    // dashes per column (C.seriesChart keeps the column name on each dataset)
    for (const ds of chart.data.datasets) {
      const col = def.cols.find((c) => c.name === ds.flockeColumn);
      if (col && col.dash) ds.borderDash = col.dash;
    }
    if (def.legendSmall) {
      chart.options.plugins.legend.labels.boxWidth = 14;
      chart.options.plugins.legend.labels.boxHeight = 2;
      chart.options.plugins.legend.labels.padding = 5;
      chart.options.plugins.legend.labels.font = {size: 10};
    }
    chart.update('none');
    // a column that is NaN throughout (forward velocity on hardware) says so
    const box = canvas.parentNode;
    const old = box.querySelector('.chart-empty');
    if (old) old.remove();
    const any = chart.data.datasets.some((ds) => ds.data.some((p) => p.y !== null));
    if (!any && S.t.length) box.appendChild(el('div', {class: 'chart-empty', text: 'no value in this session (not measured: NaN)'}));
    return chart;
  }

  // ---------------------------------------------------------------- the map

  function toXY(v) {
    if (Array.isArray(v) && v.length >= 2 && Number.isFinite(num(v[0])) && Number.isFinite(num(v[1]))) return {x: num(v[0]), y: num(v[1])};
    if (v && typeof v === 'object') {
      const x = num(v.x !== undefined ? v.x : v.x_m !== undefined ? v.x_m : v.pos_x);
      const y = num(v.y !== undefined ? v.y : v.y_m !== undefined ? v.y_m : v.pos_y);
      if (Number.isFinite(x) && Number.isFinite(y)) return {x, y};
      if (Array.isArray(v.pos)) return toXY(v.pos);
      if (Array.isArray(v.position)) return toXY(v.position);
    }
    return null;
  }
  function toPoints(v) {
    if (v === undefined || v === null) return [];
    const p = toXY(v);
    if (p) return [p];
    if (Array.isArray(v)) return v.map(toXY).filter(Boolean);
    if (typeof v === 'object') {
      for (const k of ['positions', 'points', 'lamps', 'waypoints']) if (Array.isArray(v[k])) return toPoints(v[k]);
    }
    return [];
  }
  // A wall as a segment [{x,y},{x,y}]: two points, x1/y1/x2/y2, from/to, or centre +
  // half length + angle; or a point.
  function toSegment(v) {
    if (!v || typeof v !== 'object') return null;
    if (Array.isArray(v) && v.length === 2 && toXY(v[0]) && toXY(v[1])) return [toXY(v[0]), toXY(v[1])];
    const g = (k) => num(v[k]);
    if ([g('x1'), g('y1'), g('x2'), g('y2')].every(Number.isFinite)) return [{x: g('x1'), y: g('y1')}, {x: g('x2'), y: g('y2')}];
    if (toXY(v.from) && toXY(v.to)) return [toXY(v.from), toXY(v.to)];
    if (toXY(v.a) && toXY(v.b)) return [toXY(v.a), toXY(v.b)];
    const c = toXY(v);
    const half = Number.isFinite(g('half_length_m')) ? g('half_length_m') : Number.isFinite(g('length_m')) ? g('length_m') / 2
      : Number.isFinite(g('length')) ? g('length') / 2 : NaN;
    if (c && Number.isFinite(half)) {
      const ang = Number.isFinite(g('angle_rad')) ? g('angle_rad') : Number.isFinite(g('angle_deg')) ? (g('angle_deg') * Math.PI) / 180 : Math.PI / 2;
      return [{x: c.x - half * Math.cos(ang), y: c.y - half * Math.sin(ang)}, {x: c.x + half * Math.cos(ang), y: c.y + half * Math.sin(ang)}];
    }
    return null;
  }

  // What of the scene the summary names: [{kind, label, points|segment}]; falls back on the
  // scene file's placement (models/scenes/*.xml) when only the scene's name is given.
  function sceneObjects(summary) {
    const out = [];
    if (!summary || typeof summary !== 'object') return out;
    const scene = summary.scene;
    const src = Object.assign({}, typeof scene === 'object' && scene ? scene : {}, summary);
    const lamps = toPoints(src.lamps !== undefined ? src.lamps : src.light !== undefined ? src.light : src.lamp);
    if (lamps.length) out.push({kind: 'lamp', label: lamps.length > 1 ? 'lamps' : 'lamp', points: lamps});
    if (src.wall !== undefined) {
      const seg = toSegment(src.wall);
      if (seg) out.push({kind: 'wall', label: 'wall', segment: seg});
      else {
        const pts = toPoints(src.wall);
        if (pts.length) out.push({kind: 'wall', label: 'wall', points: pts});
      }
    }
    const ball = toPoints(src.ball);
    if (ball.length) out.push({kind: 'ball', label: 'ball', points: ball});
    const name = typeof scene === 'string' ? scene : scene && typeof scene === 'object' ? scene.name : '';
    if (out.length === 0 && name) {
      if (name === 'wall') out.push({kind: 'wall', label: 'wall (scene file)', segment: [{x: 0.7, y: -1.5}, {x: 0.7, y: 1.5}], fallback: true});
      if (name === 'ball') out.push({kind: 'ball', label: 'ball start (scene file)', points: [{x: 1.5, y: 0}], fallback: true});
      if (name === 'light') out.push({kind: 'lamp', label: 'lamp start (scene file)', points: [{x: 3.5, y: 0.5}], fallback: true});
    }
    return out;
  }

  function trajectoryDatasets(S, summary) {
    const xs = (S.cols.x_m || {}).first || [];
    const ys = (S.cols.y_m || {}).first || [];
    const path = [];
    for (let i = 0; i < Math.min(xs.length, ys.length); i++) {
      if (Number.isFinite(xs[i]) && Number.isFinite(ys[i])) path.push({x: xs[i], y: ys[i]});
    }
    const ds = [
      {label: 'path', flockeRole: 'path', data: path, showLine: true, borderColor: '#2563eb', backgroundColor: '#2563eb', borderWidth: 1.5, pointRadius: 0},
      {label: 'start', flockeRole: 'start', data: path.length ? [path[0]] : [], pointRadius: 6, pointHoverRadius: 7, backgroundColor: '#16a34a', borderColor: '#fff', borderWidth: 1.5},
      {label: 'end', flockeRole: 'end', data: path.length ? [path[path.length - 1]] : [], pointRadius: 7, pointHoverRadius: 8, pointStyle: 'rectRot', backgroundColor: '#dc2626', borderColor: '#fff', borderWidth: 1.5},
    ];
    for (const o of sceneObjects(summary)) {
      if (o.kind === 'wall' && o.segment) {
        ds.push({label: o.label, flockeRole: 'wall', data: o.segment, showLine: true, borderColor: '#92400e', backgroundColor: '#92400e',
          borderWidth: 5, pointRadius: 0, borderDash: o.fallback ? [6, 4] : []});
      } else if (o.kind === 'wall') {
        ds.push({label: o.label, flockeRole: 'wall', data: o.points, pointRadius: 7, pointStyle: 'rect', backgroundColor: '#92400e'});
      } else if (o.kind === 'lamp') {
        ds.push({label: o.label, flockeRole: 'lamp', data: o.points, pointRadius: 9, pointHoverRadius: 10, pointStyle: 'star', borderColor: '#ca8a04', backgroundColor: '#facc15', borderWidth: 2});
      } else if (o.kind === 'ball') {
        ds.push({label: o.label, flockeRole: 'ball', data: o.points, pointRadius: 8, pointHoverRadius: 9, backgroundColor: '#f87171', borderColor: '#b91c1c', borderWidth: 1.5});
      }
    }
    return {datasets: ds, hasPath: path.some((p) => p.x !== 0 || p.y !== 0)};
  }

  // ---------------------------------------------------------------- summary, head

  function summaryTable(text) {
    if (!text) return el('p', {class: 'muted', text: 'No summary (the session has not ended, or gave none).'});
    let obj;
    try {
      obj = JSON.parse(text);
    } catch (e) {
      return el('div', null, el('p', {class: 'error-box', text: 'The summary is not valid JSON; it is shown as stored.'}), el('pre', {class: 'raw', text}));
    }
    if (!obj || typeof obj !== 'object' || Array.isArray(obj)) return el('pre', {class: 'raw', text: JSON.stringify(obj, null, 2)});
    const keys = Object.keys(obj);
    if (keys.length === 0) return el('p', {class: 'muted', text: 'The summary is empty.'});
    const rows = keys.map((k) => {
      const v = obj[k];
      let cell;
      if (v !== null && typeof v === 'object') {
        const json = JSON.stringify(v);
        cell = el('code', {class: 'summary-json', title: json.length > 200 ? json.slice(0, 2000) : null,
          text: Array.isArray(v) && json.length > 120 ? `[${v.length} items] ${json.slice(0, 100)}…` : json.length > 160 ? json.slice(0, 157) + '…' : json});
      } else if (typeof v === 'string' && /^[0-9a-f]{64}$/.test(v)) {
        cell = el('code', {class: 'id', title: v, text: F.shortId(v)});
      } else {
        cell = el('span', {class: typeof v === 'number' ? 'num' : '', text: fmtAny(v)});
      }
      return el('tr', {'data-key': k}, el('th', {text: k.replace(/_/g, ' ')}), el('td', null, cell));
    });
    return el('table', {class: 'kv summary'}, el('tbody', null, rows));
  }
  function parseSummary(text) {
    try {
      const o = JSON.parse(text || '{}');
      return o && typeof o === 'object' ? o : {};
    } catch (e) {
      return {};
    }
  }

  function infoRow(s) {
    const item = (k, v) => el('div', {class: 'info'}, el('span', {class: 'info-k', text: k}), el('span', {class: 'info-v'}, v));
    const started = num(s.started_unix_ms);
    const ended = num(s.ended_unix_ms);
    const dur = s.status === 'live' ? (Date.now() - started) / 1000 : ended > 0 ? (ended - started) / 1000 : NaN;
    return el('div', {class: 'info-row'},
      item('brain', F.brainLink(s.brain)),
      item('robot', el('span', {class: 'mono', text: s.robot || '–'})),
      item('kind', s.kind || '–'),
      item('start', isNoId(s.start_version) ? el('span', {class: 'muted', text: 'fresh'}) : F.versionLink(s.brain, s.start_version)),
      item('end', F.versionLink(s.brain, s.end_version)),
      item('started', el('span', {title: F.absTime(started), text: F.absTime(started)})),
      item('duration', F.duration(dur)),
      item('frames', fmtInt(s.frame_count)),
      item('stored', F.bytes(s.stored_bytes)));
  }

  function stopControl(ctx, id, onStopped) {
    if (!F.isAdmin()) return null;
    const reason = el('input', {type: 'text', id: 'stop-reason', placeholder: 'reason (optional)', class: 'input-small'});
    const status = el('span', {class: 'form-status-inline'});
    const btn = el('button', {type: 'submit', class: 'btn btn-danger btn-small', id: 'stop-session', text: 'Stop session'});
    const form = el('form', {class: 'inline-form', id: 'stop-form'}, reason, btn, status);
    form.addEventListener('submit', async (ev) => {
      ev.preventDefault();
      btn.disabled = true;
      F.clear(status);
      try {
        const s = await F.api.post(`/api/v1/sessions/${enc(id)}/stop`, {reason: reason.value});
        status.appendChild(el('span', {class: 'ok-text', text: `stop asked (${s.status || 'sent'})`}));
        F.toast(`Session ${id}: stop asked.`, 'ok');
        if (onStopped) onStopped(s);
      } catch (e) {
        status.appendChild(el('span', {class: 'error-text', text: e.message}));
        btn.disabled = false;
      }
    });
    return form;
  }

  function replayCard(id) {
    const out = el('div', {class: 'replay-out', id: 'replay-verdict'});
    const btn = el('button', {type: 'button', class: 'btn', id: 'replay', text: 'Replay on the server'});
    btn.addEventListener('click', async () => {
      btn.disabled = true;
      F.clear(out).appendChild(el('div', {class: 'loading', text: 'Replaying the session’s frames through its start version…'}));
      try {
        const v = await F.api.post(`/api/v1/sessions/${enc(id)}/replay`, {});
        F.clear(out);
        const ok = v.bit_exact === true;
        out.dataset.bitExact = String(ok);
        out.appendChild(el('div', {class: ok ? 'ok-box' : 'error-box'},
          el('strong', {text: ok ? 'Bit-exact' : 'Not bit-exact'}),
          ` — ${fmtInt(v.frames)} frames replayed` + (!ok && !isNoId(v.first_difference_sequence) ? `, first difference at sequence ${v.first_difference_sequence}` : '') + '.',
          v.message ? el('div', {class: 'replay-msg', text: v.message}) : null));
      } catch (e) {
        F.clear(out).appendChild(F.errorBox(e));
      }
      btn.disabled = false;
    });
    return card('Replay', el('p', {class: 'muted small', text: 'Runs the stored frames through the start version on the server and compares every command bit for bit.'}), btn, out);
  }

  // Cards for every chart; returns {grid, canvases, trajectoryCanvas}.
  function chartGrid(defs, extra) {
    const canvases = {};
    const grid = el('div', {class: 'chart-grid'});
    for (const d of defs) {
      const c = C.card(d.id, d.title, {note: d.band ? 'min–max per bucket' : 'first frame per bucket'});
      canvases[d.id] = c.canvas;
      grid.appendChild(c.section);
    }
    const t = C.card('trajectory', 'Trajectory from above (x, y)', {span2: true, note: 'equal scale'});
    canvases.trajectory = t.canvas;
    const trajNote = el('p', {class: 'chart-foot muted small'});
    t.section.appendChild(trajNote);
    grid.insertBefore(t.section, grid.children[2] || null);
    if (extra) grid.appendChild(extra);
    return {grid, canvases, trajNote, trajBox: t.box};
  }

  // The body (freenove, go2) names the joints: the summary's, else the brain's.
  async function bodyOf(ctx, s, summary) {
    if (typeof summary.body === 'string' && summary.body) return summary.body;
    if (!s.brain) return '';
    try {
      const b = await ctx.get(`/api/v1/brains/${enc(s.brain)}`);
      return b.body || '';
    } catch (e) {
      return ''; // aborted or not readable: generic joint names
    }
  }

  function bucketsFor(box) {
    const w = Math.round(box && box.clientWidth ? box.clientWidth : 1000);
    return Math.max(100, Math.min(4000, w));
  }

  function drawAll(defs, canvases, trajNote, S, summary) {
    for (const d of defs) drawSeriesChart(d, canvases[d.id], S);
    const tr = trajectoryDatasets(S, summary);
    C.mapChart('trajectory', canvases.trajectory, tr.datasets);
    const objs = sceneObjects(summary);
    const bits = [];
    if (!tr.hasPath) bits.push('No position in the frames (x and y are 0: a hardware session or not simulated).');
    if (objs.some((o) => o.fallback)) bits.push('Scene object placed as in the scene file; the course may have moved it.');
    trajNote.textContent = bits.join(' ');
  }

  F.pages.session = async function (ctx, args) {
    const id = args[0];
    if (!id) throw new Error('Which session? The address needs an id: #/session/ID.');
    const s = await ctx.get(`/api/v1/sessions/${enc(id)}`);
    const summary = parseSummary(s.summary_json);
    const {grid, canvases, trajNote} = chartGrid(chartDefs(''));
    // 11 charts and the two-row map leave the last row half empty: the IMU takes all of it
    const imuCard = grid.querySelector('[data-chart-card="imu"]');
    if (imuCard) imuCard.classList.add('chart-wide');
    const chartsStatus = el('div');
    const head = el('div', {class: 'page-head'},
      el('h1', null, 'Session ', el('span', {class: 'mono', text: `#${s.id}`})), F.pill(s.status),
      el('div', {class: 'spacer'}),
      s.status === 'live' ? el('a', {class: 'btn btn-live', href: `#/live/${enc(s.id)}`, id: 'live-link', text: '● Watch live'}) : null,
      s.status === 'live' ? stopControl(ctx, s.id) : null);
    F.render(ctx, head, infoRow(s),
      el('div', {class: 'grid-summary'}, card('Summary', summaryTable(s.summary_json)), replayCard(s.id)),
      chartsStatus, grid);
    const buckets = bucketsFor(canvases.competence.parentNode);
    try {
      const [series, body] = await Promise.all([ctx.get(`/api/v1/sessions/${enc(id)}/series?buckets=${buckets}`), bodyOf(ctx, s, summary)]);
      if (!ctx.alive) return;
      const defs = chartDefs(body);
      const S = C.parseSeries(series);
      if (S.t.length === 0) chartsStatus.appendChild(el('p', {class: 'muted', text: 'This session has no frames yet.'}));
      else chartsStatus.appendChild(el('p', {class: 'muted small', text:
        `${fmtInt(S.frameCount)} frames in ${fmtInt(S.t.length)} buckets of ${fmtInt(S.framesPerBucket)} frame${S.framesPerBucket === 1 ? '' : 's'}.`}));
      drawAll(defs, canvases, trajNote, S, summary);
    } catch (e) {
      if (F.isAbort(e) || !ctx.alive) return;
      chartsStatus.appendChild(F.errorBox(e));
    }
    ctx.loaded('session');
  };

  // ---------------------------------------------------------------- live

  const BIG = [
    {key: 'competence', label: 'competence', digits: 3},
    {key: 'cpg_weight', label: 'CPG weight', digits: 3},
    {key: 'actor_share', label: 'actor share', digits: 3},
    {key: 'dopamine', label: 'DA', digits: 3},
    {key: 'reward', label: 'reward', digits: 3},
    {key: 'forward_velocity_m_s', label: 'speed (m/s)', digits: 3},
  ];

  F.pages.live = async function (ctx, args) {
    const id = args[0];
    if (!id) throw new Error('Which session? The address needs an id: #/live/ID.');
    const s = await ctx.get(`/api/v1/sessions/${enc(id)}`);
    const summary = parseSummary(s.summary_json);
    let defs = chartDefs('');

    const networkCanvas = el('canvas', {'data-chart': 'network', 'aria-label': 'spike view'});
    const networkNote = el('div', {class: 'network-empty', text: 'spike view: waiting for the robot\u2019s spikes (sent while somebody watches)'});
    const network = el('section', {class: 'chart-card network-card', 'data-chart-card': 'network'},
      el('div', {class: 'chart-head'}, el('h3', {text: 'Network'}),
        el('span', {class: 'muted small', text: 'every neuron, lit when it spikes'})),
      el('div', {class: 'chart-box network-box'}, networkCanvas, networkNote));
    const net = F.networkView(networkCanvas, networkNote);
    const {grid, canvases, trajNote} = chartGrid(defs, network);

    const pillBox = el('span', null, F.pill(s.status));
    const statusLine = el('div', {class: 'live-status', id: 'live-status'});
    const bigValues = {};
    const big = el('div', {class: 'bignums', id: 'bignums'}, BIG.map((b) => {
      bigValues[b.key] = el('div', {class: 'bignum-value', 'data-field': b.key, text: '–'});
      return el('div', {class: 'bignum'}, bigValues[b.key], el('div', {class: 'bignum-label', text: b.label}));
    }));
    const counter = el('div', {class: 'live-counter muted small'});
    const head = el('div', {class: 'page-head'},
      el('h1', null, 'Live session ', el('span', {class: 'mono', text: `#${s.id}`})), pillBox,
      el('div', {class: 'spacer'}),
      el('a', {class: 'btn btn-quiet', href: `#/session/${enc(s.id)}`, text: 'Session page'}),
      s.status === 'live' ? stopControl(ctx, s.id) : null);
    // The info row (duration, frames, stored) read again every 2 s while the session is live.
    let info = infoRow(s);
    F.render(ctx, head, info, statusLine, big, counter, grid);
    const refreshInfo = async () => {
      try {
        const now = await ctx.get(`/api/v1/sessions/${enc(id)}`);
        if (!ctx.alive) return;
        const next = infoRow(now);
        info.replaceWith(next);
        info = next;
      } catch (e) {
        /* aborted, or the server away for a moment: the next tick tries again */
      }
    };
    let ended = s.status !== 'live';
    if (!ended) ctx.interval(() => {
      if (!ended) refreshInfo();
    }, 2000);
    if (s.status !== 'live') {
      const was = {ended: 'has ended', aborted: 'was aborted', interrupted: 'was interrupted (the server stopped; the robot may resume it)'}[s.status] || `is ${s.status}`;
      statusLine.appendChild(el('div', {class: 'note-box', text: `This session ${was}: no frames are coming. The charts show all it recorded.`}));
      counter.hidden = true;
    }

    const buckets = bucketsFor(canvases.competence.parentNode);
    let nextSeq = 0;
    let seeded = false;
    let received = 0;
    let skipped = 0;
    const early = [];
    let charts = [];
    let traj = null;

    const showBig = (frame) => {
      for (const b of BIG) bigValues[b.key].textContent = fmt(num(frame[b.key]), b.digits);
    };
    const showCounter = (frame) => {
      counter.textContent = `${fmtInt(received)} frames received live` + (frame ? ` · last sequence ${frame.sequence} at ${fmt(num(frame.time_s), 2)} s` : '') +
        (skipped ? ` · ${fmtInt(skipped)} skipped (this browser fell behind)` : '');
    };
    const apply = (frames) => {
      let last = null;
      for (const f of frames) {
        const seq = num(f.sequence);
        if (Number.isFinite(seq) && seq < nextSeq) continue;
        if (Number.isFinite(seq)) nextSeq = seq + 1;
        const t = num(f.time_s);
        for (const ch of charts) C.appendFrame(ch, t, f);
        net.push(f);
        if (traj) {
          const x = num(f.x_m), y = num(f.y_m);
          if (Number.isFinite(x) && Number.isFinite(y)) {
            const path = traj.data.datasets.find((d) => d.flockeRole === 'path');
            const end = traj.data.datasets.find((d) => d.flockeRole === 'end');
            const start = traj.data.datasets.find((d) => d.flockeRole === 'start');
            path.data.push({x, y});
            end.data = [{x, y}];
            if (start.data.length === 0) start.data = [{x, y}];
          }
        }
        received++;
        last = f;
      }
      if (!last) return;
      showBig(last);
      showCounter(last);
      for (const ch of charts) C.scheduleUpdate(ch, MAX_POINTS);
      if (traj) C.scheduleUpdate(traj, MAX_POINTS);
    };

    if (s.status === 'live') ctx.subscribe((msg) => {
      if (msg.frames && String(msg.frames.session_id) === String(s.id)) {
        const frames = msg.frames.frames || [];
        if (!seeded) early.push(...frames);
        else apply(frames);
      } else if (msg.error && msg.error.message) {
        // the socket's answer to a watch it refused (not in the contract; the server sends it)
        F.clear(statusLine).appendChild(F.errorBox(`Live frames: ${msg.error.message}`));
      } else if (msg.skipped !== undefined) {
        skipped += num(msg.skipped) || 0;
        showCounter(null);
      } else if (msg.fleet && String(msg.fleet.session_id) === String(s.id) && msg.fleet.kind === 'session_ended') {
        ended = true;
        refreshInfo();
        F.clear(pillBox).appendChild(F.pill('ended'));
        F.clear(statusLine).appendChild(el('div', {class: 'note-box'}, 'The session has ended. ',
          el('a', {href: `#/session/${enc(s.id)}`, text: 'Its session page'}), ' has the summary.'));
        const stop = document.getElementById('stop-form');
        if (stop) stop.remove();
      }
    });
    if (s.status === 'live') ctx.watchSession(s.id);

    const bodyP = bodyOf(ctx, s, summary);
    try {
      const [series, body] = await Promise.all([ctx.get(`/api/v1/sessions/${enc(id)}/series?buckets=${buckets}`), bodyP]);
      if (!ctx.alive) return;
      defs = chartDefs(body);
      const S = C.parseSeries(series);
      drawAll(defs, canvases, trajNote, S, summary);
      charts = defs.map((d) => window.flockeCharts[d.id]).filter(Boolean);
      traj = window.flockeCharts.trajectory || null;
      nextSeq = S.frameCount;
      // the last bucket's first frame gives the big numbers something before the stream
      if (S.t.length) {
        const lastFrame = {};
        for (const [name, c] of Object.entries(S.cols)) lastFrame[name] = c.first[c.first.length - 1];
        showBig(lastFrame);
      }
    } catch (e) {
      if (F.isAbort(e) || !ctx.alive) return;
      statusLine.appendChild(F.errorBox(e));
      // Charts start empty and grow from the stream.
      const empty = {frameCount: 0, framesPerBucket: 1, seq: [], t: [], cols: {}};
      for (const d of defs) for (const c of d.cols) empty.cols[c.name] = {min: [], max: [], first: []};
      empty.cols.x_m = {min: [], max: [], first: []};
      empty.cols.y_m = {min: [], max: [], first: []};
      drawAll(defs, canvases, trajNote, empty, summary);
      charts = defs.map((d) => window.flockeCharts[d.id]).filter(Boolean);
      traj = window.flockeCharts.trajectory || null;
    }
    seeded = true;
    if (early.length) apply(early.splice(0));
    if (s.status === 'live') showCounter(null);
    ctx.loaded('live');
  };

  F.session = {chartDefs, sceneObjects, parseSummary};
})();
