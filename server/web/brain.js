// Brain (#/brain/NAME[?v=VERSION]): the version graph (SVG, graph.js), the selected
// version's counters, the ref log, a diff of two versions, and for admins rollback, undo
// and tag.
'use strict';

(function () {
  const F = window.Flocke;
  const {el, fmtInt, fmtAny, table, card, shortId, isNoId, enc} = F;

  const VERSION_LIMIT = 300;

  function whyKind(why) {
    const w = String(why || '').toLowerCase();
    if (w.startsWith('rollback')) return 'rollback';
    if (w.startsWith('undo')) return 'undo';
    if (w.startsWith('tag')) return 'tag';
    if (w.startsWith('push')) return 'push';
    return 'other';
  }

  function weightTable(title, list) {
    const rows = list.map((w) => {
      const weights = F.num(w.weights);
      const changed = F.num(w.changed);
      const share = weights > 0 ? ` (${((100 * changed) / weights).toFixed(changed && changed < weights / 1000 ? 3 : 1)}%)` : '';
      return {attrs: {class: changed > 0 ? 'changed' : 'unchanged'}, cells: [
        {node: el('span', {class: 'mono', text: w.name || '–'})},
        {text: fmtInt(weights), class: 'num'},
        {text: fmtInt(changed) + share, class: 'num'},
        {text: fmtAny(F.num(w.mean_abs_delta)), class: 'num'},
        {text: fmtAny(F.num(w.max_abs_delta)), class: 'num'},
      ]};
    });
    return el('div', {class: 'diff-part', 'data-diff': title},
      el('h3', {text: title}),
      table(['Name', {text: 'Weights', class: 'num'}, {text: 'Changed', class: 'num'}, {text: 'mean |Δ|', class: 'num'},
        {text: 'max |Δ|', class: 'num'}], rows, {empty: 'none', class: 'compact'}));
  }
  function scalarTable(list) {
    const rows = list.map((s) => {
      const a = F.num(s.from), b = F.num(s.to);
      const same = a === b || (Number.isNaN(a) && Number.isNaN(b));
      return {attrs: {class: same ? 'unchanged' : 'changed'}, cells: [
        {node: el('span', {class: 'mono', text: s.name})},
        {text: fmtAny(a), class: 'num'},
        {text: '→', class: 'arrow'},
        {text: fmtAny(b), class: 'num'},
        {text: same || !Number.isFinite(b - a) ? '' : fmtAny(b - a), class: 'num'},
      ]};
    });
    return el('div', {class: 'diff-part', 'data-diff': 'scalars'}, el('h3', {text: 'Scalars'}),
      table(['Name', {text: 'From', class: 'num'}, '', {text: 'To', class: 'num'}, {text: 'Δ', class: 'num'}], rows, {empty: 'none', class: 'compact'}));
  }
  function diffView(d) {
    const pf = d.parallel_fibres && (d.parallel_fibres.name || F.num(d.parallel_fibres.weights) > 0)
      ? [Object.assign({name: 'parallel fibres'}, d.parallel_fibres, {name: d.parallel_fibres.name || 'parallel fibres'})] : [];
    return el('div', {class: 'diff', 'data-diff-from': d.from, 'data-diff-to': d.to},
      el('p', {class: 'diff-title'}, 'From ', el('code', {class: 'id', title: d.from, text: shortId(d.from)}), ' to ',
        el('code', {class: 'id', title: d.to, text: shortId(d.to)})),
      el('div', {class: 'grid-2'},
        weightTable('Populations', d.populations || []),
        weightTable('Synapse groups', d.synapse_groups || []),
        weightTable('Parallel fibres', pf),
        weightTable('Readouts', d.readouts || [])),
      scalarTable(d.scalars || []));
  }

  function formStatus() {
    return el('div', {class: 'form-status'});
  }
  function showResult(status, content, ok) {
    F.clear(status).appendChild(ok ? el('div', {class: 'ok-box', text: content}) : F.errorBox(content));
  }

  F.pages.brain = async function (ctx, args, query) {
    const name = args[0];
    if (!name) throw new Error('Which brain? The address needs a name: #/brain/NAME.');
    const base = `/api/v1/brains/${enc(name)}`;
    const sel = {a: query.v || null, b: null, reflogRef: 'head'};
    let brain, versions, byId;

    const graphBox = el('div', {class: 'graph-box', id: 'version-graph'});
    const detailBox = el('div', {id: 'version-detail'});
    const reflogBox = el('div', {class: 'table-wrap', id: 'reflog'});
    const diffBox = el('div', {id: 'diff'});
    const fromSel = el('select', {id: 'diff-from', 'aria-label': 'from'});
    const toSel = el('select', {id: 'diff-to', 'aria-label': 'to'});
    const refSel = el('select', {id: 'reflog-ref', 'aria-label': 'ref'});
    const head = el('div', {class: 'page-head'});
    const info = el('div', {class: 'info-row'});
    const note = el('span', {class: 'muted small'});
    const adminBox = el('div');

    async function load() {
      const [b, vl] = await Promise.all([ctx.get(base), ctx.get(`${base}/versions?limit=${VERSION_LIMIT}`)]);
      brain = b;
      versions = vl.versions || [];
      byId = new Map(versions.map((v) => [v.id, v]));
      if (sel.a && !byId.has(sel.a)) {
        const match = versions.find((v) => v.id.startsWith(sel.a));
        sel.a = match ? match.id : null;
      }
      if (!sel.a && brain.head && brain.head.id) sel.a = brain.head.id;
    }

    function refsOf(id) {
      return Object.entries(brain.refs || {}).filter(([, v]) => v === id).map(([r]) => r);
    }

    function drawHead() {
      F.clear(head);
      const refs = Object.keys(brain.refs || {});
      const hasAb = refs.some((r) => r.startsWith('ab/'));
      F.append(head, [el('h1', null, 'Brain ', el('span', {class: 'mono', text: brain.name})),
        el('span', {class: 'tag-soft', text: brain.body || ''}),
        brain.preset ? el('span', {class: 'tag-soft', text: brain.preset}) : null,
        el('div', {class: 'spacer'}),
        hasAb ? el('a', {class: 'btn', href: `#/ab/${enc(brain.name)}`, id: 'ab-link', text: 'A/B runs →'}) : null,
        el('a', {class: 'btn btn-quiet', href: `#/jobs`, text: 'Jobs'})]);
      F.clear(info);
      const hv = brain.head && brain.head.id ? brain.head : null;
      const item = (k, v) => el('div', {class: 'info'}, el('span', {class: 'info-k', text: k}), el('span', {class: 'info-v'}, v));
      F.append(info, [
        item('head', hv ? el('code', {class: 'id', title: hv.id, text: shortId(hv.id)}) : 'no version yet'),
        item('steps', hv ? fmtInt(hv.total_steps) : '–'),
        item('sessions', hv ? fmtInt(hv.session_count) : '–'),
        item('versions', `${versions.length}${versions.length >= VERSION_LIMIT ? '+' : ''}`),
        item('refs', String(refs.length)),
        item('fingerprint', el('code', {text: brain.fingerprint || '–'})),
        item('created', F.timeEl(brain.created_unix_ms))]);
      note.textContent = versions.length >= VERSION_LIMIT ? `the newest ${VERSION_LIMIT} versions` : '';
    }

    function drawGraph() {
      F.clear(graphBox);
      if (versions.length === 0) {
        graphBox.appendChild(el('p', {class: 'muted', text: 'This brain has no version yet.'}));
        return;
      }
      graphBox.appendChild(F.graph.render({
        versions, refs: brain.refs, head: brain.head && brain.head.id, selectedA: sel.a, selectedB: sel.b,
        width: Math.max(560, graphBox.clientWidth - 2),
        onSelect: (id, ev) => {
          if (ev.shiftKey && sel.a && id !== sel.a) {
            sel.b = id;
            syncSelects();
            markSelection();
            drawDetail();
            runDiff();
          } else {
            sel.a = id;
            if (sel.b === id) sel.b = null;
            syncSelects();
            markSelection();
            drawDetail();
          }
        },
      }));
    }

    function markSelection() {
      F.graph.select(graphBox.querySelector('svg'), sel.a, sel.b);
    }

    function versionOption(v) {
      const refs = refsOf(v.id);
      const msg = (v.message || '').slice(0, 40);
      return el('option', {value: v.id, text: `${shortId(v.id)}${refs.length ? ' [' + refs.join(', ') + ']' : ''} ${msg}`});
    }
    function fillSelects() {
      for (const s of [fromSel, toSel]) {
        F.clear(s);
        s.appendChild(el('option', {value: '', text: '— pick a version —'}));
        for (const v of versions) s.appendChild(versionOption(v));
      }
      F.clear(refSel);
      const refs = Object.keys(brain.refs || {}).sort((a, b) => (a === 'head' ? -1 : b === 'head' ? 1 : a.localeCompare(b)));
      if (!refs.includes('head')) refs.unshift('head');
      for (const r of refs) refSel.appendChild(el('option', {value: r, text: r}));
      refSel.value = sel.reflogRef;
      syncSelects();
    }
    function syncSelects() {
      fromSel.value = sel.a || '';
      toSel.value = sel.b || '';
    }

    function drawDetail() {
      F.clear(detailBox);
      const v = sel.a && byId.get(sel.a);
      if (!v) {
        detailBox.appendChild(el('p', {class: 'muted', text: versions.length ? 'Click a version in the graph.' : 'No version to show.'}));
        return;
      }
      const refs = refsOf(v.id);
      const row = (k, ...val) => el('tr', null, el('th', {text: k}), el('td', null, val));
      const parents = (v.parents || []).map((p) => el('a', {href: '#', class: 'id', title: p, text: shortId(p), onclick: (ev) => {
        ev.preventDefault();
        if (byId.has(p)) {
          sel.a = p;
          syncSelects();
          markSelection();
          drawDetail();
        } else F.toast('That parent is older than the versions shown.', 'info');
      }}));
      const t = el('table', {class: 'kv', 'data-version': v.id},
        row('id', el('code', {class: 'id-full', text: v.id})),
        row('refs', refs.length ? refs.map((r) => el('span', {class: `ref ref-${F.graph.refKind(r)}`, text: r})) : el('span', {class: 'muted', text: 'none'})),
        row('message', v.message || el('span', {class: 'muted', text: '(none)'})),
        row('author', `${v.author || '–'}`, el('span', {class: 'muted', text: v.author_kind ? ` (${v.author_kind})` : ''})),
        row('created', F.absTime(v.created_unix_ms), ' ', el('span', {class: 'muted', text: `(${F.relTime(v.created_unix_ms)})`})),
        row('total steps', el('span', {class: 'num-strong', 'data-field': 'total_steps', text: fmtInt(v.total_steps)})),
        row('sessions', el('span', {class: 'num-strong', 'data-field': 'session_count', text: fmtInt(v.session_count)})),
        row('session', isNoId(v.session_id) ? el('span', {class: 'muted', text: 'none'}) : F.sessionLink(v.session_id, false)),
        row('parents', parents.length ? parents.map((p, i) => [i ? ', ' : '', p]) : el('span', {class: 'muted', text: 'none (first version)'})),
        row('content', el('code', {class: 'small', text: v.content_hash ? shortId(v.content_hash) : '–', title: v.content_hash || ''})));
      detailBox.appendChild(t);
      const actions = el('div', {class: 'actions'});
      if (sel.b) actions.appendChild(el('span', {class: 'muted small', text: `B: ${shortId(sel.b)}`}));
      if (F.isAdmin()) {
        actions.appendChild(el('button', {type: 'button', class: 'btn btn-small', text: 'Use as rollback target', onclick: () => {
          const t = document.getElementById('rollback-target');
          if (t) {
            t.value = v.id;
            t.focus();
          }
        }}));
        actions.appendChild(el('button', {type: 'button', class: 'btn btn-small', text: 'Use as tag target', onclick: () => {
          const t = document.getElementById('tag-target');
          if (t) {
            t.value = v.id;
            document.getElementById('tag-name').focus();
          }
        }}));
      }
      if (actions.childNodes.length) detailBox.appendChild(actions);
    }

    async function drawReflog() {
      if (!(brain.refs || {})[sel.reflogRef]) {
        F.clear(reflogBox).appendChild(el('p', {class: 'muted', text: `This brain has no ref ${sel.reflogRef} yet.`}));
        return;
      }
      F.clear(reflogBox).appendChild(el('div', {class: 'loading', text: 'Loading…'}));
      try {
        const log = await ctx.get(`${base}/reflog?ref=${enc(sel.reflogRef)}`);
        const moves = (log.moves || []).slice().sort((a, b) => F.num(b.at_unix_ms) - F.num(a.at_unix_ms));
        const vlink = (id) => {
          if (isNoId(id)) return el('span', {class: 'muted', text: '∅'});
          return el('a', {href: '#', class: 'id', title: id, text: shortId(id), onclick: (ev) => {
            ev.preventDefault();
            if (byId.has(id)) {
              sel.a = id;
              syncSelects();
              markSelection();
              drawDetail();
            }
          }});
        };
        const rows = moves.map((m) => {
          const kind = whyKind(m.why);
          return {attrs: {class: `move move-${kind}`, 'data-why': kind}, cells: [
            {node: F.timeEl(m.at_unix_ms)},
            {node: el('span', {class: 'move-ids'}, vlink(m.old_version), ' → ', vlink(m.new_version))},
            m.who || '–',
            {node: el('span', {class: `why why-${kind}`, text: m.why || '–'})},
          ]};
        });
        F.clear(reflogBox).appendChild(table(['When', 'Move', 'Who', 'Why'], rows, {empty: 'This ref has not moved.', class: 'compact'}));
      } catch (e) {
        if (F.isAbort(e) || !ctx.alive) return;
        F.clear(reflogBox).appendChild(F.errorBox(e));
      }
    }

    async function runDiff() {
      const from = fromSel.value, to = toSel.value;
      F.clear(diffBox);
      if (!from || !to) {
        diffBox.appendChild(el('p', {class: 'muted', text: 'Pick two versions: click one (A), shift-click another (B), or use the two lists.'}));
        return;
      }
      diffBox.appendChild(el('div', {class: 'loading', text: 'Comparing…'}));
      try {
        const d = await ctx.get(`${base}/diff?from=${enc(from)}&to=${enc(to)}`);
        if (!ctx.alive) return;
        F.clear(diffBox).appendChild(diffView(d));
      } catch (e) {
        if (F.isAbort(e) || !ctx.alive) return;
        F.clear(diffBox).appendChild(F.errorBox(e));
      }
    }

    function fillRefSelect(s, value) {
      F.clear(s);
      const refs = Object.keys(brain.refs || {}).sort((a, b) => (a === 'head' ? -1 : b === 'head' ? 1 : a.localeCompare(b)));
      if (!refs.includes('head')) refs.unshift('head');
      for (const r of refs) s.appendChild(el('option', {value: r, text: r}));
      s.value = refs.includes(value) ? value : 'head';
    }

    function adminForms() {
      F.clear(adminBox);
      if (!F.isAdmin() || versions.length === 0) return;
      const refOptions = (id, def) => {
        const s = el('select', {id, 'data-ref-select': ''});
        fillRefSelect(s, def);
        return s;
      };
      const after = async (status, promise, what) => {
        try {
          const pos = await promise;
          showResult(status, `${what}: ${pos.ref} → ${shortId(pos.version)}`, true);
          F.toast(`${what}: ${pos.ref} → ${shortId(pos.version)}`, 'ok');
          await refresh();
        } catch (e) {
          if (!ctx.alive) return;
          showResult(status, e, false);
        }
      };

      const rbRef = refOptions('rollback-ref', 'head');
      const rbTarget = el('input', {id: 'rollback-target', type: 'text', placeholder: 'version id, prefix, ref or ref~N', required: true, spellcheck: 'false', value: sel.a || ''});
      const rbWhy = el('input', {id: 'rollback-why', type: 'text', placeholder: 'why (optional)'});
      const rbStatus = formStatus();
      const rb = el('form', {class: 'form', id: 'rollback-form'},
        el('h3', {text: 'Rollback'}),
        el('label', null, 'Ref', rbRef), el('label', null, 'Target', rbTarget), el('label', null, 'Why', rbWhy),
        el('button', {type: 'submit', class: 'btn btn-danger', text: 'Roll back'}), rbStatus);
      rb.addEventListener('submit', (ev) => {
        ev.preventDefault();
        after(rbStatus, F.api.post(`${base}/rollback`, {ref: rbRef.value, target: rbTarget.value.trim(), why: rbWhy.value}), 'rolled back');
      });

      const unRef = refOptions('undo-ref', 'head');
      const unStatus = formStatus();
      const un = el('form', {class: 'form', id: 'undo-form'},
        el('h3', {text: 'Undo'}),
        el('p', {class: 'muted small', text: 'Moves the ref back to where it was before its last move.'}),
        el('label', null, 'Ref', unRef),
        el('button', {type: 'submit', class: 'btn', text: 'Undo last move'}), unStatus);
      un.addEventListener('submit', (ev) => {
        ev.preventDefault();
        after(unStatus, F.api.post(`${base}/undo`, {ref: unRef.value}), 'undone');
      });

      const tagName = el('input', {id: 'tag-name', type: 'text', placeholder: 'best', required: true, spellcheck: 'false'});
      const tagTarget = el('input', {id: 'tag-target', type: 'text', placeholder: 'version spec ("" = head)', spellcheck: 'false', value: sel.a || ''});
      const tagStatus = formStatus();
      const tg = el('form', {class: 'form', id: 'tag-form'},
        el('h3', {text: 'Tag'}),
        el('label', null, 'Tag', tagName), el('label', null, 'Target', tagTarget),
        el('button', {type: 'submit', class: 'btn', text: 'Tag'}), tagStatus);
      tg.addEventListener('submit', (ev) => {
        ev.preventDefault();
        after(tagStatus, F.api.post(`${base}/tag`, {tag: tagName.value.trim(), target: tagTarget.value.trim()}), 'tagged');
      });
      adminBox.appendChild(card('Admin', el('div', {class: 'forms-row'}, rb, un, tg)));
    }

    async function refresh() {
      await load();
      if (!ctx.alive) return;
      drawHead();
      drawGraph();
      fillSelects();
      drawDetail();
      for (const s of adminBox.querySelectorAll('select[data-ref-select]')) fillRefSelect(s, s.value);
      await drawReflog();
    }

    await load();
    fromSel.addEventListener('change', () => {
      sel.a = fromSel.value || null;
      markSelection();
      drawDetail();
      runDiff();
    });
    toSel.addEventListener('change', () => {
      sel.b = toSel.value || null;
      markSelection();
      drawDetail();
      runDiff();
    });
    refSel.addEventListener('change', () => {
      sel.reflogRef = refSel.value;
      drawReflog();
    });
    const compareBtn = el('button', {type: 'button', class: 'btn', id: 'diff-run', text: 'Compare', onclick: runDiff});
    const swapBtn = el('button', {type: 'button', class: 'btn btn-quiet', title: 'swap', text: '⇅', onclick: () => {
      [sel.a, sel.b] = [sel.b, sel.a];
      syncSelects();
      markSelection();
      drawDetail();
      runDiff();
    }});

    F.render(ctx, head, info,
      el('div', {class: 'brain-layout'},
        card(el('div', {class: 'card-title-row'}, el('h2', {text: 'Versions'}), note,
          el('span', {class: 'muted small hint', text: 'click: select · shift-click: compare with the selected'})), graphBox),
        el('div', {class: 'side'},
          card('Version', detailBox),
          card(el('div', {class: 'card-title-row'}, el('h2', {text: 'Ref log'}), refSel), reflogBox))),
      versions.length ? card(el('div', {class: 'card-title-row'}, el('h2', {text: 'Diff'}),
        el('div', {class: 'diff-pick'}, el('span', {class: 'chip chip-a', text: 'A'}), fromSel, swapBtn,
          el('span', {class: 'chip chip-b', text: 'B'}), toSel, compareBtn)), diffBox) : null,
      adminBox);
    drawHead();
    drawGraph();
    fillSelects();
    drawDetail();
    adminForms();
    runDiff();
    await drawReflog();

    const onResize = F.throttle(() => {
      if (ctx.alive) drawGraph();
    }, 250);
    window.addEventListener('resize', onResize);
    ctx.onCleanup(() => {
      window.removeEventListener('resize', onResize);
      onResize.cancel();
    });
    ctx.loaded('brain');
  };
})();
