// Charts: Chart.js 3.9.1 (global `Chart`, /assets/chart.min.js) set up once, every chart
// kept in window.flockeCharts[id] (its canvas has data-chart="id") so tests can read the
// data, a session's Series turned into {x, y} points, and live points appended.
'use strict';

(function () {
  const F = window.Flocke;
  const {el, num} = F;
  const registry = window.flockeCharts;
  const C = (F.charts = {});

  C.palette = ['#2563eb', '#dc2626', '#16a34a', '#9333ea', '#ea580c', '#0891b2', '#ca8a04', '#db2777',
    '#475569', '#65a30d', '#7c3aed', '#0d9488'];
  C.armColors = {a: '#2563eb', b: '#16a34a', c: '#ea580c'};

  function alpha(hex, a) {
    const n = parseInt(hex.slice(1), 16);
    return `rgba(${(n >> 16) & 255}, ${(n >> 8) & 255}, ${n & 255}, ${a})`;
  }
  C.alpha = alpha;

  C.available = () => typeof window.Chart === 'function';

  if (C.available()) {
    const d = window.Chart.defaults;
    d.animation = false;
    d.responsive = true;
    d.maintainAspectRatio = false;
    d.font.family = 'system-ui, -apple-system, "Segoe UI", Roboto, "Helvetica Neue", Arial, sans-serif';
    d.font.size = 11;
    d.color = '#475569';
    d.borderColor = '#e5e7eb';
    d.elements.point.radius = 0;
    d.elements.point.hoverRadius = 3;
    d.elements.line.borderWidth = 1.5;
    d.elements.line.tension = 0;
    d.plugins.legend.labels.boxWidth = 10;
    d.plugins.legend.labels.boxHeight = 10;
    d.plugins.legend.labels.padding = 8;
    d.plugins.tooltip.animation = false;
  }

  // Creates (or replaces) the chart `id` on `canvas` and registers it.
  C.make = function (id, canvas, config) {
    if (!C.available()) throw new Error('Charts cannot be drawn: /assets/chart.min.js did not load.');
    if (registry[id]) {
      registry[id].destroy();
      delete registry[id];
    }
    canvas.dataset.chart = id;
    const chart = new window.Chart(canvas.getContext('2d'), config);
    chart.$flockeId = id;
    registry[id] = chart;
    return chart;
  };
  C.destroyAll = function () {
    for (const id of Object.keys(registry)) {
      try {
        registry[id].destroy();
      } catch (e) {
        /* already gone */
      }
      delete registry[id];
    }
    pending.clear();
  };

  // <section class="chart-card"><h3>title</h3><div class="chart-box"><canvas data-chart=id>
  C.card = function (id, title, opts) {
    opts = opts || {};
    const canvas = el('canvas', {'data-chart': id, 'aria-label': title, role: 'img'});
    const box = el('div', {class: 'chart-box'}, canvas);
    const head = el('div', {class: 'chart-head'}, el('h3', {text: title}), opts.note ? el('span', {class: 'chart-note', text: opts.note}) : null);
    const section = el('section', {class: 'chart-card' + (opts.wide ? ' chart-wide' : '') + (opts.span2 ? ' chart-span2' : ''), 'data-chart-card': id}, head, box);
    return {section, canvas, box, head};
  };

  // ---------------------------------------------------------------- series

  // The Series message as arrays of numbers: {frameCount, framesPerBucket, seq, t, cols}.
  C.parseSeries = function (s) {
    const cols = {};
    for (const c of s.columns || []) {
      cols[c.name] = {min: (c.min || []).map(num), max: (c.max || []).map(num), first: (c.first || []).map(num)};
    }
    return {
      sessionId: s.session_id,
      frameCount: num(s.frame_count) || 0,
      framesPerBucket: num(s.frames_per_bucket) || 1,
      seq: (s.first_sequence || []).map(num),
      t: (s.time_s || []).map(num),
      cols,
    };
  };
  const finiteOrNull = (v) => (Number.isFinite(v) ? v : null);
  C.points = function (xs, ys) {
    const out = new Array(Math.min(xs.length, ys.length));
    for (let i = 0; i < out.length; i++) out[i] = {x: xs[i], y: finiteOrNull(ys[i])};
    return out;
  };

  // The value of a series column in a live Frame: "competence", "joint_angle_rad[3]".
  C.frameValue = function (frame, column) {
    const m = /^([a-z_]+)\[(\d+)\]$/.exec(column);
    const v = m ? (frame[m[1]] || [])[Number(m[2])] : frame[column];
    return finiteOrNull(num(v));
  };

  // Legend entries: a band's min line is hidden, the max line's entry named for the column.
  const legendLabels = {
    filter: (item, data) => !data.datasets[item.datasetIndex].flockeHideLegend,
    generateLabels(chart) {
      const items = window.Chart.defaults.plugins.legend.labels.generateLabels(chart);
      for (const it of items) {
        const ds = chart.data.datasets[it.datasetIndex];
        if (ds && ds.flockeLegend) it.text = ds.flockeLegend;
      }
      return items;
    },
  };

  // A line chart over time of series columns. def: {cols: [{name, label, color, axis}],
  // band: bool (min/max band per column, else the bucket's first value), y, y2 (axes)}.
  C.seriesChart = function (id, canvas, def, S) {
    const datasets = [];
    def.cols.forEach((col, i) => {
      const c = S.cols[col.name];
      if (!c) return;
      const color = col.color || C.palette[i % C.palette.length];
      const base = {flockeColumn: col.name, borderColor: color, backgroundColor: alpha(color, 0.2), yAxisID: col.axis || 'y'};
      if (def.band) {
        datasets.push(Object.assign({}, base, {label: `${col.label} max`, flockeLegend: col.label, flockeStat: 'max',
          data: C.points(S.t, c.max), borderWidth: 1.2, fill: false}));
        datasets.push(Object.assign({}, base, {label: `${col.label} min`, flockeHideLegend: true, flockeStat: 'min',
          data: C.points(S.t, c.min), borderWidth: 1.2, fill: '-1'}));
      } else {
        datasets.push(Object.assign({}, base, {label: col.label, flockeStat: 'first', data: C.points(S.t, c.first),
          borderWidth: 1.2, fill: false}));
      }
    });
    const scales = {
      x: {type: 'linear', title: {display: true, text: 'time (s)'}, ticks: {maxTicksLimit: 8}},
      y: Object.assign({type: 'linear', ticks: {maxTicksLimit: 6}}, def.y || {}),
    };
    if (def.y2) scales.y2 = Object.assign({type: 'linear', position: 'right', grid: {drawOnChartArea: false}, ticks: {maxTicksLimit: 6}}, def.y2);
    const visible = datasets.filter((d) => !d.flockeHideLegend).length;
    return C.make(id, canvas, {
      type: 'line',
      data: {datasets},
      options: {
        parsing: false,
        normalized: true,
        spanGaps: false,
        interaction: {mode: 'index', intersect: false},
        scales,
        plugins: {
          legend: {display: visible > 1, position: 'top', align: 'end', labels: legendLabels},
          tooltip: {
            callbacks: {
              title: (items) => (items.length ? `t = ${F.fmt(items[0].parsed.x, 2)} s` : ''),
              label: (item) => `${item.dataset.label}: ${F.fmt(item.parsed.y, 4)}`,
            },
          },
        },
      },
    });
  };

  // ---------------------------------------------------------------- live appends

  const pending = new Set();
  let flushTimer = null;
  // Redraws the changed charts at most every 100 ms (a frames message may come 20 times a
  // second), each with update('none'), first dropping the oldest points past `max` (kept
  // on the chart as $flockeMax) from every dataset.
  C.scheduleUpdate = function (chart, max) {
    if (max) chart.$flockeMax = max;
    pending.add(chart);
    if (flushTimer) return;
    flushTimer = setTimeout(() => {
      flushTimer = null;
      for (const c of Array.from(pending)) {
        pending.delete(c);
        if (!c.canvas) continue; // destroyed
        const max = c.$flockeMax;
        if (max) for (const ds of c.data.datasets) if (ds.data.length > max) ds.data.splice(0, ds.data.length - max);
        if (c.$flockeEqualAxes) C.equalizeAxes(c);
        else c.update('none');
      }
    }, 100);
  };

  // Appends one point per dataset of a series chart (scheduleUpdate trims them).
  C.appendFrame = function (chart, x, frame) {
    for (const ds of chart.data.datasets) {
      if (ds.flockeColumn) ds.data.push({x, y: C.frameValue(frame, ds.flockeColumn)});
    }
  };

  // ---------------------------------------------------------------- equal axes

  // Sets x and y ranges so one metre is as long on both axes (a map seen from above).
  C.equalizeAxes = function (chart) {
    if (!chart.canvas) return;
    let minX = Infinity, maxX = -Infinity, minY = Infinity, maxY = -Infinity;
    for (const ds of chart.data.datasets) {
      for (const p of ds.data) {
        if (p === null || !Number.isFinite(p.x) || !Number.isFinite(p.y)) continue;
        if (p.x < minX) minX = p.x;
        if (p.x > maxX) maxX = p.x;
        if (p.y < minY) minY = p.y;
        if (p.y > maxY) maxY = p.y;
      }
    }
    if (!Number.isFinite(minX)) {
      minX = -1; maxX = 1; minY = -1; maxY = 1;
    }
    const pad = Math.max(0.1, 0.06 * Math.max(maxX - minX, maxY - minY));
    minX -= pad; maxX += pad; minY -= pad; maxY += pad;
    for (let pass = 0; pass < 2; pass++) {
      const a = chart.chartArea;
      if (!a || a.right - a.left < 10 || a.bottom - a.top < 10) {
        chart.update('none');
        continue;
      }
      const w = a.right - a.left;
      const h = a.bottom - a.top;
      const perPx = Math.max((maxX - minX) / w, (maxY - minY) / h);
      const cx = (minX + maxX) / 2;
      const cy = (minY + maxY) / 2;
      const sx = chart.options.scales.x;
      const sy = chart.options.scales.y;
      sx.min = cx - (perPx * w) / 2;
      sx.max = cx + (perPx * w) / 2;
      sy.min = cy - (perPx * h) / 2;
      sy.max = cy + (perPx * h) / 2;
      chart.update('none');
    }
  };

  const axisTick = (v) => {
    const a = Math.abs(v);
    return a >= 100 ? v.toFixed(0) : a >= 10 ? v.toFixed(1) : v.toFixed(2);
  };
  C.axisTick = axisTick;

  // A scatter of (x, y) in metres with equal scales; datasets as given.
  C.mapChart = function (id, canvas, datasets) {
    const chart = C.make(id, canvas, {
      type: 'scatter',
      data: {datasets},
      options: {
        parsing: false,
        normalized: true,
        interaction: {mode: 'nearest', intersect: true},
        onResize: (c) => setTimeout(() => C.equalizeAxes(c), 0),
        scales: {
          x: {type: 'linear', title: {display: true, text: 'x (m)'}, ticks: {maxTicksLimit: 9, includeBounds: false, callback: axisTick}},
          y: {type: 'linear', title: {display: true, text: 'y (m)'}, ticks: {maxTicksLimit: 9, includeBounds: false, callback: axisTick}},
        },
        plugins: {
          legend: {display: true, position: 'top', align: 'end'},
          tooltip: {callbacks: {label: (item) => `${item.dataset.label}: (${F.fmt(item.parsed.x, 2)}, ${F.fmt(item.parsed.y, 2)}) m`}},
        },
      },
    });
    chart.$flockeEqualAxes = true;
    C.equalizeAxes(chart);
    return chart;
  };
})();
