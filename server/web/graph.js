// The version graph of a brain as SVG: one row per version (children above parents, the
// newest first), lanes like `git log --graph`, edges to each parent, the refs as labels.
'use strict';

(function () {
  const F = window.Flocke;
  const {svg} = F;
  const G = (F.graph = {});

  const ROW = 30;
  const LANE = 16;
  const PAD = 14;
  const LANE_COLORS = ['#2563eb', '#16a34a', '#9333ea', '#ea580c', '#0891b2', '#db2777', '#ca8a04', '#475569'];

  // head | tag | ab | job | session ("<robot>/<session>" and other branches with a slash)
  G.refKind = function (ref) {
    if (ref === 'head') return 'head';
    if (ref.startsWith('ab/')) return 'ab';
    if (/^job-\d+$/.test(ref)) return 'job';
    if (ref.includes('/')) return 'session';
    return 'tag';
  };
  const KIND_ORDER = {head: 0, tag: 1, job: 2, session: 3, ab: 4};

  // Versions -> order (children first), each one's lane, the edges and the stubs (parents
  // not in the list).
  G.layout = function (versions) {
    const byId = new Map(versions.map((v) => [v.id, v]));
    // Topological order (a child before its parents), otherwise as listed (newest first).
    const index = new Map(versions.map((v, i) => [v.id, i]));
    const children = new Map(versions.map((v) => [v.id, 0]));
    for (const v of versions) for (const p of v.parents || []) if (children.has(p)) children.set(p, children.get(p) + 1);
    const ready = versions.filter((v) => children.get(v.id) === 0);
    const order = [];
    while (ready.length) {
      ready.sort((a, b) => index.get(a.id) - index.get(b.id));
      const v = ready.shift();
      order.push(v);
      for (const p of v.parents || []) {
        if (!children.has(p)) continue;
        const n = children.get(p) - 1;
        children.set(p, n);
        if (n === 0) ready.push(byId.get(p));
      }
    }
    if (order.length < versions.length) {
      // A cycle cannot happen in a store of hashes; keep whatever is left, as listed.
      const seen = new Set(order.map((v) => v.id));
      for (const v of versions) if (!seen.has(v.id)) order.push(v);
    }

    const lanes = [];
    const free = () => {
      const i = lanes.indexOf(null);
      if (i >= 0) return i;
      lanes.push(null);
      return lanes.length - 1;
    };
    const pos = new Map();
    const edges = [];
    const stubs = [];
    let width = 1;
    order.forEach((v, row) => {
      const incoming = [];
      lanes.forEach((x, i) => {
        if (x === v.id) incoming.push(i);
      });
      const lane = incoming.length ? incoming[0] : free();
      for (const i of incoming) lanes[i] = null;
      pos.set(v.id, {lane, row});
      const parents = v.parents || [];
      parents.forEach((p, k) => {
        if (!byId.has(p)) {
          stubs.push({id: v.id, lane});
          return;
        }
        const existing = lanes.indexOf(p);
        let via;
        if (existing >= 0) via = existing;
        else if (k === 0 && lanes[lane] === null) {
          via = lane;
          lanes[lane] = p;
        } else {
          via = free();
          lanes[via] = p;
        }
        edges.push({from: v.id, to: p, via});
      });
      width = Math.max(width, lanes.length, lane + 1);
    });
    return {order, pos, edges, stubs, lanes: width};
  };

  let measureCtx = null;
  function textWidth(text, font) {
    if (!measureCtx) measureCtx = document.createElement('canvas').getContext('2d');
    measureCtx.font = font;
    return measureCtx.measureText(text).width;
  }
  function truncate(text, font, max) {
    if (max <= 10) return '';
    if (textWidth(text, font) <= max) return text;
    let lo = 0, hi = text.length;
    while (lo < hi) {
      const mid = (lo + hi + 1) >> 1;
      if (textWidth(text.slice(0, mid) + '…', font) <= max) lo = mid;
      else hi = mid - 1;
    }
    return lo > 0 ? text.slice(0, lo) + '…' : '';
  }
  const FONT = '12px system-ui, -apple-system, "Segoe UI", Roboto, Arial, sans-serif';
  const MONO = '12px ui-monospace, "SFMono-Regular", Menlo, Consolas, "DejaVu Sans Mono", monospace';
  const SMALL = '11px system-ui, -apple-system, "Segoe UI", Roboto, Arial, sans-serif';

  // Marks the rows of versions a and b as selected, in place (rows keep their elements).
  G.select = function (root, a, b) {
    if (!root) return;
    for (const g of root.querySelectorAll('g.vg-row')) {
      g.classList.toggle('vg-sel-a', g.dataset.version === a);
      g.classList.toggle('vg-sel-b', g.dataset.version === b);
    }
  };

  // opts: {versions, refs (ref -> id), head, selectedA, selectedB, width, onSelect(id, ev)}
  G.render = function (opts) {
    const L = G.layout(opts.versions);
    const labels = new Map();
    for (const [ref, id] of Object.entries(opts.refs || {})) {
      if (!labels.has(id)) labels.set(id, []);
      labels.get(id).push(ref);
    }
    for (const list of labels.values()) {
      list.sort((a, b) => KIND_ORDER[G.refKind(a)] - KIND_ORDER[G.refKind(b)] || a.localeCompare(b));
    }
    const graphW = PAD + L.lanes * LANE + 4;
    const width = Math.max(560, opts.width || 760);
    const height = Math.max(1, L.order.length) * ROW + 8;
    const laneX = (lane) => PAD + lane * LANE;
    const rowY = (row) => 4 + row * ROW + ROW / 2;

    const root = svg('svg', {class: 'vgraph', width, height, viewBox: `0 0 ${width} ${height}`, 'data-graph': 'versions',
      role: 'img', 'aria-label': 'version graph'});
    const gRows = svg('g', {class: 'vg-rows'});
    const gEdges = svg('g', {class: 'vg-edges'});
    const gNodes = svg('g', {class: 'vg-nodes'});
    root.append(gRows, gEdges, gNodes);

    const idX = graphW + 6;
    const labelX = idX + textWidth('0'.repeat(12), MONO) + 12;
    const metaRight = width - 8;

    L.order.forEach((v, row) => {
      const y = rowY(row);
      const isHead = v.id === opts.head;
      let cls = 'vg-row';
      if (v.id === opts.selectedA) cls += ' vg-sel-a';
      if (v.id === opts.selectedB) cls += ' vg-sel-b';
      if (isHead) cls += ' vg-head';
      const g = svg('g', {class: cls, 'data-version': v.id, tabindex: 0});
      g.appendChild(svg('title', {text: `${v.id}\n${v.message || ''}\n${v.author_kind || ''} ${v.author || ''}, ${F.absTime(v.created_unix_ms)}`}));
      g.appendChild(svg('rect', {class: 'vg-bg', x: 0, y: y - ROW / 2, width, height: ROW, rx: 4}));
      g.appendChild(svg('text', {class: 'vg-id', x: idX, y: y + 4, text: F.shortId(v.id)}));
      // labels
      let x = labelX;
      const refs = labels.get(v.id) || [];
      const shown = refs.slice(0, 4);
      for (const ref of shown) {
        const kind = G.refKind(ref);
        const w = textWidth(ref, SMALL) + 12;
        const lg = svg('g', {class: `vg-label vg-label-${kind}`});
        lg.appendChild(svg('rect', {x, y: y - 9, width: w, height: 18, rx: 9}));
        lg.appendChild(svg('text', {x: x + 6, y: y + 4, text: ref}));
        g.appendChild(lg);
        x += w + 4;
      }
      if (refs.length > shown.length) {
        const more = `+${refs.length - shown.length}`;
        const w = textWidth(more, SMALL) + 12;
        const lg = svg('g', {class: 'vg-label vg-label-more'});
        lg.appendChild(svg('title', {text: refs.slice(shown.length).join('\n')}));
        lg.appendChild(svg('rect', {x, y: y - 9, width: w, height: 18, rx: 9}));
        lg.appendChild(svg('text', {x: x + 6, y: y + 4, text: more}));
        g.appendChild(lg);
        x += w + 4;
      }
      const meta = `${v.author || v.author_kind || ''} · ${F.relTime(v.created_unix_ms)}`;
      const metaW = textWidth(meta, SMALL);
      g.appendChild(svg('text', {class: 'vg-meta', x: metaRight, y: y + 4, 'text-anchor': 'end', text: meta}));
      const msg = truncate(v.message || '', FONT, metaRight - metaW - 12 - (x + 4));
      if (msg) g.appendChild(svg('text', {class: 'vg-msg', x: x + 4, y: y + 4, text: msg}));
      g.addEventListener('click', (ev) => opts.onSelect && opts.onSelect(v.id, ev));
      g.addEventListener('keydown', (ev) => {
        if ((ev.key === 'Enter' || ev.key === ' ') && opts.onSelect) {
          ev.preventDefault();
          opts.onSelect(v.id, ev);
        }
      });
      gRows.appendChild(g);
    });

    for (const e of L.edges) {
      const a = L.pos.get(e.from);
      const b = L.pos.get(e.to);
      const x1 = laneX(a.lane), y1 = rowY(a.row);
      const xv = laneX(e.via);
      const x2 = laneX(b.lane), y2 = rowY(b.row);
      let d = `M${x1},${y1}`;
      const adjacent = b.row - a.row <= 1;
      if (adjacent || (xv !== x1 && xv !== x2 && b.row - a.row <= 2)) {
        d += x1 === x2 ? ` L${x2},${y2}` : ` C${x1},${y1 + ROW / 2} ${x2},${y2 - ROW / 2} ${x2},${y2}`;
      } else {
        // out of the child's lane into the edge's lane, down it, into the parent's lane
        if (xv !== x1) d += ` C${x1},${y1 + ROW / 2} ${xv},${y1 + ROW / 2} ${xv},${y1 + ROW}`;
        if (xv !== x2) d += ` L${xv},${y2 - ROW} C${xv},${y2 - ROW / 2} ${x2},${y2 - ROW / 2} ${x2},${y2}`;
        else d += ` L${x2},${y2}`;
      }
      gEdges.appendChild(svg('path', {d, class: 'vg-edge', stroke: LANE_COLORS[e.via % LANE_COLORS.length]}));
    }
    for (const s of L.stubs) {
      const p = L.pos.get(s.id);
      const x = laneX(s.lane), y = rowY(p.row);
      gEdges.appendChild(svg('path', {d: `M${x},${y} L${x},${y + ROW * 0.7}`, class: 'vg-edge vg-stub',
        stroke: LANE_COLORS[s.lane % LANE_COLORS.length]}));
    }
    L.order.forEach((v, row) => {
      const p = L.pos.get(v.id);
      const isHead = v.id === opts.head;
      const color = LANE_COLORS[p.lane % LANE_COLORS.length];
      const x = laneX(p.lane), y = rowY(row);
      if (isHead) gNodes.appendChild(svg('circle', {cx: x, cy: y, r: 8.5, class: 'vg-head-ring'}));
      gNodes.appendChild(svg('circle', {cx: x, cy: y, r: isHead ? 6 : 4.5, fill: color, class: 'vg-node' + (isHead ? ' vg-node-head' : '')}));
    });
    return root;
  };
})();
