// Fleet (#/fleet, the default): robots, live and recent sessions, the server's figures,
// the brains; refreshed from the live socket's fleet events at most once a second.
// Brains (#/brains): the brains as a table.
'use strict';

(function () {
  const F = window.Flocke;
  const {el, fmt, fmtInt, table, card, num, isNoId} = F;

  function robotsTable(list) {
    const rows = (list.robots || []).slice().sort((a, b) => (b.online - a.online) || a.name.localeCompare(b.name)).map((r) => {
      const live = !isNoId(r.session_id);
      return {attrs: {'data-robot': r.name}, cells: [
        {node: el('span', {class: 'robot-name'}, F.dot(r.online), ' ', el('span', {class: 'mono', text: r.name}))},
        {node: F.timeEl(r.last_seen_unix_ms)},
        {node: live ? F.sessionLink(r.session_id, true) : el('span', {class: 'muted', text: 'none'})},
        {node: F.brainLink(r.brain)},
        {node: F.versionLink(r.brain, r.version)},
        {node: live ? meter(num(r.competence)) : dash(), class: 'num'},
        {node: live ? meter(num(r.cpg_weight)) : dash(), class: 'num'},
        {node: live ? meter(num(r.actor_share)) : dash(), class: 'num'},
      ]};
    });
    return table(['Robot', 'Last seen', 'Session', 'Brain', 'Version', {text: 'Competence', class: 'num'},
      {text: 'CPG weight', class: 'num'}, {text: 'Actor share', class: 'num'}], rows,
    {empty: 'No robot has been registered yet.', class: 'robots'});
  }
  const dash = () => el('span', {class: 'muted', text: '–'});
  // A number in [0, 1] with a thin bar under it.
  function meter(v) {
    const bar = el('span', {class: 'meter-fill'});
    if (Number.isFinite(v)) bar.style.width = `${Math.max(0, Math.min(1, v)) * 100}%`;
    return el('span', {class: 'meter'}, el('span', {class: 'meter-value', text: fmt(v, 3)}), el('span', {class: 'meter-bar'}, bar));
  }
  F.meter = meter;

  function sessionsTable(list, opts) {
    const rows = (list.sessions || []).map((s) => ({attrs: {'data-session': s.id}, cells: [
      {node: F.sessionLink(s.id, s.status === 'live')},
      {node: F.pill(s.status)},
      {node: el('span', {class: 'mono', text: s.robot || '–'})},
      {node: F.brainLink(s.brain)},
      s.kind || '–',
      {node: F.timeEl(s.started_unix_ms)},
      {text: s.status === 'live' ? F.duration((Date.now() - num(s.started_unix_ms)) / 1000)
        : F.duration((num(s.ended_unix_ms) - num(s.started_unix_ms)) / 1000), class: 'num'},
      {text: fmtInt(s.frame_count), class: 'num'},
    ]}));
    return table(['Session', 'Status', 'Robot', 'Brain', 'Kind', 'Started', {text: 'Duration', class: 'num'},
      {text: 'Frames', class: 'num'}], rows, {empty: opts.empty});
  }

  function serverFigures(s) {
    const fig = (label, value, sub) => el('div', {class: 'figure'}, el('div', {class: 'figure-value', text: value}),
      el('div', {class: 'figure-label', text: label}), sub ? el('div', {class: 'figure-sub', text: sub}) : null);
    return el('div', {class: 'figures'},
      fig('uptime', F.duration(s.uptime_s)),
      fig('connections', fmtInt(s.connections)),
      fig('live sessions', fmtInt(s.live_sessions)),
      fig('jobs', `${fmtInt(s.running_jobs)} running`, `${fmtInt(s.queued_jobs)} queued`),
      fig('brains', fmtInt(s.brains)),
      fig('store', F.bytes(s.store_bytes), s.data_dir || ''));
  }

  function brainsTable(list, full) {
    const rows = (list.brains || []).slice().sort((a, b) => a.name.localeCompare(b.name)).map((b) => {
      const refs = Object.keys(b.refs || {});
      const ab = refs.some((r) => r.startsWith('ab/'));
      const head = b.head && b.head.id ? b.head : null;
      const cells = [
        {node: el('a', {href: `#/brain/${F.enc(b.name)}`, class: 'strong', text: b.name})},
        b.body || '–',
        {node: head ? F.versionLink(b.name, head.id) : el('span', {class: 'muted', text: 'no version'})},
        {text: head ? fmtInt(head.total_steps) : '–', class: 'num'},
        {text: head ? fmtInt(head.session_count) : '–', class: 'num'},
      ];
      if (full) {
        cells.splice(2, 0, b.preset || '–');
        cells.push({text: String(refs.length), class: 'num'});
        cells.push({node: F.timeEl(b.created_unix_ms)});
      }
      cells.push({node: ab ? el('a', {href: `#/ab/${F.enc(b.name)}`, text: 'A/B'}) : el('span', {class: 'muted', text: ''})});
      return {attrs: {'data-brain': b.name}, cells};
    });
    const heads = ['Brain', 'Body', 'Head', {text: 'Steps', class: 'num'}, {text: 'Sessions', class: 'num'}];
    if (full) {
      heads.splice(2, 0, 'Preset');
      heads.push({text: 'Refs', class: 'num'});
      heads.push('Created');
    }
    heads.push('');
    return table(heads, rows, {empty: 'No brain yet.'});
  }

  F.pages.fleet = async function (ctx) {
    const robotsBox = el('div', {class: 'table-wrap', id: 'fleet-robots'});
    const liveBox = el('div', {class: 'table-wrap', id: 'fleet-live'});
    const recentBox = el('div', {class: 'table-wrap', id: 'fleet-recent'});
    const serverBox = el('div', {id: 'fleet-server'});
    const brainsBox = el('div', {class: 'table-wrap', id: 'fleet-brains'});
    const stamp = el('span', {class: 'muted small'});

    // Each part shows its own error; the page loads whatever answers.
    const part = async (box, path, draw) => {
      try {
        const data = await ctx.get(path);
        if (!ctx.alive) return;
        F.clear(box).appendChild(draw(data));
      } catch (e) {
        if (F.isAbort(e) || !ctx.alive) return;
        F.clear(box).appendChild(F.errorBox(e));
      }
    };
    const loadFleet = () => Promise.all([
      part(robotsBox, '/api/v1/robots', robotsTable),
      part(liveBox, '/api/v1/sessions?live_only=true', (l) => sessionsTable(l, {empty: 'No session is live.'})),
      part(recentBox, '/api/v1/sessions?limit=12', (l) => sessionsTable(l, {empty: 'No session yet.'})),
      part(serverBox, '/api/v1/server', serverFigures),
    ]).then(() => {
      stamp.textContent = 'updated ' + new Date().toLocaleTimeString();
    });

    F.render(ctx,
      el('div', {class: 'page-head'}, el('h1', {text: 'Fleet'}), stamp),
      serverBox,
      card('Robots', robotsBox),
      el('div', {class: 'grid-2'}, card('Live sessions', liveBox), card('Recent sessions', recentBox)),
      card(el('div', {class: 'card-title-row'}, el('h2', {text: 'Brains'}), el('a', {href: '#/brains', class: 'small', text: 'all brains →'})), brainsBox));

    await Promise.all([loadFleet(), part(brainsBox, '/api/v1/brains', (l) => brainsTable(l, false))]);

    const refresh = F.throttle(() => {
      if (ctx.alive) loadFleet();
    }, 1000);
    ctx.onCleanup(() => refresh.cancel());
    ctx.subscribe((msg) => {
      if (msg.fleet) {
        refresh();
        if (['push', 'ref_moved'].includes(msg.fleet.kind)) part(brainsBox, '/api/v1/brains', (l) => brainsTable(l, false));
      }
    });
    ctx.interval(() => F.refreshTimes(ctx.main), 5000);
    // the robots' figures come from their live sessions' frames, which send no fleet event
    ctx.interval(() => {
      if (!document.hidden) refresh();
    }, 10000);
    ctx.loaded('fleet');
  };

  F.pages.brains = async function (ctx) {
    const list = await ctx.get('/api/v1/brains');
    F.render(ctx, el('div', {class: 'page-head'}, el('h1', {text: 'Brains'})),
      card(null, el('div', {class: 'table-wrap'}, brainsTable(list, true))));
    ctx.loaded('brains');
  };
})();
